"""The "what makes VGG-IR-FT work" table (hri_workbench.inverse.variants, issue 18)."""

from __future__ import annotations

import types

import numpy as np
import pandas as pd
import pytest

import hri_workbench as hw
from hri_workbench.inverse import methods, variants
from hri_workbench.inverse.protocol import split_train_val_test
from hri_workbench.regression.deep_ir import HISTORY_COLUMNS


def _model(best=1):
    h = pd.DataFrame({c: np.arange(3, dtype=float) for c in HISTORY_COLUMNS})
    h["iteration"] = [0, 1, 2]
    h["span_share"] = [0.01, 0.5, 0.7]
    return types.SimpleNamespace(history_=h, best_iteration_=best)


@pytest.fixture
def fake_fits(monkeypatch, fit_result):
    calls = []

    def fake(method, train, val, test, setup, *, seed=0, split_key=None, info=None, **kw):
        calls.append((method, seed, dict(info or {}), kw.get("ir_overrides")))
        r = fit_result(method, seed, len(test), 5.0 if method == "VGG-FCL-FT" else 7.0)
        r.info = dict(info or {})
        r.model = _model() if method == "VGG-IR-FT" else None
        return r

    monkeypatch.setattr(variants, "fit_predict", fake)
    return calls


def test_every_variant_is_fitted_beside_vgg_fcl_ft_on_the_same_split(heads, fake_fits):
    setup = methods.Setup(None, {}, hw.profile("ci").inverse)
    results, fcl = variants.run_ir_ft_variants(heads, setup, run=1)
    assert [r.info["variant"] for r in results] == list(variants.IR_FT_VARIANTS)
    assert [c[0] for c in fake_fits] == ["VGG-FCL-FT"] + ["VGG-IR-FT"] * len(results)
    assert all(c[1] == 1 for c in fake_fits)  # run 1's seed
    assert [c[3] or {} for c in fake_fits[1:]] == [v[1] for v in variants.IR_FT_VARIANTS.values()]
    table = variants.variants_table(results, fcl)
    assert list(table.index) == list(variants.IR_FT_VARIANTS)
    assert (table["VGG-FCL-FT mean"] == 5.0).all() and not table["beats VGG-FCL-FT"].any()
    assert (table["span share, kept"] == 0.5).all() and (table["span share, max"] == 0.7).all()
    hist = variants.variants_history(results)
    assert len(hist) == 3 * len(results) and hist.columns[0] == "variant"
    assert hist.groupby("variant")["kept"].sum().eq(1).all()


def test_table_4_1_fits_of_the_same_run_are_reused(heads, fake_fits, fit_result):
    setup = methods.Setup(None, {}, hw.profile("ci").inverse)
    fcl = fit_result("VGG-FCL-FT", 0, 10, 4.0)
    ir = fit_result("VGG-IR-FT", 0, 10, 6.0)
    ir.model = _model()
    other_run = fit_result("VGG-FCL-FT", 1, 10, 9.0)
    results, got = variants.run_ir_ft_variants(
        heads, setup, run=0, variants=["thesis", "smaller D"], done=[other_run, fcl, ir]
    )
    assert got is fcl
    assert results[0].mae["mean"] == 6.0 and results[0].info["variant"] == "thesis"
    assert [c[0] for c in fake_fits] == ["VGG-IR-FT"]  # only the smaller D is fitted


def test_a_read_out_variant_is_read_off_table_4_1s_tracked_fit(heads, fake_fits, fit_result):
    assert variants.TRACKED_READOUTS == ("full",)  # the one variant that changes only the read-out
    setup = methods.Setup(None, {}, hw.profile("ci").inverse)
    test = split_train_val_test(heads, seed=0)[2]
    asked = []

    def with_readout(cov):
        asked.append(cov)
        out = _model(best=2)
        out.history_["seconds"] = [1.0, 2.0, 4.0]
        out.predict = lambda X: np.full((len(X), 3), 1.0)
        return out

    ir = fit_result("VGG-IR-FT", 0, len(test), 6.0)
    ir.model = _model()
    ir.model.readouts_ = {"full": object()}
    ir.model.with_readout = with_readout
    fcl = fit_result("VGG-FCL-FT", 0, len(test), 4.0)
    results, _ = variants.run_ir_ft_variants(
        heads, setup, run=0, variants=["thesis", "full Σ read-out"], done=[fcl, ir]
    )
    assert fake_fits == [] and asked == ["full"]  # nothing trained
    full = results[1]
    assert full.info == {"run": 0, "variant": "full Σ read-out"}
    np.testing.assert_allclose(full.mae[["pitch", "yaw", "roll"]], np.abs(1.0 - test.pose).mean(0))
    assert full.seconds == 7.0  # its rows' time, as a training of its own would take
    assert variants.variants_table(results, fcl).loc["full Σ read-out", "kept iteration"] == 2
    # without a tracked read-out on the reused fit, the variant is trained
    del ir.model.readouts_
    variants.run_ir_ft_variants(heads, setup, run=0, variants=["full Σ read-out"], done=[fcl, ir])
    assert [(c[0], c[3]) for c in fake_fits] == [("VGG-IR-FT", {"readout_covariance": "full"})]


def test_unknown_variant_and_misplaced_overrides_are_errors(heads):
    setup = methods.Setup(None, {}, hw.profile("ci").inverse)
    with pytest.raises(ValueError, match="unknown variants"):
        variants.run_ir_ft_variants(heads, setup, variants=["bigger D"])
    train, val, test = split_train_val_test(heads, seed=0)
    with pytest.raises(ValueError, match="ir_overrides are for VGG-IR-FT"):
        methods.fit_predict("HOG-SVR", train, val, test, setup, ir_overrides={"whiten_pca": True})


def test_smaller_d_is_capped_by_the_setups_projection(heads, monkeypatch):
    seen = {}

    class Recorder:
        def __init__(self, backbone, config, **kw):
            seen["config"] = config

        def fit(self, *a):
            return self

        def predict(self, X):
            return np.zeros((len(X), 3))

    monkeypatch.setattr(methods, "DeepInverseRegressor", Recorder)
    setup = methods.Setup(None, {}, hw.profile("ci").inverse)
    train, val, test = split_train_val_test(heads, seed=0)
    methods.fit_predict("VGG-IR-FT", train, val, test, setup, ir_overrides={"proj_dim": 4096})
    assert seen["config"].proj_dim == max(1, min(512, len(train) // 4))
    methods.fit_predict("VGG-IR-FT", train, val, test, setup, ir_overrides={"proj_dim": 2})
    assert seen["config"].proj_dim == 2
