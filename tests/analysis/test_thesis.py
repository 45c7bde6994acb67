"""The thesis's tables as printed, and the claims checked against a run's tables."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from hri_workbench.analysis import thesis
from hri_workbench.analysis.thesis import PUBLISHED, THESIS_TABLES, claims, interval
from hri_workbench.reports import claims_table


def test_every_table_has_the_printed_rows_and_columns():
    shapes = {2: (9, 8), 3: (12, 4), 4: (12, 4), 5: (12, 4), 6: (9, 4), 7: (6, 4), 8: (9, 8)}
    shapes |= {9: (6, 8), 10: (16, 8)}
    for k, shape in shapes.items():
        assert THESIS_TABLES[f"table_6_{k}"].shape == shape, k
    assert list(PUBLISHED) == ["table_6_11", "table_6_12", "table_6_13"]


def test_the_baselines_agree_across_tables():
    # VGG-16's baseline on Biwi is printed in Tables 6.2, 6.3 (10-DO), 6.4 (CB5), 6.6 (FC2)
    cells = {
        THESIS_TABLES["table_6_2"].loc[("biwi", "BN"), ("VGG-16", "MAE test")],
        THESIS_TABLES["table_6_3"].loc[("biwi", "10"), ("VGG-16", "MAE test")],
        THESIS_TABLES["table_6_4"].loc[("biwi", "CB5"), ("VGG-16", "MAE test")],
        THESIS_TABLES["table_6_6"].loc[("biwi", "FC2"), ("VGG-16", "MAE test")],
    }
    assert {interval(c)[:2] for c in cells} == {(3.66, 3.79)}
    # ResNet-50's: the first (overlined, no-BN) row of Table 6.2, and CB3 of Table 6.5
    a = THESIS_TABLES["table_6_2"].loc[("biwi", "none"), ("ResNet-50", "MAE test")]
    b = THESIS_TABLES["table_6_5"].loc[("biwi", "CB3"), ("ResNet-50", "MAE test")]
    assert interval(a)[:2] == interval(b)[:2] == (3.60, 3.71)


def test_interval_cells_parse_and_bad_ones_are_named():
    assert interval("[3.66 3.79]***") == (3.66, 3.79, "***")
    assert interval("[15.53 16.65]°°°")[2] == "°°°"
    assert np.isnan(interval("-")[0])
    with pytest.raises(ValueError, match="not an interval cell"):
        interval("3.66-3.79")


def _long(rows):
    return pd.DataFrame(rows, columns=["network", "problem", "variant", "median", "ci_low",
                                       "ci_high", "mark"])  # fmt: skip


def _by_text(found):
    return {c.claim: c for c in found}


def test_claims_hold_or_not_from_the_medians_and_marks():
    t2 = _long(
        [
            ("vgg16", "biwi", "none", 5.0, 4.9, 5.1, "°°"),
            ("vgg16", "biwi", "BN", 3.7, 3.6, 3.8, "***"),
            ("vgg16", "biwi", "BNB", 4.7, 4.6, 4.8, ""),
            ("resnet50", "biwi", "none", 3.7, 3.6, 3.8, ""),
            ("resnet50", "biwi", "BN", 3.5, 3.4, 3.6, "***"),
        ]
    )
    t3 = _long(
        [
            ("vgg16", "biwi", "00", 4.5, 4.4, 4.6, "°°°"),
            ("vgg16", "biwi", "11", 3.4, 3.3, 3.5, ""),
            ("vgg16", "biwi", "01", 3.5, 3.4, 3.6, "***"),
        ]
    )
    found = _by_text(claims({"table_6_2": t2, "table_6_3": t3}, problems=["biwi"]))
    assert found["Table 6.2, Biwi: BN before REG helps VGG-16 (BN below B̄N)"].holds is True
    assert found["Table 6.2, Biwi: BN before REG helps VGG-16 (BN below B̄N)"].thesis == (
        "[3.66 3.79]*** vs [5.04 5.23]°°"
    )
    no_help = "Table 6.2, Biwi: BN does not significantly help ResNet-50 (no stars)"
    assert found[no_help].holds is False
    # 01-DO has the stars, so 11-DO is significantly beaten: not the safest here
    safest = "Table 6.3, Biwi: 11-DO is the safest dropout (never significantly beaten)"
    assert found[safest].holds is False
    assert found["Table 6.3, Biwi: 00-DO is the worst dropout"].holds is True
    # a table this run did not make cannot tell
    assert found["Table 6.4, Biwi: fine-tuning VGG-16 from CB5 is best"].holds is None


def test_claims_are_distinct_and_make_a_claims_table():
    table = claims_table(thesis.claims({}))
    assert table["holds here"].isna().all() and len(table) > 20
