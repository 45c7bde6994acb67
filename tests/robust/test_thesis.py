"""The thesis's numbers for chapter 5 and notebook 05's claims (hri_workbench.robust.thesis)."""

from __future__ import annotations

import hri_workbench as hw
from hri_workbench.regression.deepgum import METHODS
from hri_workbench.robust import thesis


def test_table_5_4_holds_the_printed_numbers():
    t = thesis.THESIS_TABLE_5_4
    assert list(t.index) == list(METHODS)
    assert t.loc["L2", "MAE"] == "8.60 ± 1.18" and t.loc["DeepGUM", "RMSE"] == "11.37 ± 1.34"
    assert t.loc["Biweight"].tolist() == ["7.81 ± 1.31", "11.56 ± 1.95"]
    assert thesis.THESIS_TABLE_5_4_NUMBERS.loc["DeepGUM", "MAE"] == 7.61


def test_claims_check_fig_5_8_at_the_rate_and_table_5_4s_ranking(figure_5_8_frame, table_5_4_frame):
    claims = thesis.claims(figure_5_8_frame, table_5_4_frame, 0.3)
    by = {c.claim: c for c in claims}
    assert [c.claim for c in claims][:2] == [  # the outlier types in the frame's order
        "DeepGUM fails less than L2 under g-UGO at 30%",
        "DeepGUM fails less than L2 under l-UGO at 30%",
    ]
    g = by["DeepGUM fails less than L2 under g-UGO at 30%"]
    assert (g.thesis, g.this_run, g.holds) == ("", "20.0 % vs 40.0 %", True)
    assert by["DeepGUM fails less than L2 under l-UGO at 30%"].holds is False  # a tie
    recall = by["DeepGUM's recall beats Biweight's under l-UGO at 30%"]
    assert (recall.this_run, recall.holds) == ("60.0 % vs 10.0 %", True)
    ranking = by["Table 5.4: DeepGUM < Biweight < L2 in MAE"]
    assert ranking.thesis == "DeepGUM 7.61 < Biweight 7.81 < L2 8.60"
    assert (ranking.this_run, ranking.holds) == ("DeepGUM 7.00 < L2 8.00 < Biweight 9.00", False)
    assert len(hw.reports.claims_table(claims)) == 5


def test_the_ranking_holds_when_the_run_ranks_as_the_thesis(figure_5_8_frame, table_5_4_frame):
    frame = table_5_4_frame.copy()
    frame.loc[frame["method"] == "L2", "MAE"] += 5
    (ranking,) = [c for c in thesis.claims(figure_5_8_frame, frame, 0.3) if "Table 5.4" in c.claim]
    assert ranking.holds is True
