"""The runs of Tables 4.1, 4.2 and 4.4 (hri_workbench.inverse.experiments)."""

from __future__ import annotations

import numpy as np
import pytest

import hri_workbench as hw
from hri_workbench.data.faces import identity_folds
from hri_workbench.inverse import experiments as c4
from hri_workbench.inverse import methods, thesis


def test_sizes_are_registered_for_every_profile():
    for name in hw.profiles.PROFILE_NAMES:
        s = hw.profile(name).inverse
        assert isinstance(s, c4.Chapter4Sizes) and s.runs >= 2
        assert 1.0 in s.fractions and 2 in s.k_values
    assert hw.profile("full").inverse.folds == 8  # the thesis's protocol
    assert hw.profile("full").inverse.hog_ir_components == 50


def test_the_old_names_are_still_importable_from_experiments():
    assert c4.identity_folds is identity_folds
    assert c4.Setup is methods.Setup and c4.THESIS_TABLE_4_1 is thesis.THESIS_TABLE_4_1
    assert set(c4.__all__) <= set(dir(c4))


def _fake_fit_predict(calls, fit_result):
    def fake(method, train, val, test, setup, *, seed=0, split_key=None, info=None, **kw):
        calls.append((method, len(train), split_key, dict(info)))
        result = fit_result(method, info["run"], len(test), 1.0)
        result.model = object()
        return result

    return fake


def test_table_4_1_pairs_every_method_on_each_runs_split(heads, monkeypatch, fit_result):
    calls = []
    monkeypatch.setattr(c4, "fit_predict", _fake_fit_predict(calls, fit_result))
    sizes = hw.profile("ci").inverse
    out = c4.run_table_4_1(
        heads, c4.Setup(None, {}, sizes), ["HOG-SVR", "VGG-IR-FT"], progress=False
    )
    assert [(m, key, info) for m, _, key, info in calls] == [
        (m, ("split", run), {"run": run})
        for run in range(sizes.runs)
        for m in ("HOG-SVR", "VGG-IR-FT")
    ]
    assert [r.model is None for r in out] == [True, False] * sizes.runs  # VGG-IR-FT keeps its model


def test_only_the_tracked_runs_vgg_ir_ft_tracks_read_outs(heads, monkeypatch, fit_result):
    overrides = []

    def fake(method, *parts, info=None, ir_overrides=None, **kw):
        overrides.append((method, info["run"], ir_overrides))
        return fit_result(method, info["run"], len(parts[2]), 1.0)

    monkeypatch.setattr(c4, "fit_predict", fake)
    setup = c4.Setup(None, {}, hw.profile("ci").inverse)
    methods_ = ["HOG-SVR", "VGG-IR-FT"]
    c4.run_table_4_1(heads, setup, methods_, progress=False, tracked_readouts=("full",))
    assert overrides == [
        ("HOG-SVR", 0, None),
        ("VGG-IR-FT", 0, {"tracked_readouts": ("full",)}),  # run 0: the variants table's split
        ("HOG-SVR", 1, None),
        ("VGG-IR-FT", 1, None),
    ]


def test_table_4_1_with_folds_takes_the_best_fold_for_hog_and_the_median_for_the_rest(
    heads, monkeypatch, fit_result
):
    calls = []
    monkeypatch.setattr(c4, "fit_predict", _fake_fit_predict(calls, fit_result))
    monkeypatch.setattr(
        c4,
        "fold_protocol",
        lambda data, n, seed, progress: {"folds": [(data, data, data)] * 3, "hog": 2, "cnn": 0},
    )
    sizes = hw.profile("full").inverse
    c4.run_table_4_1(heads, c4.Setup(None, {}, sizes), ["HOG-IR", "VGG-SVR"], progress=False)
    assert [info for *_, info in calls[:2]] == [{"run": 0, "fold": 2}, {"run": 0, "fold": 0}]
    assert len(calls) == 2 * sizes.runs


def test_table_4_4_reuses_the_full_training_set_run(heads, monkeypatch, fit_result):
    calls = []

    def fake(method, train, val, test, setup, *, seed=0, info=None, **kw):
        calls.append(len(train))
        return fit_result(method, info["run"], len(test), 1.0)

    monkeypatch.setattr(c4, "fit_predict", fake)
    sizes = hw.profile("ci").inverse
    setup = c4.Setup(None, {}, sizes)
    done = [fit_result("VGG-IR-FT", 0, 5, 9.0)]
    out = c4.run_table_4_4(heads, setup, done=done, progress=False)
    assert len(calls) == len(sizes.fractions) - 1  # 100 % is not trained again
    assert out[-1].mae["mean"] == 9.0 and out[-1].info["fraction"] == 1.0
    assert calls == sorted(calls)  # larger fractions, more images
    assert done[0].info == {"run": 0}  # the reused result is copied, not changed


def test_table_4_4_refuses_the_fold_protocol_without_its_own_set(heads):
    setup = c4.Setup(None, {}, hw.profile("full").inverse)
    with pytest.raises(ValueError, match="fraction_images"):
        c4.run_table_4_4(heads, setup, progress=False)
    setup = c4.Setup(None, {}, hw.profile("class").inverse)
    with pytest.raises(ValueError, match="image_size"):
        c4.run_table_4_4(heads, setup, progress=False)


def test_table_4_2_data_renders_each_pose_sampler(monkeypatch):
    seen = []
    monkeypatch.setattr(c4, "render_heads", lambda n, **kw: seen.append((n, kw)) or np.zeros(n))
    sizes = hw.profile("ci").inverse
    c4.table_4_2_data("s2g", sizes, 32)
    c4.table_4_2_data("biwi", sizes, 32, n_images=50)
    assert [(n, kw["pose"], kw["n_identities"], kw["seed"]) for n, kw in seen] == [
        (sizes.k_images, "s2g", sizes.k_identities, 42),
        (50, "biwi", sizes.k_identities, 42),
    ]
