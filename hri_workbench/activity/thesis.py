"""The thesis's numbers for chapter 2 and the claims that notebook 02 checks against its run.

:data:`THESIS_TABLE_2_1` is Table 2.1 (§2.7.1: average per-class accuracy, %, of the six
variants on datasets A, A′ and B; NaN where the thesis leaves a cell empty). :func:`claims`
gives the notebook's claims (``thesis_claims``): that the pairwise terms help (full against
single, static pairwise against single, full against static pairwise) and that temporal
smoothing helps on A′ and B, each as this run's gain in points beside the thesis's, as a list of
:class:`hri_workbench.reports.Claim` for :func:`hri_workbench.reports.save_claims`.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..reports import Claim

__all__ = ["THESIS_TABLE_2_1", "claims", "mean_accuracy"]

#: Table 2.1: average per-class accuracy (%) per variant (rows) and data set (columns).
THESIS_TABLE_2_1 = pd.DataFrame(
    {
        "A": [56.3, 66.6, 73.3, 74.5, 74.8, np.nan],
        "A'": [59.6, 73.8, np.nan, 79.8, 78.9, 81.5],
        "B": [74.6, 75.4, np.nan, 78.8, 78.4, 80.2],
    },
    index=pd.Index(
        [
            "single",
            "static_pairwise",
            "no_regularisation",
            "full",
            "threshold_4m",
            "temporal_smoothing",
        ],
        name="variant",
    ),
)

# (claim's wording, better variant, worse variant, data sets it is checked on: None for all)
_GAINS = (
    ("full beats single on {}", "full", "single", None),
    ("static pairwise beats single on {}", "static_pairwise", "single", None),
    ("full beats static pairwise on {}", "full", "static_pairwise", None),
    ("temporal smoothing helps on {}", "temporal_smoothing", "full", ("A'", "B")),
)


def mean_accuracy(rows: pd.DataFrame, dataset: str) -> pd.Series:
    """The measured accuracy (%) of each variant on ``dataset``, the mean over runs."""
    return rows[rows["dataset"] == dataset].groupby("variant")["accuracy"].mean()


def _gain(table, better: str, worse: str) -> float:
    return table.get(better, np.nan) - table.get(worse, np.nan)


def claims(run) -> list[Claim]:
    """The claims of Table 2.1 checked on a run (:class:`~.experiments.Chapter2Run`).

    For every data set the run measured (smoothing: A′ and B only), the gain in points of the
    better variant over the worse, this run's (means over runs) beside the thesis's.
    """
    out = []
    for wording, better, worse, only in _GAINS:
        for dataset in run.data:
            if only is not None and dataset not in only:
                continue
            ours = _gain(mean_accuracy(run.rows, dataset), better, worse)
            thesis = _gain(THESIS_TABLE_2_1[dataset], better, worse)
            out.append(Claim.gain(wording.format(dataset), ours, thesis))
    return out
