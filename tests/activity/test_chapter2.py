"""The chapter-2 experiment wiring (hri_workbench.activity.chapter2)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest

import hri_workbench as hw
from hri_workbench.activity import chapter2 as c2
from hri_workbench.activity.model import VARIANTS


def test_table_2_1_cells_are_model_variants_and_the_thesis_layout():
    for dataset, variants in c2.VARIANTS_BY_DATASET.items():
        assert set(variants) <= set(VARIANTS)
        # the thesis's empty cells are the variants left out
        assert set(c2.THESIS_TABLE_2_1[dataset].dropna().index) == set(variants)


def test_sizes_are_validated_and_grow():
    ci, full = hw.profile("ci").activity, hw.profile("full").activity
    assert ci.sequences < full.sequences and full.fisher_components == 128  # §2.7's κ
    with pytest.raises(ValueError, match="test_fraction"):
        dataclasses.replace(ci, test_fraction=1.0)
    with pytest.raises(ValueError, match="sequences must be >= 3"):
        dataclasses.replace(ci, sequences=2)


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
    from types import SimpleNamespace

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
    with pytest.raises(ValueError, match=r"n_test must be in 1\.\.8"):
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
