"""Chapter 5's results as tables: Fig. 5.8 at one rate, Table 5.4 beside the thesis, a summary.

:func:`~.experiments.run_figure_5_8` and :func:`~.experiments.run_table_5_4` return one row per
(cell, method); these functions lay them out as notebook 05 shows and saves them.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..regression.deepgum import METHODS
from ..stats.tables import mean_std

__all__ = ["beside_thesis", "figure_5_8_at", "summary_metrics", "table_5_4_summary"]


def figure_5_8_at(figure_5_8: pd.DataFrame, rate: float) -> pd.DataFrame:
    """The rows of Fig. 5.8 at the outlier ``rate`` (to rounding), indexed by (type, method)."""
    return figure_5_8[np.isclose(figure_5_8["rate"], rate)].set_index(["type", "method"])


def table_5_4_summary(table_5_4_folds: pd.DataFrame) -> pd.DataFrame:
    """MAE and RMSE, mean ± std over the folds, per method (rows in :data:`METHODS` order)."""
    texts = {c: mean_std(table_5_4_folds, c, "method")["text"] for c in ("MAE", "RMSE")}
    return pd.DataFrame(texts).reindex(list(METHODS))


def summary_metrics(
    figure_5_8: pd.DataFrame, table_5_4_folds: pd.DataFrame, rate: float
) -> dict[str, object]:
    """The run's headline numbers: Fig. 5.8 at ``rate``, Table 5.4's mean MAE, DeepGUM's cost.

    Returns
    -------
    dict
        ``failure_rate_at_rate``, ``precision_at_rate``, ``recall_at_rate`` (by method, then
        outlier type), ``table_5_4_mae`` (by method) and ``deepgum_seconds_over_l2`` (the mean
        training time of DeepGUM, its L2 initialisation included, over L2's, in Fig. 5.8).
    """
    at = figure_5_8_at(figure_5_8, rate)
    seconds = figure_5_8.groupby("method")["seconds"].mean()
    return {
        "failure_rate_at_rate": at["failure_rate"].unstack().to_dict(),
        "precision_at_rate": at["precision"].unstack().to_dict(),
        "recall_at_rate": at["recall"].unstack().to_dict(),
        "table_5_4_mae": table_5_4_folds.groupby("method")["MAE"].mean().to_dict(),
        "deepgum_seconds_over_l2": float(seconds["DeepGUM"] / seconds["L2"]),
    }


def beside_thesis(this_run: pd.DataFrame, thesis: pd.DataFrame, columns=None) -> pd.DataFrame:
    """A run's table beside the thesis's, the columns under "this run" and "thesis".

    The thesis's rows that this run does not have (Dex, DexGUM) show "not built here".
    """
    columns = list(thesis.columns) if columns is None else list(columns)
    ours = this_run.set_index("method")[columns].round(2)
    index = list(dict.fromkeys([*thesis.index, *ours.index]))
    ours = ours.reindex(index).astype(object).where(ours.reindex(index).notna(), "not built here")
    return pd.concat({"this run": ours, "thesis": thesis[columns].reindex(index)}, axis=1)
