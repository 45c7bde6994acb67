"""Statistics of thesis §6.4, used by every chapter's tables.

- :func:`wilcoxon` — paired signed-rank test (scipy underneath), §6.4.1;
- :func:`holm` — Holm's family-wise correction (statsmodels underneath), §6.4;
- :func:`median_ci` — the binomial order-statistic interval of the median, §6.4.2;
- :func:`compare` — the starred comparison tables of chapter 6;
- :mod:`tables` — "mean ± std over runs" and the "[3.66 3.79]***" rendering.
"""

from . import tables, toy
from .compare import compare, marks_for
from .hypothesis import HolmResult, WilcoxonResult, holm, wilcoxon
from .intervals import (
    MedianInterval,
    median_ci,
    median_ci_coverage,
    order_statistic_ranks,
    quantile_ci,
)

__all__ = [
    "HolmResult",
    "MedianInterval",
    "WilcoxonResult",
    "compare",
    "holm",
    "marks_for",
    "median_ci",
    "median_ci_coverage",
    "order_statistic_ranks",
    "quantile_ci",
    "tables",
    "toy",
    "wilcoxon",
]
