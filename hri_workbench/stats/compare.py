"""The thesis's comparison tables: medians, 95% intervals, best/worst marks (§6.4, Tables 6.2–6.10).

:func:`compare` takes the paired per-sample errors of several configurations and returns one row
per configuration with its median, the confidence interval of §6.4.2, and the marks of §6.4.1:
stars (``*``, ``**``, ``***``) for the configurations that are significantly better than all
others with no significant difference between them, circles (``°``, ``°°``, ``°°°``) for the
significantly worst.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from ._validate import as_sample
from .hypothesis import holm, wilcoxon
from .intervals import median_ci

__all__ = ["compare", "marks_for"]

STAR, CIRCLE = "*", "°"


def marks_for(p: float, symbol: str = STAR) -> str:
    """``symbol`` once for p < 0.05, twice for p < 0.01, three times for p < 0.001 (§6.4.1)."""
    if not p < 0.05:
        return ""
    return symbol * (1 + (p < 0.01) + (p < 0.001))


def _group_from_ranking(order: list[int], better: np.ndarray) -> list[int] | None:
    """The leading group of ``order`` whose members each beat every outsider and tie each other.

    ``better[i, j]`` says that i is significantly better than j. At most one prefix can satisfy
    both conditions (a longer one would hold a member that the shorter one beats), so the first
    found is the group.
    """
    m = len(order)
    for size in range(1, m):
        group, rest = order[:size], order[size:]
        beats_all = all(better[i, j] for i in group for j in rest)
        ties = not any(better[i, j] for i in group for j in group if i != j)
        if beats_all and ties:
            return group
    return None


def compare(
    errors: Mapping[str, object],
    alpha: float = 0.05,
    *,
    lower_is_better: bool = True,
    level: float = 0.95,
    ci_method: str = "binomial-normal",
) -> pd.DataFrame:
    """Compare configurations on paired per-sample errors, as the tables of thesis chapter 6 do.

    Parameters
    ----------
    errors : mapping
        Configuration name → 1-D per-sample errors (or scores). All configurations are evaluated
        on the same test samples in the same order, so the samples are paired.
    alpha : float
        Family-wise error rate of the whole table.
    lower_is_better : bool
        True for errors (MAE, MSE), False for scores (success rate, reward).
    level, ci_method :
        Passed to :func:`hri_workbench.stats.median_ci`.

    Returns
    -------
    pandas.DataFrame
        One row per configuration, in the order given, with columns ``n``, ``median``,
        ``ci_low``, ``ci_high``, ``mark`` (``"***"``, ``"°°"``, ``""``), ``group`` (``"best"``,
        ``"worst"`` or ``""``) and ``p_value`` (for a marked configuration, the largest adjusted
        p-value of the comparisons that earned its mark). ``df.attrs`` holds ``"pvalues"``, the
        matrix of Holm-adjusted one-sided p-values (row i, column j: "i is better than j"),
        ``"raw_pvalues"``, and the arguments.

    Notes
    -----
    The procedure, written out since §6.4.1 states it in words:

    1. For every ordered pair (i, j) of the m configurations, a one-sided Wilcoxon signed-rank
       test of "i is better than j" on the paired errors (for errors, alternative ``less`` on
       e_i − e_j). The m(m − 1) p-values form one family, corrected by Holm's procedure; i is
       *significantly better* than j when the adjusted p-value is below ``alpha``.
    2. The configurations are ranked by median (ties broken by the mean). The *best group* is the
       leading set B of that ranking, 1 <= |B| < m, such that every member of B is significantly
       better than every configuration outside B, and no member of B is significantly better
       than another. Each member gets stars from the largest adjusted p-value of its comparisons
       with the outsiders: ``*`` below 0.05, ``**`` below 0.01, ``***`` below 0.001 (a p-value
       below ``alpha`` but not below 0.05, for ``alpha`` > 0.05, gets ``*``).
    3. The *worst group* is found the same way from the other end of the ranking and gets
       circles. It is not marked when it is exactly the complement of the best group (with two
       configurations, say), since the circles would only repeat the stars — which is what the
       thesis's tables do (Table 6.2, ResNet-50: one starred row, no circles).
    4. When all configurations are alike, no group exists and no row is marked.
    """
    if not isinstance(errors, Mapping):
        raise TypeError(
            f"errors must be a mapping configuration → errors, got {type(errors).__name__}"
        )
    if len(errors) < 2:
        raise ValueError(f"compare needs at least 2 configurations, got {len(errors)}")
    if not 0 < alpha < 1:
        raise ValueError(f"alpha must be in (0, 1), got {alpha!r}")
    names = [str(k) for k in errors]
    if len(set(names)) != len(names):
        raise ValueError(f"configuration names must be distinct as strings, got {names}")
    samples = [as_sample(v, f"errors[{k!r}]") for k, v in errors.items()]
    sizes = {name: s.size for name, s in zip(names, samples, strict=True)}
    if len(set(sizes.values())) != 1:
        raise ValueError(
            "paired errors must have one length for every configuration (the same test samples, "
            f"in the same order); got lengths {sizes}"
        )
    E = np.vstack(samples)
    m = len(names)
    alternative = "less" if lower_is_better else "greater"

    pairs = [(i, j) for i in range(m) for j in range(m) if i != j]
    raw = np.array([wilcoxon(E[i], E[j], alternative=alternative).pvalue for i, j in pairs])
    adjusted = holm(raw, alpha=alpha).pvalues
    P = np.full((m, m), np.nan)
    R = np.full((m, m), np.nan)
    for (i, j), p_raw, p_adj in zip(pairs, raw, adjusted, strict=True):
        R[i, j], P[i, j] = p_raw, p_adj
    better = np.nan_to_num(P, nan=1.0) < alpha

    medians = np.median(E, axis=1)
    means = E.mean(axis=1)
    sign = 1.0 if lower_is_better else -1.0
    order = sorted(range(m), key=lambda i: (sign * medians[i], sign * means[i], i))

    best = _group_from_ranking(order, better) or []
    worst = _group_from_ranking(order[::-1], better.T) or []
    if set(worst) & set(best) or (best and set(best) | set(worst) == set(range(m))):
        worst = []

    mark = [""] * m
    group = [""] * m
    p_mark = [np.nan] * m
    for members, symbol, label, worse_than in (
        (best, STAR, "best", False),
        (worst, CIRCLE, "worst", True),
    ):
        outsiders = [j for j in range(m) if j not in members]
        for i in members:
            p = max(P[j, i] if worse_than else P[i, j] for j in outsiders)
            p_mark[i] = p
            mark[i] = marks_for(p, symbol) or symbol  # below alpha > 0.05: one mark
            group[i] = label

    intervals = [median_ci(E[i], level=level, method=ci_method) for i in range(m)]
    table = pd.DataFrame(
        {
            "n": [E.shape[1]] * m,
            "median": medians,
            "ci_low": [ci.low for ci in intervals],
            "ci_high": [ci.high for ci in intervals],
            "mark": mark,
            "group": group,
            "p_value": p_mark,
        },
        index=pd.Index(names, name="configuration"),
    )
    table.attrs.update(
        pvalues=pd.DataFrame(P, index=names, columns=names),
        raw_pvalues=pd.DataFrame(R, index=names, columns=names),
        alpha=alpha,
        lower_is_better=lower_is_better,
        level=level,
        ci_method=ci_method,
    )
    return table
