"""The thesis's numbers for chapter 5 (§5.4) and the claims that notebook 05 checks against a run.

Table 5.4 (McGill, 7-fold cross-validation: MAE and RMSE of the yaw, mean ± std over the
folds) and :func:`claims`, the chapter's findings as :class:`~hri_workbench.reports.Claim`
objects built from a run's Fig. 5.8 and Table 5.4 frames. Fig. 5.8 prints no numbers: its
claims have an empty ``thesis`` column.
"""

from __future__ import annotations

import pandas as pd

from ..regression.deepgum import METHODS
from ..reports import Claim
from .tables import figure_5_8_at

__all__ = [
    "THESIS_TABLE_5_1",
    "THESIS_TABLE_5_2_FULL",
    "THESIS_TABLE_5_2_LOWER",
    "THESIS_TABLE_5_3",
    "THESIS_TABLE_5_4",
    "THESIS_TABLE_5_4_NUMBERS",
    "claims",
    "fashion_and_age_claims",
]

#: Table 5.1 (FLD upper-body, MAE in pixels per landmark and average): the three methods built
#: here (DFA [107]'s two rows are left out: not reproduced).
THESIS_TABLE_5_1 = pd.DataFrame(
    {
        "LC": [12.08, 17.41, 11.97],
        "RC": [12.08, 18.45, 11.99],
        "LS": [18.87, 24.15, 18.59],
        "RS": [18.91, 26.06, 18.50],
        "LH": [16.47, 24.66, 16.44],
        "RH": [16.40, 25.54, 16.29],
        "Avg.": [15.80, 22.71, 15.63],
    },
    index=pd.Index(METHODS, name="method"),
)

#: Table 5.2, full-body subset (MAE in pixels; the thesis prints no average for it).
THESIS_TABLE_5_2_FULL = pd.DataFrame(
    {
        "LC": [8.69, 11.56, 8.62],
        "RC": [8.78, 11.73, 8.68],
        "LS": [15.65, 20.58, 15.42],
        "RS": [15.89, 20.29, 15.59],
        "LH": [10.84, 14.36, 10.76],
        "RH": [10.88, 14.06, 10.84],
        "LT": [12.11, 14.24, 11.96],
        "RT": [12.25, 14.10, 11.97],
    },
    index=pd.Index(METHODS, name="method"),
)

#: Table 5.2, lower-body subset (MAE in pixels).
THESIS_TABLE_5_2_LOWER = pd.DataFrame(
    {
        "LH": [12.50, 15.75, 12.19],
        "RH": [12.51, 15.77, 12.23],
        "LT": [13.28, 18.00, 12.80],
        "RT": [13.19, 17.96, 12.81],
        "Avg.": [12.87, 16.87, 12.51],
    },
    index=pd.Index(METHODS, name="method"),
)

#: Table 5.3 (CACD, MAE in years) with the five methods the thesis compares; Dex and DexGUM
#: (age classification with a softmax expected value, [145]) are not built here.
THESIS_TABLE_5_3 = pd.DataFrame(
    {"MAE": [5.75, 5.55, 5.25, 5.14, 5.08]},
    index=pd.Index(["L2", "Biweight", "Dex", "DexGUM", "DeepGUM"], name="method"),
)

#: Table 5.4 of the thesis as numbers: the mean and std over the folds of MAE and RMSE (°).
THESIS_TABLE_5_4_NUMBERS = pd.DataFrame(
    {
        "MAE": [8.60, 7.81, 7.61],
        "MAE std": [1.18, 1.31, 1.00],
        "RMSE": [12.03, 11.56, 11.37],
        "RMSE std": [1.66, 1.95, 1.34],
    },
    index=pd.Index(METHODS, name="method"),
)

#: Table 5.4 of the thesis (McGill, 7-fold cross-validation): MAE and RMSE (mean ± std).
THESIS_TABLE_5_4 = pd.DataFrame(
    {
        c: [
            f"{m:.2f} ± {s:.2f}"
            for m, s in zip(
                THESIS_TABLE_5_4_NUMBERS[c], THESIS_TABLE_5_4_NUMBERS[f"{c} std"], strict=True
            )
        ]
        for c in ("MAE", "RMSE")
    },
    index=THESIS_TABLE_5_4_NUMBERS.index,
)

#: Table 5.4's ranking by MAE, best first.
TABLE_5_4_RANKING = ("DeepGUM", "Biweight", "L2")


def _ranking(mae: pd.Series) -> str:
    return " < ".join(f"{m} {v:.2f}" for m, v in mae.items())


