"""Checks of notebook ``exercises/06_statistics_exercises``: the statistics of thesis §6.4.

- :func:`check_median_ci` — the binomial order-statistic interval of the median (§6.4.2);
- :func:`check_holm` — Holm's step-down adjusted p-values (§6.4, ref. [72]);
- :func:`check_significance_marks` — the stars / circles of §6.4.1's tables.

The expected answers come from :mod:`hri_workbench.stats` (``median_ci``, ``holm``,
``marks_for``).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.stats import norm

from .. import stats
from .checking import Case, Mistake, run_check

__all__ = ["check_holm", "check_median_ci", "check_significance_marks"]

_CI_HINT = (
    "sort x; the order statistics are 1-based: j = ⌈nq − 1.96 √(nq(1−q))⌉ and "
    "k = ⌈nq + 1.96 √(nq(1−q))⌉ with q = 0.5, clipped to [1, n]; the interval is "
    "(x_(j), x_(k)), i.e. xs[j - 1], xs[k - 1] in Python (§6.4.2)"
)


def _ci_cases() -> list[Case]:
    rng = np.random.default_rng(602)
    samples = [
        ("1 … 100 in order (thesis example: ranks 41 and 60)", np.arange(1.0, 101.0), {}),
        ("100 exponential errors, unsorted", rng.exponential(size=100), {}),
        ("ties: 31 values, most of them equal", np.r_[np.repeat([1.0, 2.0, 3.0], [5, 20, 6])], {}),
        ("zeros: 20 errors, 12 of them 0", np.r_[np.zeros(12), rng.uniform(1, 2, 8)], {}),
        ("small sample, n = 3 (ranks clipped to [1, n])", rng.normal(size=3), {}),
        ("n = 57, level = 0.9", rng.normal(size=57), {"level": 0.9}),
        ("n = 1000, level = 0.99", rng.standard_t(3, size=1000), {"level": 0.99}),
    ]
    clip = (
        "for n = 3 the lower rank ⌈1.5 − 1.96 √0.75⌉ = 0 is below 1: clip both ranks to "
        "[1, n] (the interval is then the whole sample)"
    )
    return [
        Case(name, (x,), tuple(stats.median_ci(x, **kw)), kwargs=kw, hint=clip * ("n = 3" in name))
        for name, x, kw in samples
    ]


def _ranks(n: int, level: float) -> tuple[float, float]:
    z = 1.96 if level == 0.95 else float(norm.ppf((1 + level) / 2))
    return n / 2 - z * math.sqrt(n / 4), n / 2 + z * math.sqrt(n / 4)


def _ci_zero_based(x, level=0.95):
    xs = np.sort(np.asarray(x, dtype=float))
    lo, hi = (min(max(math.ceil(r), 0), len(xs) - 1) for r in _ranks(len(xs), level))
    return xs[lo], xs[hi]


def _ci_floor(x, level=0.95):
    xs = np.sort(np.asarray(x, dtype=float))
    lo, hi = (min(max(math.floor(r), 1), len(xs)) for r in _ranks(len(xs), level))
    return xs[lo - 1], xs[hi - 1]


def _ci_unsorted(x, level=0.95):
    xs = np.asarray(x, dtype=float)
    lo, hi = (min(max(math.ceil(r), 1), len(xs)) for r in _ranks(len(xs), level))
    return xs[lo - 1], xs[hi - 1]


_CI_MISTAKES = (
    Mistake(
        "you took xs[j] and xs[k]: the thesis's order statistics are 1-based, so the j-th "
        "smallest value is xs[j - 1] in Python (§6.4.2)",
        _ci_zero_based,
    ),
    Mistake(
        "you rounded the ranks down: §6.4.2 rounds both j and k *up*, j = ⌈nq − 1.96 √(nq(1−q))⌉",
        _ci_floor,
    ),
    Mistake(
        "the order statistics are those of the *sorted* sample: sort x before taking the j-th "
        "and k-th values",
        _ci_unsorted,
    ),
)


def check_median_ci(fn) -> bool:
    """Check ``fn(x, level=0.95) -> (low, high)`` against :func:`hri_workbench.stats.median_ci`.

    Thesis §6.4.2. Hidden cases: the thesis's worked example, unsorted samples, ties, zeros, a
    sample too small for the ranks (clipped to [1, n]), other levels. Prints what failed and
    returns False on a wrong answer; never raises.
    """
    return run_check(
        "check_median_ci",
        fn,
        _ci_cases(),
        hint=_CI_HINT,
        arg_names=("x",),
        mistakes=_CI_MISTAKES,
    )


# --------------------------------------------------------------------------------------------

_HOLM_HINT = (
    "Holm's step-down: sort the m p-values, multiply the i-th smallest (1-based) by m − i + 1, "
    "cap at 1, make the sequence non-decreasing with a running maximum, and put each adjusted "
    "p-value back at its hypothesis's place (§6.4, ref. [72])"
)


def _holm_cases() -> list[Case]:
    rng = np.random.default_rng(64)
    families = [
        ("four p-values in increasing order", np.array([0.001, 0.01, 0.02, 0.04])),
        ("unsorted: the answer keeps the input's order", np.array([0.04, 0.001, 0.3, 0.012])),
        ("ties: equal p-values", np.array([0.01, 0.02, 0.01, 0.02, 0.5])),
        ("zeros and ones", np.array([0.0, 1.0, 0.0, 0.2])),
        ("capping at 1: large p-values", np.array([0.3, 0.4, 0.6, 0.9])),
        ("monotonicity: a step-down that must not decrease", np.array([0.010, 0.011, 0.012])),
        ("a single test: nothing to correct", np.array([0.03])),
        ("30 p-values of a chapter-6 table", rng.uniform(0, 0.2, size=30) ** 2),
    ]
    return [Case(name, (p,), stats.holm(p).pvalues) for name, p in families]


def _bonferroni(p):
    p = np.asarray(p, dtype=float)
    return np.minimum(1.0, len(p) * p)


def _holm_no_running_max(p):
    p = np.asarray(p, dtype=float)
    order = np.argsort(p, kind="stable")
    out = np.empty(len(p))
    out[order] = np.minimum(1.0, (len(p) - np.arange(len(p))) * p[order])
    return out


def _holm_uncapped(p):
    p = np.asarray(p, dtype=float)
    order = np.argsort(p, kind="stable")
    out = np.empty(len(p))
    out[order] = np.maximum.accumulate((len(p) - np.arange(len(p))) * p[order])
    return out


def _holm_sorted_order(p):
    p = np.sort(np.asarray(p, dtype=float))
    return np.maximum.accumulate(np.minimum(1.0, (len(p) - np.arange(len(p))) * p))


_HOLM_MISTAKES = (
    Mistake(
        "that is Bonferroni's correction (every p-value times m): Holm's multiplies the i-th "
        "smallest by m − i + 1 only",
        _bonferroni,
    ),
    Mistake(
        "the adjusted p-values must be monotone: take the running maximum over the sorted "
        "order, adjusted p_(i) = max_{l ≤ i} (m − l + 1) p_(l)",
        _holm_no_running_max,
    ),
    Mistake("an adjusted p-value is a probability: cap it at 1", _holm_uncapped),
    Mistake(
        "the answer came back in sorted order: put each adjusted p-value back at the place of "
        "its p-value in the input",
        _holm_sorted_order,
    ),
)


def check_holm(fn) -> bool:
    """Check ``fn(pvalues) -> adjusted p-values`` against :func:`hri_workbench.stats.holm`.

    Holm's step-down procedure (§6.4): monotone, capped at 1, in the input's order. Hidden
    cases: sorted and unsorted families, ties, zeros and ones, capping, a single test. Prints
    what failed and returns False on a wrong answer; never raises.
    """
    return run_check(
        "check_holm",
        fn,
        _holm_cases(),
        hint=_HOLM_HINT,
        arg_names=("pvalues",),
        mistakes=_HOLM_MISTAKES,
    )


# --------------------------------------------------------------------------------------------

_MARKS_HINT = (
    "§6.4.1: one symbol for p < 0.05, two for p < 0.01, three for p < 0.001, none otherwise; "
    "the inequalities are strict"
)


def _marks_cases() -> list[Case]:
    values = [
        (0.2, "*"),
        (0.04, "*"),
        (0.004, "*"),
        (0.0004, "*"),
        (0.05, "*"),
        (0.01, "*"),
        (0.001, "°"),
        (0.0, "°"),
        (1.0, "°"),
    ]
    return [
        Case(f"p = {p:g}, symbol {s!r}", (p, s), stats.marks_for(p, s), hint=_MARKS_HINT)
        for p, s in values
    ]


def _marks_not_strict(p, symbol="*"):
    return symbol * ((p <= 0.05) + (p <= 0.01) + (p <= 0.001))


_MARKS_MISTAKES = (
    Mistake(
        "at the thresholds themselves: p = 0.05 earns no mark, p = 0.01 one, p = 0.001 two "
        "(the inequalities are strict, p < 0.05)",
        _marks_not_strict,
    ),
)


def check_significance_marks(fn) -> bool:
    """Check ``fn(p, symbol="*") -> marks`` against :func:`hri_workbench.stats.marks_for`.

    The stars (best group) and circles (worst group) of the chapter-6 tables (§6.4.1). Hidden
    cases: each band, the thresholds themselves, p = 0 and 1, both symbols.
    """
    return run_check(
        "check_significance_marks",
        fn,
        _marks_cases(),
        hint=_MARKS_HINT,
        arg_names=("p", "symbol"),
        mistakes=_MARKS_MISTAKES,
    )
