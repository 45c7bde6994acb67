"""The thesis's numbers of chapter 3 and the claims of notebook 03 (hri_workbench.gaze.thesis)."""

from __future__ import annotations

import pandas as pd

from hri_workbench.gaze import thesis
from hri_workbench.gaze.policies import HANDCRAFTED
from hri_workbench.reports import Claim, claims_table


def test_the_printed_tables_are_made_of_the_numbers():
    assert thesis.THESIS_TABLE_3_4.loc["LFNet", "speaker"] == "0.52 ± 0.03"
    assert thesis.THESIS_TABLE_3_5.loc["Ban+Audio", "face"] == "0.32/0.39"
    assert thesis.THESIS_TABLE_3_5.loc["LFNet", "face"] == "0.42 ± 0.01"
    assert list(thesis.THESIS_TABLE_3_5.index) == [*HANDCRAFTED, "LFNet"]
    assert thesis.THESIS_TABLE_3_1["reward"].idxmin() == 1  # Table 3.1's finding


def _part1_tables(lfnet_face=0.5):
    nets = ["AudNet", "VisNet", "EFNet", "LFNet"]
    greedy = {"AudNet": 0.1, "VisNet": 0.2, "EFNet": 0.3, "LFNet": lfnet_face}
    runs_3_4 = pd.DataFrame(
        [{"net": n, "reward": r, "greedy": greedy[n]} for r in ("face", "speaker") for n in nets]
    )
    rows_3_5 = pd.DataFrame(
        [
            {"policy": p, "reward": r, "speed": s, "value": 0.4 if s == "equal" else 0.9}
            for r in ("face", "speaker")
            for p in HANDCRAFTED
            for s in ("equal", "infinite")
        ]
        + [{"policy": "LFNet", "reward": "face", "speed": "equal", "value": 5.0}]
    )
    runs_3_1 = pd.DataFrame({"window": [1, 5, 5], "greedy": [0.2, 0.1, 0.3]})
    runs_3_5f = pd.DataFrame(
        [
            {"reward": r, "landmarks": lm, "greedy": 0.3 if lm == "body" else 0.1}
            for r in ("face", "speaker")
            for lm in ("body", "face")
        ]
    )
    return runs_3_4, rows_3_5, runs_3_1, runs_3_5f


def test_part_1_claims_compare_this_runs_scores():
    claims = thesis.claims(*_part1_tables())
    table = claims_table(claims)  # distinct claims, the one schema
    assert len(table) == 9 and all(isinstance(c, Claim) for c in claims)
    lfnet = table.loc["LFNet beats the best handcrafted policy at equal speed (face reward)"]
    # the agents' own rows of Table 3.5 are not "handcrafted"; infinite speed does not count
    assert (lfnet["this run"], lfnet["holds here"]) == ("0.500 vs 0.400", True)
    assert lfnet["thesis"] == "0.42 vs 0.32"
    efnet = table.loc["EFNet beats the best handcrafted policy at equal speed (speaker reward)"]
    assert (efnet["this run"], efnet["holds here"]) == ("0.300 vs 0.400", False)
    visnet = table.loc["VisNet beats AudNet (face reward)"]
    assert (visnet["thesis"], visnet["this run"]) == ("0.37 vs 0.21", "0.200 vs 0.100")
    window = table.loc["Table 3.1: a window of one observation is the worst"]
    assert window["this run"] == "1: 0.200, 5: 0.200" and window["holds here"]  # idxmin: first
    assert window["thesis"].startswith("1: 0.26, 2: 0.36")
    fig = table.loc["Fig. 3.5: full-body landmarks beat faces only (speaker reward)"]
    assert (fig["thesis"], fig["this run"], fig["holds here"]) == ("", "0.300 vs 0.100", True)


def test_a_study_without_a_window_of_one_cannot_tell():
    runs_3_4, rows_3_5, _, runs_3_5f = _part1_tables()
    runs_3_1 = pd.DataFrame({"window": [3, 5], "greedy": [0.2, 0.1]})
    window = thesis.claims(runs_3_4, rows_3_5, runs_3_1, runs_3_5f)[6]
    assert window.holds is None


def test_nao_claims_name_the_best_handcrafted_policy():
    rows = pd.DataFrame(
        [
            {"policy": p, "reward": r, "episode": e, "value": v}
            for p, v in [("LFNet", 0.2), ("EFNet", 0.0), *((h, 0.1) for h in HANDCRAFTED)]
            for r in ("face", "speaker")
            for e in range(2)
        ]
    )
    rows.loc[(rows["policy"] == "Ban+Rand") & (rows["reward"] == "speaker"), "value"] = 0.5
    claims = thesis.nao_claims(rows)
    assert [c.claim.split()[0] for c in claims] == ["LFNet", "LFNet", "EFNet", "EFNet"]
    # a tie goes to the first name in order: Ban+Audio
    assert claims[0].this_run == "0.200 vs Ban+Audio 0.100" and claims[0].holds
    assert claims[1].this_run == "0.200 vs Ban+Rand 0.500" and claims[1].holds is False
    assert claims[0].thesis == ""
