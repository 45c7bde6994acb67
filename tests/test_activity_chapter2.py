"""The chapter-2 experiment wiring (hri_workbench.activity.chapter2)."""

from __future__ import annotations

import dataclasses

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
