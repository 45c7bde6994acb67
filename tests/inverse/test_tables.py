"""Chapter 4's results as tables (hri_workbench.inverse.tables)."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.inverse import tables


def test_pooled_errors_pair_runs_and_refuse_unpaired_results(fit_result):
    res = [fit_result("A", 0, 3, 1.0), fit_result("B", 0, 3, 2.0), fit_result("A", 1, 2, 3.0)]
    with pytest.raises(ValueError, match="runs"):
        tables.pooled_errors(res, ["A", "B"])
    res.append(fit_result("B", 1, 4, 4.0))
    with pytest.raises(ValueError, match="not paired"):
        tables.pooled_errors(res, ["A", "B"])
    res[-1] = fit_result("B", 1, 2, 4.0)
    out = tables.pooled_errors(res, ["A", "B"])
    np.testing.assert_array_equal(out["A"], [1, 1, 1, 3, 3])
    np.testing.assert_array_equal(out["B"], [2, 2, 2, 4, 4])
    with pytest.raises(ValueError, match="no results"):
        tables.pooled_errors(res, ["C"])


def test_results_frame_has_one_row_per_fit(fit_result):
    frame = tables.results_frame([fit_result("A", 0, 3, 1.0), fit_result("B", 1, 3, 2.5)])
    assert list(frame.columns) == ["run", "method", "pitch", "yaw", "roll", "mean", "seconds"]
    assert frame["method"].tolist() == ["A", "B"] and frame["mean"].tolist() == [1.0, 2.5]


def test_summary_table_gives_mean_and_std_over_runs(fit_result):
    frame = tables.results_frame([fit_result("A", 0, 3, 1.0), fit_result("A", 1, 3, 3.0)])
    t = tables.summary_table(frame, "method")
    assert t.loc["A", "runs"] == 2 and t.loc["A", "mean"] == "2.00 ± 1.41"
    assert t.attrs["mean"].loc["A", "yaw"] == 2.0
