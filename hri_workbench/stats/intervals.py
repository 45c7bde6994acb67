"""Confidence intervals for the median (thesis §6.4.2).

The thesis reports, for each configuration, the 95% confidence interval of the median error, by
the binomial argument of Campbell & Gardner (thesis ref. [27]): the number of observations below
the q-th quantile is Binomial(n, q), with mean nq and standard deviation sqrt(nq(1-q)), so

    j = nq - z·sqrt(nq(1-q)),    k = nq + z·sqrt(nq(1-q)),

both rounded up to the next integer, and the interval runs from the j-th to the k-th observation
of the sorted data (1-based). At 95% z is the thesis's 1.96, as written; for any other level it
is the standard normal quantile of (1 + level) / 2.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from scipy import stats as _st

from ._validate import as_sample

__all__ = [
    "MedianInterval",
    "median_ci",
    "median_ci_coverage",
    "order_statistic_ranks",
    "quantile_ci",
]

_METHODS = ("binomial-normal", "exact")


class MedianInterval(NamedTuple):
    """A confidence interval: ``low, high = median_ci(x)``."""

    low: float
    high: float


def _check_level(level: float) -> float:
    if not 0 < level < 1:
        raise ValueError(f"level must be in (0, 1), got {level!r}")
    return float(level)


def order_statistic_ranks(n: int, q: float = 0.5, level: float = 0.95) -> tuple[int, int]:
    """The 1-based ranks (j, k) of the binomial-normal interval of §6.4.2, clipped to [1, n].

    For n = 100 and the median: j = ceil(50 - 1.96·5) = 41, k = ceil(50 + 1.96·5) = 60.
    Clipping happens only for small samples (n < 8 at 95% for the median), where the interval is
    then the whole range of the data and its coverage is below the nominal level.
    """
    if n < 1:
        raise ValueError(f"n must be positive, got {n}")
    if not 0 < q < 1:
        raise ValueError(f"q must be in (0, 1), got {q!r}")
    z = 1.96 if level == 0.95 else float(_st.norm.ppf((1 + _check_level(level)) / 2))
    sd = math.sqrt(n * q * (1 - q))
    j = math.ceil(n * q - z * sd)
    k = math.ceil(n * q + z * sd)
    return min(max(j, 1), n), min(max(k, 1), n)


def quantile_ci(
    x, q: float = 0.5, level: float = 0.95, method: str = "binomial-normal"
) -> MedianInterval:
    """Confidence interval for the q-th quantile of the distribution that ``x`` was drawn from.

    Parameters
    ----------
    x : array-like, shape (n,)
        At least 2 values, no NaN.
    q : float
        The quantile, in (0, 1); 0.5 is the median.
    level : float
        Confidence level.
    method : {"binomial-normal", "exact"}
        ``"binomial-normal"``: the thesis's interval (module docstring). ``"exact"``: the
        distribution-free interval from the exact binomial distribution,
        ``scipy.stats.quantile_test(...).confidence_interval``; a bound that no order statistic can
        give at this level (very small n) is NaN.

    Returns
    -------
    MedianInterval
    """
    if method not in _METHODS:
        raise ValueError(f"method must be one of {_METHODS}, got {method!r}")
    level = _check_level(level)
    x = as_sample(x, "x")
    if method == "exact":
        res = _st.quantile_test(x, q=float(np.quantile(x, q)), p=q)
        ci = res.confidence_interval(confidence_level=level)
        return MedianInterval(float(ci.low), float(ci.high))
    j, k = order_statistic_ranks(x.size, q, level)
    xs = np.sort(x)
    return MedianInterval(float(xs[j - 1]), float(xs[k - 1]))


def median_ci(x, level: float = 0.95, method: str = "binomial-normal") -> MedianInterval:
    """Confidence interval for the median (thesis §6.4.2); see :func:`quantile_ci`.

    Examples
    --------
    >>> median_ci(range(1, 101))
    MedianInterval(low=41.0, high=60.0)
    """
    return quantile_ci(x, 0.5, level, method)


def median_ci_coverage(
    draw: Callable[[np.random.Generator, tuple[int, int]], np.ndarray],
    true_median: float,
    n: int = 100,
    trials: int = 2000,
    level: float = 0.95,
    seed: int = 0,
) -> float:
    """Fraction of ``trials`` samples of size ``n`` whose binomial-normal interval holds the median.

    Vectorised: the samples are drawn as one ``(trials, n)`` array, ``draw(rng, shape)``.

    Examples
    --------
    >>> cover = median_ci_coverage(lambda rng, s: rng.exponential(size=s), np.log(2))
    >>> 0.93 <= cover <= 0.97
    True
    """
    if trials < 1:
        raise ValueError(f"trials must be positive, got {trials}")
    rng = np.random.default_rng(seed)
    samples = np.asarray(draw(rng, (trials, n)), dtype=float)
    if samples.shape != (trials, n):
        raise ValueError(f"draw returned shape {samples.shape}, expected {(trials, n)}")
    j, k = order_statistic_ranks(n, 0.5, level)
    xs = np.sort(samples, axis=1)
    covered = (xs[:, j - 1] <= true_median) & (true_median <= xs[:, k - 1])
    return float(covered.mean())
