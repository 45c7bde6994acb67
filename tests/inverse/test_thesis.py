"""The thesis's numbers for chapter 4 and notebook 04's claims (hri_workbench.inverse.thesis)."""

from __future__ import annotations

import numpy as np
import pandas as pd

import hri_workbench as hw
from hri_workbench.inverse import thesis


def test_thesis_tables_hold_the_printed_numbers():
    t = thesis.THESIS_TABLE_4_1
    assert list(t.index) == list(thesis.METHODS)
    assert t.loc["VGG-IR-FT", "mean"] == 3.62 and t.loc["VGG-FCL-FT", "mean"] == 4.34
    # the printed means are the means of the three angles (to rounding)
    np.testing.assert_allclose(t[list(thesis.ANGLES)].mean(axis=1), t["mean"], atol=0.011)
    assert thesis.THESIS_TABLE_4_2.loc[("biwi", 2)].tolist()[:3] == [4.68, 3.12, 3.07]
    assert list(thesis.THESIS_TABLE_4_4.index) == [0.2, 0.4, 0.6, 0.8, 1.0]
    # Table 4.2's biwi K = 2 and Table 4.4's 100 % are Table 4.1's VGG-IR-FT
    assert thesis.THESIS_TABLE_4_4.loc[1.0, "mean"] == t.loc["VGG-IR-FT", "mean"]
    assert set(thesis.VANILLA_ROWS) <= set(thesis.METHODS)
    assert set(thesis.HOG_METHODS) | set(thesis.CNN_METHODS) | {"(0°, 0°, 0°)"} == set(
        thesis.METHODS
    )


def test_claims_compare_this_run_with_the_thesis():
    mean_4_1 = pd.Series(np.arange(7, 0, -1, dtype=float), index=list(thesis.METHODS))
    mean_4_1["VGG-FCL-FT"] = np.nan
    mean_4_4 = pd.Series([5.0, 9.0, 4.0], index=[1.0, 0.2, 0.6])  # unsorted fractions
    claims = {c.claim: c for c in thesis.claims(mean_4_1, mean_4_4)}
    assert len(claims) == 6
    hog = claims["HOG-IR beats HOG-SVR"]
    assert (hog.thesis, hog.this_run, hog.holds) == ("5.62 vs 6.66", "5.00 vs 6.00", True)
    assert claims["every method beats the mean pose: VGG-IR"].holds is True
    assert claims["HOG-SVR beats VGG-SVR (pose-invariant pretrained features)"].holds is False
    assert claims["VGG-IR-FT beats VGG-FCL-FT"].holds is None  # a NaN cannot tell
    more = claims["more training data helps (Table 4.4: 20 % vs 100 %)"]
    assert (more.thesis, more.this_run, more.holds) == ("3.62 vs 7.55", "5.00 vs 9.00", True)
    assert list(hw.reports.claims_table(claims.values()).columns) == [
        "thesis",
        "this run",
        "holds here",
    ]
