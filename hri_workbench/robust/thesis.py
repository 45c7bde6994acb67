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

__all__ = ["THESIS_TABLE_5_4", "THESIS_TABLE_5_4_NUMBERS", "claims"]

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
