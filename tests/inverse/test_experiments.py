"""The experiment wiring of chapter 4 (hri_workbench.inverse.experiments)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import hri_workbench as hw
from hri_workbench.inverse import experiments as c4


@pytest.fixture(scope="module")
def heads():
    return hw.data.faces.render_heads(
        120, n_identities=10, image_size=32, seed=3, n_workers=1, progress=False, use_cache=False
    )


def test_thesis_tables_hold_the_printed_numbers():
    t = c4.THESIS_TABLE_4_1
    assert list(t.index) == list(c4.METHODS)
    assert t.loc["VGG-IR-FT", "mean"] == 3.62 and t.loc["VGG-FCL-FT", "mean"] == 4.34
    # the printed means are the means of the three angles (to rounding)
    np.testing.assert_allclose(t[list(c4.ANGLES)].mean(axis=1), t["mean"], atol=0.011)
    assert c4.THESIS_TABLE_4_2.loc[("biwi", 2)].tolist()[:3] == [4.68, 3.12, 3.07]
    assert list(c4.THESIS_TABLE_4_4.index) == [0.2, 0.4, 0.6, 0.8, 1.0]


def test_sizes_are_registered_for_every_profile():
    for name in hw.profiles.PROFILE_NAMES:
        s = hw.profile(name).inverse
        assert isinstance(s, c4.Chapter4Sizes) and s.runs >= 2
        assert 1.0 in s.fractions and 2 in s.k_values
    assert hw.profile("full").inverse.folds == 8  # the thesis's protocol
    assert hw.profile("full").inverse.hog_ir_components == 50


def test_identity_folds_partition_the_people(heads):
    folds = c4.identity_folds(heads, 4, seed=0)
    people = np.concatenate(folds)
    assert sorted(people) == sorted(np.unique(heads.identity))
    assert len(set(people)) == len(people)
    with pytest.raises(ValueError, match="cannot fill"):
        c4.identity_folds(heads, 11)
    with pytest.raises(ValueError, match="n_folds"):
        c4.identity_folds(heads, 1)


def test_fold_protocol_ranks_folds_and_keeps_best_and_median(heads):
    scores = iter([5.0, 1.0, 3.0, 4.0, 2.0])
    seen = []

    def score(train, val, test):
        # the parts of a fold are disjoint in people, validation is 20 % of the training people
        parts = [set(np.unique(p.identity)) for p in (train, val, test)]
        assert not (parts[0] & parts[1] or parts[0] & parts[2] or parts[1] & parts[2])
        assert len(parts[1]) == max(1, round(0.2 * (len(parts[0]) + len(parts[1]))))
        seen.append(len(test))
        return next(scores)

    p = c4.fold_protocol(heads, 5, score=score, progress=False)
    assert p["order"] == [1, 4, 2, 3, 0]
    assert p["hog"] == 1 and p["cnn"] == 2  # best fold, median fold
    assert sum(seen) == len(heads)  # every image is tested once over the folds


def test_subsample_draws_the_fraction_without_repeats(heads):
    part = c4.subsample(heads, 0.25, seed=1)
    assert len(part) == 30 and len(np.unique(part.pose, axis=0)) == 30
    assert c4.subsample(heads, 1.0) is heads
    with pytest.raises(ValueError, match="fraction"):
        c4.subsample(heads, 0.0)


def _result(method, run, n, value):
    errors = np.full(n, value)
    mae = pd.Series({"pitch": value, "yaw": value, "roll": value, "mean": value})
    return c4.FitResult(method, np.zeros((n, 3)), errors, mae, 1.0, info={"run": run})


def test_pooled_errors_pair_runs_and_refuse_unpaired_results():
    res = [_result("A", 0, 3, 1.0), _result("B", 0, 3, 2.0), _result("A", 1, 2, 3.0)]
    with pytest.raises(ValueError, match="runs"):
        c4.pooled_errors(res, ["A", "B"])
    res.append(_result("B", 1, 4, 4.0))
    with pytest.raises(ValueError, match="not paired"):
        c4.pooled_errors(res, ["A", "B"])
    res[-1] = _result("B", 1, 2, 4.0)
    out = c4.pooled_errors(res, ["A", "B"])
    np.testing.assert_array_equal(out["A"], [1, 1, 1, 3, 3])
    np.testing.assert_array_equal(out["B"], [2, 2, 2, 4, 4])
    with pytest.raises(ValueError, match="no results"):
        c4.pooled_errors(res, ["C"])


def test_summary_table_gives_mean_and_std_over_runs():
    frame = c4.results_frame([_result("A", 0, 3, 1.0), _result("A", 1, 3, 3.0)])
    t = c4.summary_table(frame, "method")
    assert t.loc["A", "runs"] == 2 and t.loc["A", "mean"] == "2.00 ± 1.41"
    assert t.attrs["mean"].loc["A", "yaw"] == 2.0


def test_table_4_4_reuses_the_full_training_set_run(heads, monkeypatch):
    calls = []

    def fake(method, train, val, test, setup, *, seed=0, info=None, **kw):
        calls.append(len(train))
        return _result(method, info["run"], len(test), 1.0)

    monkeypatch.setattr(c4, "fit_predict", fake)
    sizes = hw.profile("ci").inverse
    setup = c4.Setup(None, {}, sizes)
    done = [_result("VGG-IR-FT", 0, 5, 9.0)]
    out = c4.run_table_4_4(heads, setup, done=done, progress=False)
    assert len(calls) == len(sizes.fractions) - 1  # 100 % is not trained again
    assert out[-1].mae["mean"] == 9.0 and out[-1].info["fraction"] == 1.0
    assert calls == sorted(calls)  # larger fractions, more images


def test_unknown_method_is_named(heads):
    setup = c4.Setup(None, {}, hw.profile("ci").inverse)
    with pytest.raises(ValueError, match="method must be one of"):
        c4.fit_predict("VGG-XYZ", heads, heads, heads, setup)


def test_mean_pose_and_hog_methods_on_tiny_heads(heads):
    train, val, test = c4.split_train_val_test(heads, seed=0)
    setup = c4.Setup(None, {}, hw.profile("ci").inverse)
    res = c4.run_methods(["(0°, 0°, 0°)", "HOG-SVR", "HOG-IR"], train, val, test, setup)
    assert [r.method for r in res] == ["(0°, 0°, 0°)", "HOG-SVR", "HOG-IR"]
    zero = res[0]
    np.testing.assert_array_equal(zero.predictions, 0.0)
    np.testing.assert_allclose(zero.mae["yaw"], np.abs(test.pose[:, 1]).mean())
    for r in res:
        assert r.predictions.shape == (len(test), 3) and np.isfinite(r.predictions).all()
        np.testing.assert_allclose(r.errors, np.abs(r.predictions - test.pose).mean(axis=1))
