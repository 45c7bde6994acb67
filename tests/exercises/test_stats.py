"""Chapter 6's checks accept the reference solutions and reject typical wrong answers."""

from __future__ import annotations

import math
from statistics import NormalDist

import numpy as np

import hri_workbench as hw
from hri_workbench.exercises import solutions


def test_the_reference_solutions_pass(shown):
    assert shown(hw.exercises.check_median_ci, solutions.median_ci) == (
        True,
        "✓ check_median_ci: all 7 cases pass.\n",
    )
    assert shown(hw.exercises.check_holm, solutions.holm)[0]
    assert shown(hw.exercises.check_significance_marks, solutions.significance_marks)[0]


def test_the_reference_median_ci_is_the_packages_on_other_samples():
    rng = np.random.default_rng(0)
    for n in (2, 7, 8, 33, 100, 501):
        x = rng.gamma(2.0, size=n)
        for level in (0.95, 0.9, 0.99):
            assert solutions.median_ci(x, level) == tuple(hw.stats.median_ci(x, level))


def _ranks(n, level=0.95):
    z = 1.96 if level == 0.95 else NormalDist().inv_cdf((1 + level) / 2)
    return n / 2 - z * math.sqrt(n / 4), n / 2 + z * math.sqrt(n / 4)


def test_an_off_by_one_order_statistic_is_named(shown):
    def median_ci(x, level=0.95):
        xs = np.sort(x)
        j, k = (math.ceil(r) for r in _ranks(len(xs)))
        return xs[j], xs[k]  # 0-based: one rank too far

    ok, out = shown(hw.exercises.check_median_ci, median_ci)
    assert not ok
    assert "case '1 … 100 in order (thesis example: ranks 41 and 60)' fails" in out
    assert "expected: (41, 60)" in out and "got:      (42, 61)" in out
    assert "the thesis's order statistics are 1-based" in out


def test_ranks_rounded_down_are_named(shown):
    def median_ci(x, level=0.95):
        xs = np.sort(x)
        j, k = (max(int(r), 1) for r in _ranks(len(xs)))
        return xs[j - 1], xs[min(k, len(xs)) - 1]

    ok, out = shown(hw.exercises.check_median_ci, median_ci)
    assert not ok and "you rounded the ranks down" in out


def test_a_median_ci_that_forgets_to_clip_small_samples_fails_on_that_case(shown):
    def median_ci(x, level=0.95):
        xs = np.sort(x)
        j, k = (math.ceil(r) for r in _ranks(len(xs), level))
        return xs[j - 1], xs[k - 1]  # n = 3: j = 0, so xs[-1] is the maximum

    ok, out = shown(hw.exercises.check_median_ci, median_ci)
    assert not ok and "small sample, n = 3 (ranks clipped to [1, n])" in out
    assert "the lower rank ⌈1.5 − 1.96 √0.75⌉ = 0 is below 1" in out


def test_bonferroni_is_not_holm(shown):
    ok, out = shown(hw.exercises.check_holm, lambda p: np.minimum(1, len(p) * np.asarray(p)))
    assert not ok and "that is Bonferroni's correction" in out


def test_holm_without_the_running_maximum_is_named(shown):
    def holm(pvalues):
        p = np.asarray(pvalues, dtype=float)
        order = np.argsort(p)
        out = np.empty(len(p))
        out[order] = np.minimum(1, (len(p) - np.arange(len(p))) * p[order])
        return out

    ok, out = shown(hw.exercises.check_holm, holm)
    assert not ok and "the adjusted p-values must be monotone" in out


def test_holm_in_sorted_order_is_named(shown):
    def holm(pvalues):
        p = np.sort(pvalues)
        return np.minimum(1, np.maximum.accumulate((len(p) - np.arange(len(p))) * p))

    ok, out = shown(hw.exercises.check_holm, holm)
    assert not ok and "unsorted: the answer keeps the input's order" in out
    assert "put each adjusted p-value back" in out


def test_holm_uncapped_is_named(shown):
    def holm(pvalues):
        p = np.asarray(pvalues, dtype=float)
        order = np.argsort(p, kind="stable")
        out = np.empty(len(p))
        out[order] = np.maximum.accumulate((len(p) - np.arange(len(p))) * p[order])
        return out

    ok, out = shown(hw.exercises.check_holm, holm)
    assert not ok and "cap it at 1" in out


def test_non_strict_thresholds_and_wrong_symbols_are_caught(shown):
    ok, out = shown(
        hw.exercises.check_significance_marks,
        lambda p, symbol="*": symbol * ((p <= 0.05) + (p <= 0.01) + (p <= 0.001)),
    )
    assert not ok and "p = 0.05 earns no mark" in out
    ok, out = shown(
        hw.exercises.check_significance_marks,
        lambda p, symbol="*": "*" * ((p < 0.05) + (p < 0.01) + (p < 0.001)),
    )
    assert not ok and "symbol = '°'" in out and "expected: '°°'" in out
