"""Fixtures shared by the chapter-2 tests: cameras and boxes of known geometry, the estimator
API checks, and a stand-in for a run of notebook 02."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from sklearn.utils import estimator_checks


def _look_at_camera(centre, target, focal=800.0, size=(640, 480)):
    centre, target = np.asarray(centre, float), np.asarray(target, float)
    forward = (target - centre) / np.linalg.norm(target - centre)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    R = np.stack([right, down, forward])
    K = np.array([[focal, 0, size[0] / 2], [0, focal, size[1] / 2], [0, 0, 1.0]])
    return {"K": K, "R": R, "t": -R @ centre, "size": size}


def _project(camera, X):
    cam = X @ camera["R"].T + camera["t"]
    uv = cam @ camera["K"].T
    return uv[..., :2] / uv[..., 2:]


def _boxes_of(camera, ground, height=1.7, half_width=0.25):
    feet = _project(camera, np.c_[ground, np.zeros(len(ground))])
    head = _project(camera, np.c_[ground, np.full(len(ground), height)])
    w = half_width * (feet[:, 1] - head[:, 1]) / height
    return np.c_[feet[:, 0] - w, head[:, 1], feet[:, 0] + w, feet[:, 1]]


@pytest.fixture(scope="session")
def look_at_camera():
    """``look_at_camera(centre, target, focal=800, size=(640, 480))``: an upright pinhole camera
    dict at ``centre`` looking at ``target`` (world z up)."""
    return _look_at_camera


@pytest.fixture(scope="session")
def boxes_of():
    """``boxes_of(camera, ground (N, 2), height=1.7, half_width=0.25)``: boxes (N, 4) whose bottom
    centre is the image of the feet at ``ground``."""
    return _boxes_of


# scikit-learn's checks that need no data: what an estimator that takes scenes, sets of
# descriptors or structured examples (not one array X) can still be held to
_API_CHECKS = (
    estimator_checks.check_estimator_cloneable,
    estimator_checks.check_estimator_repr,
    estimator_checks.check_no_attributes_set_in_init,
    estimator_checks.check_parameters_default_constructible,
    estimator_checks.check_get_params_invariance,
    estimator_checks.check_set_params,
    estimator_checks.check_do_not_raise_errors_in_init_or_set_params,
    estimator_checks.check_estimator_tags_renamed,
    estimator_checks.check_valid_tag_types,
    estimator_checks.check_mixin_order,
)


@pytest.fixture(scope="session")
def check_estimator_api():
    """``check_estimator_api(estimator)``: scikit-learn's data-free checks of the estimator API
    (the constructor stores its parameters and nothing else, get/set_params, clone, repr)."""

    def check(estimator):
        name = type(estimator).__name__
        for check_fn in _API_CHECKS:
            check_fn(name, estimator)

    return check


class _PoseSVM:
    """Predicts pose 0 for everyone."""

    def predict(self, x):
        return np.zeros(len(x), dtype=int)


def _scene(sequence, frame, activity, pose):
    n = len(activity)
    boxes = np.array([[10.0 + 20 * i, 10.0, 25.0 + 20 * i, 50.0] for i in range(n)])
    return {
        "sequence": sequence,
        "frame": frame,
        "boxes": boxes,
        "activity": np.array(activity),
        "pose": np.array(pose),
        "x_hog": np.zeros((n, 3)),
    }


@pytest.fixture
def fake_run():
    """A stand-in for :class:`~hri_workbench.activity.experiments.Chapter2Run` of known numbers.

    Datasets A and B; A's test set has 4 frames of two videos (A000: 2 then 3 persons; A001: 3
    persons twice); per-variant accuracies (A: single 40, static pairwise 45, full 50; B: single
    70, static pairwise 70, full 80, temporal smoothing 78, over two runs); the static pairwise
    pose SVM predicts pose 0; A's full model always predicts activity 1.
    """
    rows = [
        ("A", "single", 40.0), ("A", "static_pairwise", 45.0), ("A", "full", 50.0),
        ("B", "single", 60.0), ("B", "single", 80.0), ("B", "static_pairwise", 70.0),
        ("B", "full", 80.0), ("B", "temporal_smoothing", 78.0),
    ]  # fmt: skip
    test_a = [
        _scene("A000", 10, [0, 0], [0, 1]),
        _scene("A000", 20, [1, 1, 2], [0, 0, 0]),
        _scene("A001", 10, [4, 4, 4], [2, 0, 0]),
        _scene("A001", 20, [3, 3, 3], [0, 0, 5]),
    ]
    test_b = [_scene("B000", 3, [2, 2], [0, 0])]
    image = np.zeros((60, 120, 3), np.uint8)
    data = {
        d: {"test": test, "images": {(s["sequence"], s["frame"]): image for s in test}}
        for d, test in (("A", test_a), ("B", test_b))
    }
    full_a = SimpleNamespace(
        word_descriptors_=np.array([[1.0, 0.0, 0.0, 4, 4], [1.0, 0.1, 0.2, 4, 4]]),
        words_=SimpleNamespace(labels_=np.array([0, 1])),
    )
    predictions = {
        "A": {
            "single": [s["activity"] for s in test_a],
            "full": [np.ones(len(s["activity"]), int) for s in test_a],
        },
        "B": {"full": [s["activity"] for s in test_b]},
    }
    models = {
        "A": {"full": full_a, "static_pairwise": SimpleNamespace(pose_svm_=_PoseSVM())},
        "B": {"full": full_a},
    }
    return SimpleNamespace(
        rows=pd.DataFrame(rows, columns=["dataset", "variant", "accuracy"]).assign(run=0),
        data=data,
        predictions=predictions,
        models=models,
        seconds=pd.DataFrame(
            {"dataset": ["A", "B"], "run": [0, 0], "simulate": [1.0, 2.0], "models": [3.0, 4.0]}
        ),
    )
