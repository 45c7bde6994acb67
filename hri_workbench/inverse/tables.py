"""Chapter 4's results as tables: one row per fit, mean ± std over runs, paired errors.

A run of :mod:`.experiments` returns :class:`~.methods.FitResult` objects; :func:`results_frame`
lays them out one per row, :func:`summary_table` gives Tables 4.1, 4.2 and 4.4's "mean ± std
over runs" of each angle's MAE, and :func:`pooled_errors` pairs the methods' per-image errors
for the Wilcoxon tests of §6.4 (:func:`hri_workbench.stats.compare`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from ..stats.tables import mean_std
from .methods import FitResult
from .thesis import ANGLES

__all__ = ["pooled_errors", "results_frame", "summary_table"]


def results_frame(results: Sequence[FitResult]) -> pd.DataFrame:
    """One row per fit: its ``info``, the method, the MAE per angle and their mean, seconds."""
    rows = [
        {**r.info, "method": r.method, **r.mae.to_dict(), "seconds": round(r.seconds, 2)}
        for r in results
    ]
    return pd.DataFrame(rows)


def summary_table(frame: pd.DataFrame, by: str | Sequence[str], digits: int = 2) -> pd.DataFrame:
    """Mean ± std over runs of each angle's MAE and their mean, grouped by ``by``.

    Returns the ``"mean ± std"`` texts (one column per angle and ``mean``) with a ``runs``
    column; ``attrs["mean"]`` and ``attrs["std"]`` hold the numbers.
    """
    texts, means, stds = {}, {}, {}
    runs = None
    for c in [*ANGLES, "mean"]:
        t = mean_std(frame, c, by, digits=digits)
        texts[c], means[c], stds[c] = t["text"], t["mean"], t["std"]
        runs = t["runs"]
    out = pd.DataFrame(texts)
    out.insert(0, "runs", runs)
    out.attrs["mean"] = pd.DataFrame(means)
    out.attrs["std"] = pd.DataFrame(stds)
    return out


def pooled_errors(results: Sequence[FitResult], methods: Sequence[str]) -> dict[str, np.ndarray]:
    """Per-image errors of ``methods`` concatenated over runs, paired image by image.

    Raises
    ------
    ValueError
        When a method lacks a run the others have, or two methods were tested on different
        numbers of images in a run (then they are not paired: the fold protocol tests the HOG
        methods on another fold).
    """
    by = {}
    for r in results:
        by.setdefault(r.method, {})[r.info.get("run", 0)] = r.errors
    missing = [m for m in methods if m not in by]
    if missing:
        raise ValueError(f"no results for {missing}")
    runs = sorted(by[methods[0]])
    out = {}
    for m in methods:
        if sorted(by[m]) != runs:
            raise ValueError(f"{m} has runs {sorted(by[m])}, {methods[0]} has {runs}")
        for run in runs:
            if len(by[m][run]) != len(by[methods[0]][run]):
                raise ValueError(
                    f"{m} and {methods[0]} were tested on different images in run {run} "
                    f"({len(by[m][run])} and {len(by[methods[0]][run])}): not paired"
                )
        out[m] = np.concatenate([by[m][run] for run in runs])
    return out