def claims(figure_5_8: pd.DataFrame, table_5_4_folds: pd.DataFrame, rate: float) -> list[Claim]:
    """Chapter 5's findings checked on a run.

    Parameters
    ----------
    figure_5_8 : pandas.DataFrame
        :func:`~.experiments.run_figure_5_8`'s rows.
    table_5_4_folds : pandas.DataFrame
        :func:`~.experiments.run_table_5_4`'s rows (one per fold and method).
    rate : float
        The outlier rate of Fig. 5.8 the claims are checked at.

    Returns
    -------
    list of Claim
        For each outlier type of ``figure_5_8`` (in its order): DeepGUM fails less than L2;
        then for each: DeepGUM's recall of the outliers beats Biweight's; then Table 5.4's
        ranking DeepGUM < Biweight < L2 in mean MAE over the folds.
    """
    at = figure_5_8_at(figure_5_8, rate)
    kinds = list(pd.unique(at.index.get_level_values("type")))
    out = [
        Claim.versus(
            f"DeepGUM fails less than L2 under {kind} at {rate:.0%}",
            (at.loc[(kind, "DeepGUM"), "failure_rate"], at.loc[(kind, "L2"), "failure_rate"]),
            fmt="{:.1f}",
            unit=" %",
        )
        for kind in kinds
    ]
    out += [
        Claim.versus(
            f"DeepGUM's recall beats Biweight's under {kind} at {rate:.0%}",
            (at.loc[(kind, "DeepGUM"), "recall"], at.loc[(kind, "Biweight"), "recall"]),
            lower_is_better=False,
            fmt="{:.1f}",
            unit=" %",
        )
        for kind in kinds
    ]
    mae = table_5_4_folds.groupby("method")["MAE"].mean().sort_values()
    thesis = THESIS_TABLE_5_4_NUMBERS["MAE"].loc[list(TABLE_5_4_RANKING)]
    out.append(
        Claim(
            "Table 5.4: DeepGUM < Biweight < L2 in MAE",
            _ranking(thesis),
            _ranking(mae),
            list(mae.index) == list(TABLE_5_4_RANKING),
        )
    )
    return out


#: Table 5.2 (full body) has no average column in the thesis: the mean of its eight landmarks.
_THESIS_FASHION_AVG = {
    "upper": THESIS_TABLE_5_1["Avg."],
    "full": THESIS_TABLE_5_2_FULL.mean(axis=1),
    "lower": THESIS_TABLE_5_2_LOWER["Avg."],
}


def fashion_and_age_claims(fashion: pd.DataFrame, table_5_3: pd.DataFrame) -> list[Claim]:
    """§5.4.1–5.4.2's findings checked on a run.

    Parameters
    ----------
    fashion : pandas.DataFrame
        :func:`~.experiments.run_fashion`'s rows of every subset run (column ``subset``).
    table_5_3 : pandas.DataFrame
        :func:`~.experiments.run_table_5_3`'s rows.

    Returns
    -------
    list of Claim
        Per subset: DeepGUM's average MAE below L2's, and L2's below Biweight's (the thesis: a
        slight gain over L2, a large one over Biweight); then Table 5.3: DeepGUM below L2 and
        Biweight below L2 in MAE.
    """
    out = []
    for subset, part in fashion.groupby("subset", sort=False):
        avg = part.set_index("method")["Avg."]
        thesis = _THESIS_FASHION_AVG[subset]
        out.append(
            Claim.versus(
                f"Tables 5.1–5.2 ({subset}): DeepGUM's mean landmark error below L2's",
                (avg["DeepGUM"], avg["L2"]),
                (thesis["DeepGUM"], thesis["L2"]),
                unit=" px",
            )
        )
        out.append(
            Claim.versus(
                f"Tables 5.1–5.2 ({subset}): L2's mean landmark error below Biweight's",
                (avg["L2"], avg["Biweight"]),
                (thesis["L2"], thesis["Biweight"]),
                unit=" px",
            )
        )
    mae = table_5_3.set_index("method")["MAE"]
    th = THESIS_TABLE_5_3["MAE"]
    for a, b in (("DeepGUM", "L2"), ("Biweight", "L2"), ("DeepGUM", "Biweight")):
        out.append(
            Claim.versus(
                f"Table 5.3: {a}'s age MAE below {b}'s",
                (mae[a], mae[b]),
                (th[a], th[b]),
                unit=" years",
            )
        )
    return out
