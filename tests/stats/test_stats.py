"""Statistics of thesis §6.4: equal to scipy / statsmodels, known answers, constructed tables."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats as st
from statsmodels.stats.multitest import multipletests

import hri_workbench as hw
from hri_workbench.stats import compare, holm, median_ci, wilcoxon

# -- Wilcoxon and Holm: the same numbers as the libraries underneath ---------------------------


@pytest.mark.parametrize("alternative", ["two-sided", "less", "greater"])
@pytest.mark.parametrize("n", [12, 80, 400])
def test_wilcoxon_equals_scipy(alternative, n):
    rng = np.random.default_rng(n)
    a = rng.lognormal(size=n)
    b = a * rng.lognormal(0.1, 0.3, size=n)
    ours = wilcoxon(a, b, alternative=alternative)
    ref = st.wilcoxon(a, b, alternative=alternative)
    assert ours.pvalue == pytest.approx(ref.pvalue, rel=1e-12)
    assert ours.statistic == pytest.approx(ref.statistic)
    assert ours.n_nonzero == n


def test_wilcoxon_of_identical_samples_has_no_evidence():
    x = np.arange(10.0)
    assert wilcoxon(x, x).pvalue == 1.0


def test_holm_equals_statsmodels():
    rng = np.random.default_rng(0)
    p = np.concatenate([rng.uniform(0, 0.01, 5), rng.uniform(0, 1, 15)])
    rng.shuffle(p)
    ours = holm(p, alpha=0.05)
    reject, adjusted, _, _ = multipletests(p, alpha=0.05, method="holm")
    np.testing.assert_allclose(ours.pvalues, adjusted, rtol=0, atol=0)
    np.testing.assert_array_equal(ours.reject, reject)
    assert ours.reject.any() and not ours.reject.all()


def test_holm_by_hand():
    # sorted p: 0.01, 0.02, 0.04 → adjusted 3·0.01, max(0.03, 2·0.02), max(0.04, 1·0.04)
    assert holm([0.04, 0.01, 0.02]).pvalues.tolist() == pytest.approx([0.04, 0.03, 0.04])


# -- Errors that name what was wrong -----------------------------------------------------------


def test_unpaired_lengths_are_refused():
    with pytest.raises(ValueError, match="same length: a has 3, b has 4"):
        wilcoxon([1, 2, 3], [1, 2, 3, 4])


def test_nans_are_refused_with_their_position():
    with pytest.raises(ValueError, match=r"b holds 1 NaN.*index 2"):
        wilcoxon([1, 2, 3], [1, 2, np.nan])
    with pytest.raises(ValueError, match="NaN"):
        median_ci([1.0, np.nan, 3.0])


def test_fewer_than_two_samples_are_refused():
    with pytest.raises(ValueError, match="at least 2 values, got 1"):
        median_ci([1.0])
    with pytest.raises(ValueError, match="at least 2 values"):
        wilcoxon([1.0], [2.0])


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="alternative"):
        wilcoxon([1, 2], [2, 3], alternative="bigger")
    with pytest.raises(ValueError, match="one-dimensional"):
        median_ci(np.ones((3, 3)))
    with pytest.raises(ValueError, match=r"pvalues\[1\]"):
        holm([0.1, 1.5])
    with pytest.raises(ValueError, match="method"):
        median_ci([1, 2, 3], method="bootstrap")
    with pytest.raises(ValueError, match="level"):
        median_ci([1, 2, 3], level=95)


# -- Median intervals (§6.4.2) -----------------------------------------------------------------


def test_median_ci_known_answer():
    # n = 100: j = ceil(50 − 1.96·5) = 41, k = ceil(50 + 1.96·5) = 60
    assert hw.stats.order_statistic_ranks(100) == (41, 60)
    rng = np.random.default_rng(0)
    x = rng.permutation(np.arange(1.0, 101.0))
    assert tuple(median_ci(x)) == (41.0, 60.0)
    # n = 30: 15 ∓ 1.96·sqrt(7.5) = 9.63, 20.37 → 10, 21
    assert hw.stats.order_statistic_ranks(30) == (10, 21)


def test_small_samples_clip_to_the_data_range():
    assert hw.stats.order_statistic_ranks(3) == (1, 3)
    assert tuple(median_ci([5.0, 1.0, 3.0])) == (1.0, 5.0)


def test_exact_method_is_scipys_quantile_test():
    x = np.random.default_rng(1).exponential(size=57)
    ref = st.quantile_test(x, q=np.median(x), p=0.5).confidence_interval(0.95)
    assert tuple(median_ci(x, method="exact")) == (ref.low, ref.high)


def test_95_percent_interval_covers_a_skewed_median():
    rng = np.random.default_rng(2018)
    true_median = np.log(2)  # of the standard exponential
    hits = 0
    for _ in range(2000):
        lo, hi = median_ci(rng.exponential(size=100))
        hits += lo <= true_median <= hi
    assert hits / 2000 >= 0.93


def test_vectorised_coverage_equals_the_loop():
    def draw(rng, shape):
        return rng.lognormal(0.0, 1.0, size=shape)

    vectorised = hw.stats.median_ci_coverage(draw, 1.0, n=50, trials=300, seed=7)
    samples = draw(np.random.default_rng(7), (300, 50))
    loop = np.mean([lo <= 1.0 <= hi for lo, hi in map(median_ci, samples)])
    assert vectorised == loop


def test_wider_level_gives_a_wider_interval():
    x = np.random.default_rng(3).normal(size=200)
    lo90, hi90 = median_ci(x, level=0.90)
    lo99, hi99 = median_ci(x, level=0.99)
    assert lo99 <= lo90 and hi90 <= hi99 and (lo99 < lo90 or hi90 < hi99)


# -- compare(): the starred tables -------------------------------------------------------------


def _errors(scales, n=300, seed=0):
    return hw.stats.toy.paired_errors(scales, n, seed=seed)


def _marks(table):
    return table["mark"].to_dict()


def test_one_clear_winner():
    table = compare(_errors({"A": 0.5, "B": 1.0, "C": 1.0}))
    assert _marks(table) == {"A": "***", "B": "", "C": ""}
    assert table.loc["A", "group"] == "best"
    assert table.loc["A", "p_value"] < 0.001


def test_two_tied_winners_and_a_loser():
    table = compare(_errors({"A": 0.5, "B": 0.5, "C": 1.0, "D": 1.0, "E": 2.0}))
    assert _marks(table) == {"A": "***", "B": "***", "C": "", "D": "", "E": "°°°"}
    assert table.loc["E", "group"] == "worst"


def test_a_clear_loser():
    # as Table 6.4 (Parse) does: a starred best, a circled worst, the others plain
    table = compare(_errors({"A": 0.5, "B": 1.0, "C": 1.0, "D": 3.0}))
    assert _marks(table) == {"A": "***", "B": "", "C": "", "D": "°°°"}
    assert table.loc["D", "p_value"] < 0.001


def test_a_loser_among_equals_stars_the_others():
    # §6.4.1: the stars go to "those configurations [that] are significantly better than the
    # others but [with] no statistically significant differences between them"; the circles
    # would only repeat that, so the loser is left plain
    table = compare(_errors({"A": 1.0, "B": 1.0, "C": 1.0, "D": 3.0}))
    assert _marks(table) == {"A": "***", "B": "***", "C": "***", "D": ""}


def test_all_equal_gives_no_marks():
    x = np.random.default_rng(0).lognormal(size=100)
    assert set(compare({"A": x, "B": x.copy(), "C": x.copy()})["mark"]) == {""}
    table = compare(_errors({"A": 1.0, "B": 1.0, "C": 1.0, "D": 1.0}))
    assert set(table["mark"]) == {""}


def test_two_configurations_get_stars_but_no_circles():
    # as Table 6.2 does for ResNet-50: the better row is starred, the other is left plain
    assert _marks(compare(_errors({"A": 1.0, "B": 2.0}))) == {"A": "***", "B": ""}


def test_scores_where_higher_is_better():
    errs = _errors({"A": 2.0, "B": 1.0, "C": 1.0})
    assert _marks(compare(errs, lower_is_better=False)) == {"A": "***", "B": "", "C": ""}


def test_marks_do_not_depend_on_the_order_of_the_configurations():
    errs = _errors({"A": 0.5, "B": 0.5, "C": 1.0, "D": 1.0, "E": 2.0})
    shuffled = {k: errs[k] for k in ["D", "B", "E", "A", "C"]}
    assert _marks(compare(errs)) == _marks(compare(shuffled))
    assert list(compare(shuffled).index) == ["D", "B", "E", "A", "C"]  # rows keep the given order


def test_a_weak_difference_gets_fewer_stars():
    rng = np.random.default_rng(5)
    base = rng.lognormal(size=60)
    errs = {"A": base * rng.lognormal(-0.12, 0.3, 60), "B": base * rng.lognormal(0, 0.3, 60)}
    table = compare(errs)
    p = table.attrs["pvalues"].loc["A", "B"]
    assert 0.001 <= p < 0.05, "the constructed case should be significant but not strongly so"
    assert table.loc["A", "mark"] == hw.stats.marks_for(p)
    assert hw.stats.marks_for(p) in {"*", "**"}


def test_marks_for_thresholds():
    assert [hw.stats.marks_for(p) for p in (0.2, 0.04, 0.009, 0.0009)] == ["", "*", "**", "***"]
    assert hw.stats.marks_for(0.0009, "°") == "°°°"


def test_pvalue_matrix_is_holm_adjusted_one_sided_wilcoxon():
    errs = _errors({"A": 1.0, "B": 1.1, "C": 1.3}, n=80)
    table = compare(errs)
    names = list(errs)
    pairs = [(i, j) for i in names for j in names if i != j]
    raw = [st.wilcoxon(errs[i], errs[j], alternative="less").pvalue for i, j in pairs]
    adjusted = multipletests(raw, method="holm")[1]
    for (i, j), p_raw, p_adj in zip(pairs, raw, adjusted, strict=True):
        assert table.attrs["raw_pvalues"].loc[i, j] == pytest.approx(p_raw)
        assert table.attrs["pvalues"].loc[i, j] == pytest.approx(p_adj)


def test_table_columns_and_intervals():
    errs = _errors({"A": 1.0, "B": 2.0}, n=100)
    table = compare(errs)
    assert list(table.columns) == ["n", "median", "ci_low", "ci_high", "mark", "group", "p_value"]
    assert tuple(table.loc["B", ["ci_low", "ci_high"]]) == tuple(median_ci(errs["B"]))
    assert table.loc["A", "median"] == np.median(errs["A"])


def test_compare_input_errors():
    with pytest.raises(ValueError, match="at least 2 configurations"):
        compare({"A": [1, 2, 3]})
    with pytest.raises(ValueError, match=r"one length.*'A': 3, 'B': 2"):
        compare({"A": [1, 2, 3], "B": [1, 2]})
    with pytest.raises(ValueError, match=r"errors\['B'\] holds 1 NaN"):
        compare({"A": [1, 2, 3], "B": [1, np.nan, 3]})
    with pytest.raises(TypeError, match="mapping"):
        compare([[1, 2], [3, 4]])


# -- Tables ------------------------------------------------------------------------------------


def test_mean_std_over_runs():
    runs = pd.DataFrame(
        {
            "net": ["EFNet"] * 3 + ["LFNet"] * 2 + ["VisNet"],
            "reward": [1.0, 2.0, 3.0, 1.5, 2.5, 0.7],
        }
    )
    out = hw.stats.tables.mean_std(runs, value="reward", by="net")
    assert out.loc["EFNet", "mean"] == 2.0 and out.loc["EFNet", "std"] == 1.0
    assert out.loc["EFNet", "text"] == "2.00 ± 1.00"
    assert out.loc["LFNet", "runs"] == 2
    assert out.loc["VisNet", "text"] == "0.70"  # one run: no spread to report
    with pytest.raises(KeyError, match="'score'"):
        hw.stats.tables.mean_std(runs, value="score", by="net")


def test_bracket_notation_in_text_html_and_latex():
    table = compare(_errors({"A": 0.5, "B": 1.0, "C": 1.0, "D": 3.0}))
    text = hw.stats.tables.bracket(table)
    lo, hi = table.loc["A", ["ci_low", "ci_high"]]
    assert text["A"] == f"[{lo:.2f} {hi:.2f}]***"
    assert text["B"] == "[{:.2f} {:.2f}]".format(*table.loc["B", ["ci_low", "ci_high"]])
    html = hw.stats.tables.to_html(table)
    assert f"[{lo:.2f} {hi:.2f}]<sup>***</sup>" in html and "<sup>°°°</sup>" in html
    assert html._repr_html_() == str(html)
    latex = hw.stats.tables.to_latex(table, caption="Toy 50% case")
    assert f"[{lo:.2f} {hi:.2f}]$^{{***}}$" in latex
    assert r"$^{\circ\circ\circ}$" in latex
    assert r"\caption{Toy 50\% case}" in latex and r"95\% CI" in latex


def test_latex_escapes_configuration_names():
    table = compare({"a_b & c": [1.0, 2.0, 3.0], "d": [1.5, 2.5, 3.5]})
    assert r"a\_b \& c" in hw.stats.tables.to_latex(table)


def test_renderers_refuse_other_tables():
    with pytest.raises(ValueError, match="not a compare"):
        hw.stats.tables.bracket(pd.DataFrame({"x": [1]}))
