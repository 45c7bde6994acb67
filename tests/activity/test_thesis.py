"""Chapter 2's thesis numbers and the claims of notebook 02 (hri_workbench.activity.thesis)."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench import reports
from hri_workbench.activity import experiments, thesis
from hri_workbench.activity.model import VARIANTS


def test_table_2_1_is_the_thesiss():
    table = thesis.THESIS_TABLE_2_1
    assert list(table.columns) == ["A", "A'", "B"] and set(table.index) == set(VARIANTS)
    assert table.loc["full", "A"] == 74.5 and table.loc["temporal_smoothing", "B"] == 80.2
    assert np.isnan(table.loc["no_regularisation", "B"])
    assert experiments.THESIS_TABLE_2_1 is table  # still importable where it was


def test_claims_give_this_runs_gains_beside_the_thesiss(fake_run):
    claims = thesis.claims(fake_run)
    by_text = {c.claim: c for c in claims}
    assert list(by_text) == [
        "full beats single on A",
        "full beats single on B",
        "static pairwise beats single on A",
        "static pairwise beats single on B",
        "full beats static pairwise on A",
        "full beats static pairwise on B",
        "temporal smoothing helps on B",  # A has no smoothing cell; the run has no A'
    ]
    full_b = by_text["full beats single on B"]  # single is the mean of its two runs (60, 80)
    assert (full_b.thesis, full_b.this_run, full_b.holds) == ("+4.2 points", "+10.0 points", True)
    assert by_text["full beats single on A"].thesis == "+18.2 points"
    static_b = by_text["static pairwise beats single on B"]
    assert static_b.this_run == "+0.0 points" and static_b.holds is False  # a tie does not hold
    smoothing = by_text["temporal smoothing helps on B"]
    assert (smoothing.thesis, smoothing.this_run, smoothing.holds) == (
        "+1.4 points",
        "-2.0 points",
        False,
    )
    table = reports.claims_table(claims)
    assert list(table.columns) == ["thesis", "this run", "holds here"]


def test_a_variant_the_run_lacks_cannot_tell(fake_run):
    fake_run.rows = fake_run.rows[fake_run.rows["variant"] != "static_pairwise"]
    claim = next(c for c in thesis.claims(fake_run) if c.claim == "full beats static pairwise on A")
    assert claim.holds is None


@pytest.mark.parametrize("dataset", ["A", "B"])
def test_mean_accuracy_averages_over_runs(fake_run, dataset):
    means = thesis.mean_accuracy(fake_run.rows, dataset)
    assert means["single"] == {"A": 40.0, "B": 70.0}[dataset]
