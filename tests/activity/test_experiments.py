"""The chapter-2 experiment wiring (hri_workbench.activity.experiments)."""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

import hri_workbench as hw
from hri_workbench.activity import experiments as c2
from hri_workbench.activity.model import VARIANTS


def test_table_2_1_cells_are_model_variants_and_the_thesis_layout():
    for dataset, variants in c2.VARIANTS_BY_DATASET.items():
        assert set(variants) <= set(VARIANTS)
        # the thesis's empty cells are the variants left out
        assert set(c2.THESIS_TABLE_2_1[dataset].dropna().index) == set(variants)


def test_a_prime_shares_a_videos_with_dominant_labels():
    sizes = dataclasses.replace(hw.profile("ci").activity, sequences=3, frames=20)
    a = c2.load_dataset("A", sizes, seed=1)
    ap = c2.load_dataset("A'", sizes, seed=1)
    assert len(a) == len(ap) == 3
    for x, y in zip(a, ap, strict=True):
        assert (x.boxes.shape == y.boxes.shape) and y.dataset == "A'"
        present = y.activity >= 0
        # one activity per frame in A'
        for t in range(y.activity.shape[0]):
            assert len(set(y.activity[t][present[t]].tolist())) <= 1


def _videos(activities):
    """Stand-ins for ActivitySequence: a name and an activity array per video."""
    return [
        SimpleNamespace(name=f"v{k}", activity=np.array([list(a), list(a)]))
        for k, a in enumerate(activities)
    ]


@pytest.mark.parametrize("seed", range(5))
def test_split_by_video_puts_every_activity_on_both_sides(seed):
    # B-like: one activity per video, two videos per activity, one video with a change
    seqs = _videos([(0,), (0,), (1,), (1,), (2,), (2,), (3, 4), (4,), (3,)])
    test = c2.split_videos(seqs, 4, seed=seed)
    assert len(test) == len(set(test)) == 4
    acts = {s.name: set(s.activity.ravel().tolist()) for s in seqs}
    test_acts = set().union(*(acts[n] for n in test))
    train_acts = set().union(*(acts[n] for n in acts if n not in test))
    assert train_acts == {0, 1, 2, 3, 4}  # nothing is missing from training
    assert len(test_acts) >= 4  # each test video brought an activity the test set lacked
    with pytest.raises(ValueError, match=r"n_test must be an integer in \[1, 8\], got 9"):
        c2.split_videos(seqs, 9)


def test_split_is_random_but_reproducible():
    seqs = _videos([(k % 3,) for k in range(12)])
    assert c2.split_videos(seqs, 4, seed=3) == c2.split_videos(seqs, 4, seed=3)
    assert len({tuple(c2.split_videos(seqs, 4, seed=s)) for s in range(6)}) > 1


def test_table_2_1_sets_mean_std_and_the_thesis_side_by_side():
    rows = pd.DataFrame(
        [
            {"dataset": "A", "variant": "single", "run": 0, "accuracy": 40.0},
            {"dataset": "A", "variant": "single", "run": 1, "accuracy": 50.0},
            {"dataset": "A", "variant": "full", "run": 0, "accuracy": 70.0},
            {"dataset": "A", "variant": "full", "run": 1, "accuracy": 60.0},
        ]
    )
    table = c2.table_2_1(rows)
    assert table.loc["single", "A mean"] == 45.0
    assert table.loc["full", "A std"] == pytest.approx(np.std([70.0, 60.0], ddof=1))
    assert table.loc["full", "A thesis"] == 74.5 and table.loc["full", "A runs"] == 2
    assert np.isnan(table.loc["static_pairwise", "A mean"])  # not run
    assert "B mean" not in table  # no B rows


def test_per_class_accuracy_averages_the_recall_of_each_true_activity():
    truth = np.array([0, 0, 0, 0, 1])
    # 3 of 4 zeros right, the one 1 wrong (predicted as 2, an activity absent from truth)
    assert c2.per_class_accuracy(truth, np.array([0, 0, 0, 1, 2])) == pytest.approx(37.5)


def test_busiest_test_frames_takes_each_videos_most_crowded_frame(fake_run):
    # A000's frames hold 2 and 3 persons, A001's 3 and 3 (the later one wins the tie); ties
    # between videos keep the order of the test set
    assert c2.busiest_test_frames(fake_run, "A", n=3) == [1, 3]
    assert c2.busiest_test_frames(fake_run, "A", n=1) == [1]
    assert c2.busiest_test_frames(fake_run, "B") == [0]


def test_hog_pose_accuracy_scores_the_static_variants_pose_svm(fake_run):
    # the pose SVM says pose 0 for everyone: 8 of A's 11 test persons have it; B has no model
    assert c2.hog_pose_accuracy(fake_run) == {"A": pytest.approx(100 * 8 / 11)}


def test_summary_holds_table_2_1_the_pose_accuracy_and_the_stage_times(fake_run):
    out = c2.summary(fake_run, "ci")
    assert out["profile"] == "ci"
    assert out["table_2_1"]["B mean"]["single"] == 70.0
    assert out["pose_accuracy_from_hog"] == c2.hog_pose_accuracy(fake_run)
    assert out["seconds"]["models"] == {"A": 3.0, "B": 4.0}
