"""Chapter 5's results as notebook 05 shows them (hri_workbench.robust.tables)."""

from __future__ import annotations

import pytest

from hri_workbench.robust import tables


def test_figure_5_8_at_a_rate_is_indexed_by_type_and_method(figure_5_8_frame):
    at = tables.figure_5_8_at(figure_5_8_frame, 0.3 + 1e-12)  # to rounding
    assert len(at) == 6 and at.loc[("g-UGO", "DeepGUM"), "failure_rate"] == 20.0


def test_table_5_4_summary_lists_the_methods_in_the_thesiss_order(table_5_4_frame):
    t = tables.table_5_4_summary(table_5_4_frame)
    assert list(t.index) == ["L2", "Biweight", "DeepGUM"] and list(t.columns) == ["MAE", "RMSE"]
    assert t.loc["DeepGUM", "MAE"] == "7.00 ± 1.41" and t.loc["L2", "RMSE"] == "16.00 ± 2.83"


def test_summary_metrics(figure_5_8_frame, table_5_4_frame):
    s = tables.summary_metrics(figure_5_8_frame, table_5_4_frame, 0.3)
    assert s["failure_rate_at_rate"]["L2"] == {"g-UGO": 40.0, "l-UGO": 50.0}
    assert s["recall_at_rate"]["DeepGUM"]["l-UGO"] == 60.0
    assert s["table_5_4_mae"] == {"Biweight": 9.0, "DeepGUM": 7.0, "L2": 8.0}
    assert s["deepgum_seconds_over_l2"] == pytest.approx(3.0)
