"""Paired tests and multiple-comparison correction of thesis §6.4 and §6.4.1.

The Wilcoxon signed-rank test compares two related samples (the same test images evaluated by two
configurations); the Holm procedure controls the family-wise error rate when several such tests
are drawn together. scipy and statsmodels do the work; this module fixes the conventions and
checks the input.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy import stats as _st
from statsmodels.stats.multitest import multipletests

from ._validate import as_paired

__all__ = ["HolmResult", "WilcoxonResult", "holm", "wilcoxon"]

_ALTERNATIVES = ("two-sided", "less", "greater")


class WilcoxonResult(NamedTuple):
    """Result of :func:`wilcoxon`.

    Attributes
    ----------
    statistic : float
        scipy's statistic (the sum of the ranks of the positive differences for one-sided tests).
    pvalue : float
    n_nonzero : int
        Pairs that differ (zero differences are discarded, Wilcoxon's convention).
    alternative : str
    """

    statistic: float
    pvalue: float
    n_nonzero: int
    alternative: str


def wilcoxon(a, b, alternative: str = "two-sided") -> WilcoxonResult:
    """Wilcoxon signed-rank test on paired samples (thesis §6.4.1, ref. [181]).

    Tests whether the median of ``a - b`` is zero. ``alternative="less"`` is the one-sided test
    that ``a`` tends to be smaller than ``b`` — for errors, that configuration ``a`` is better.

    Parameters
    ----------
    a, b : array-like, shape (n,)
        Paired observations (same samples, same order), n >= 2, no NaN.
    alternative : {"two-sided", "less", "greater"}

    Returns
    -------
    WilcoxonResult

    Notes
    -----
    ``scipy.stats.wilcoxon`` with ``zero_method="wilcox"`` (zero differences are dropped) and its
    automatic choice between the exact distribution and the normal approximation. When every
    difference is zero there is no evidence either way and the p-value is 1.

    References
    ----------
    F. Wilcoxon, Individual comparisons by ranking methods, Biometrics Bulletin, 1945.
    """
    if alternative not in _ALTERNATIVES:
        raise ValueError(f"alternative must be one of {_ALTERNATIVES}, got {alternative!r}")
    a, b = as_paired(a, b)
    d = a - b
    n_nonzero = int(np.count_nonzero(d))
    if n_nonzero == 0:
        return WilcoxonResult(0.0, 1.0, 0, alternative)
    res = _st.wilcoxon(a, b, zero_method="wilcox", alternative=alternative)
    return WilcoxonResult(float(res.statistic), float(res.pvalue), n_nonzero, alternative)


class HolmResult(NamedTuple):
    """Result of :func:`holm`: which hypotheses are rejected, and the adjusted p-values."""

    reject: np.ndarray
    pvalues: np.ndarray


def holm(pvalues, alpha: float = 0.05) -> HolmResult:
    """Holm's step-down correction of a family of p-values (thesis §6.4, ref. [72]).

    Parameters
    ----------
    pvalues : array-like, shape (m,)
        Raw p-values in [0, 1], in any order.
    alpha : float
        Family-wise error rate.

    Returns
    -------
    HolmResult
        ``reject`` (bool, shape (m,)) and the adjusted p-values (same order as the input);
        hypothesis i is rejected when its adjusted p-value is below ``alpha``.

    Notes
    -----
    ``statsmodels.stats.multitest.multipletests(method="holm")``.
    """
    if not 0 < alpha < 1:
        raise ValueError(f"alpha must be in (0, 1), got {alpha!r}")
    try:
        p = np.asarray(pvalues, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"pvalues must be an array of numbers: {exc}") from exc
    if p.ndim != 1:
        raise ValueError(f"pvalues must be one-dimensional, got shape {p.shape}")
    if p.size == 0:
        return HolmResult(np.zeros(0, dtype=bool), np.zeros(0))
    if np.isnan(p).any() or (p < 0).any() or (p > 1).any():
        bad = np.flatnonzero(np.isnan(p) | (p < 0) | (p > 1))[0]
        raise ValueError(f"pvalues must lie in [0, 1]; pvalues[{bad}] = {p[bad]!r}")
    reject, adjusted, _, _ = multipletests(p, alpha=alpha, method="holm")
    return HolmResult(np.asarray(reject, dtype=bool), np.asarray(adjusted, dtype=float))
