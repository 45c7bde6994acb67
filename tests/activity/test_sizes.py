"""Experiment sizes of notebook 02 per profile (hri_workbench.activity.sizes)."""

from __future__ import annotations

import dataclasses

import pytest

import hri_workbench as hw


def test_sizes_are_validated_and_grow():
    ci, full = hw.profile("ci").activity, hw.profile("full").activity
    assert ci.sequences < full.sequences and full.fisher_components == 128  # §2.7's κ
    with pytest.raises(ValueError, match="test_fraction"):
        dataclasses.replace(ci, test_fraction=1.0)
    with pytest.raises(ValueError, match=r"sequences must be an integer in \[3, inf\)"):
        dataclasses.replace(ci, sequences=2)
