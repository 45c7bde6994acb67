"""The problems of §6.2.2: identity-disjoint splits, targets, the problem metrics."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import hri_workbench as hw
from hri_workbench.analysis.problems import PREPROCESSING, load_problem, problem_metric

TINY = dataclasses.replace(
    hw.profile("ci").analysis, biwi_images=40, biwi_identities=5, fld_images=40, fld_identities=5
)


@pytest.fixture(scope="module", params=["biwi", "fld"])
def problem(request, tmp_path_factory):
    mp = pytest.MonkeyPatch()
    mp.setenv("HRI_CACHE_DIR", str(tmp_path_factory.mktemp("cache")))
    yield load_problem(request.param, sizes=TINY, image_size=32)
    mp.undo()


def test_no_person_is_in_two_parts(problem):
    people = [set(np.unique(getattr(problem, p).identity)) for p in ("train", "val", "test")]
    assert all(people) and not (
        people[0] & people[1] or people[0] & people[2] or people[1] & people[2]
    )
    assert sum(len(getattr(problem, p)) for p in ("train", "val", "test")) == 40


def test_images_and_targets_have_the_problems_shapes(problem):
    dims = {"biwi": 3, "fld": 10}
    assert problem.output_dim == dims[problem.name] and problem.image_size == 32
    assert problem.test.images.dtype == np.uint8
    assert problem.test.common_scale.shape == problem.test.targets.shape


def test_a_perfect_prediction_has_no_error(problem):
    part = problem_metric(problem, problem.test.targets, problem.test)
    assert part.shape[0] == len(problem.test) and not part.any()


def test_an_fld_failure_is_an_error_beyond_5_percent_of_the_face_width():
    p = load_problem("fld", sizes=TINY, image_size=32)
    pred = p.test.targets.copy()
    pred[:, 0] += 0.06 * p.test.face_width  # the first landmark's x: 6 % of the width off
    pred[:, 3] += 0.04 * p.test.face_width  # the second landmark's y: 4 %
    failures = problem_metric(p, pred, p.test)
    assert failures[:, 0].all() and not failures[:, 1:].any()


def test_every_pre_processing_gives_the_same_people_and_labels():
    a = load_problem("biwi", "224", sizes=TINY, image_size=32)
    b = load_problem("biwi", "64-Re", sizes=TINY, image_size=32)
    np.testing.assert_array_equal(a.test.identity, b.test.identity)
    np.testing.assert_array_equal(a.test.targets, b.test.targets)
    assert not np.array_equal(a.test.images, b.test.images)


def test_unknown_problems_and_variants_are_refused():
    with pytest.raises(ValueError, match="problem"):
        load_problem("mpii", sizes=TINY, image_size=32)
    with pytest.raises(ValueError, match="pre-processing of problem 'fld'"):
        load_problem("fld", PREPROCESSING["biwi"][1], sizes=TINY, image_size=32)
