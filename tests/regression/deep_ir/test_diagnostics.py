"""The measures of the degenerate solution of eq. 4.9 (issue 18), and the read-out options."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from hri_workbench.regression.deep_ir import (
    DIAGNOSTIC_COLUMNS,
    HISTORY_COLUMNS,
    DeepInverseRegressor,
    span_share,
)
from hri_workbench.regression.deep_ir.diagnostics import diagnostics, pose_precision
from hri_workbench.regression.gllim import GLLiM

N, L, D = 400, 2, 40


@pytest.fixture(scope="module")
def inverse_map():
    rng = np.random.default_rng(0)
    return rng.normal(size=(D, L)), rng.normal(size=D)


def _features(rng, A, b, y, pose_error, noise=0.02):
    """What the M-network step converges to: φ = A ĝ + b, ĝ = y + its own error, plus noise."""
    g = y + pose_error * rng.normal(size=y.shape)
    return g @ A.T + b + noise * rng.normal(size=(len(y), D)), g


def test_span_share_tells_a_shared_pose_error_from_independent_noise(inverse_map):
    A, b = inverse_map
    rng = np.random.default_rng(1)
    y = rng.normal(size=(N, L))
    shared, _ = _features(rng, A, b, y, pose_error=0.1)
    # the same residual variance, independent across the D features
    scale = np.sqrt(0.1**2 * np.sum(A**2) / D)
    independent = y @ A.T + b + scale * rng.normal(size=(N, D))
    share = {}
    for name, x in (("shared", shared), ("independent", independent)):
        g = GLLiM(1, covariance_type="iso", random_state=0).fit(x, y)
        share[name] = span_share(x, y, g.A_, g.b_, g.responsibilities_)
    assert share["shared"] > 0.9  # the collapse: the residual is A (ĝ − y)
    assert share["independent"] < 2 * L / D
    assert 0 <= share["independent"] <= share["shared"] <= 1


def test_an_isotropic_read_out_amplifies_a_shared_error_and_a_held_out_full_one_shrinks_it(
    inverse_map,
):
    # training features fitted closely (small error), held-out and test ones not (as a network's)
    A, b = inverse_map
    rng = np.random.default_rng(2)
    y, y_hold, y_test = (rng.normal(size=(N, L)) for _ in range(3))
    x, _ = _features(rng, A, b, y, pose_error=0.1)
    x_hold, _ = _features(rng, A, b, y_hold, pose_error=1.0)
    x_test, g_test = _features(rng, A, b, y_test, pose_error=1.0)
    iso = GLLiM(1, covariance_type="iso", random_state=0).fit(x, y)
    d = diagnostics(iso, x, y, y)
    assert d["span_share"] > 0.9
    # the features claim to know y far better than the prior: E[y | x] shrinks nothing
    assert d["pose_precision_max"] > 100 * d["prior_precision_max"]
    assert np.all(pose_precision(iso) > 0)
    own_error = np.abs(g_test - y_test).mean()  # the network's own estimate, unshrunk
    iso_mae = np.abs(iso.predict(x_test) - y_test).mean()
    assert iso_mae > 0.95 * own_error
    # remedy: a full Σ_k fitted on residuals the network was not fitted to
    remedy = GLLiM(1, covariance_type="full", random_state=0).fit(x_hold, y_hold)
    assert np.abs(remedy.predict(x_test) - y_test).mean() < 0.85 * iso_mae


def test_history_has_the_diagnostics(heads, tiny_config, tiny_backbone):
    X, y, Xv, yv = heads
    reg = DeepInverseRegressor(tiny_backbone, tiny_config()).fit(X, y, Xv, yv)
    h = reg.history_
    assert list(h.columns) == list(HISTORY_COLUMNS)
    assert set(DIAGNOSTIC_COLUMNS) <= set(h.columns)
    assert h["span_share"].between(0, 1).all()
    np.testing.assert_allclose(h["span_share_independent"], 3 / reg.net_.out_dim)
    assert (h["pose_precision_min"] <= h["pose_precision_max"]).all()
    assert np.isfinite(h["ridge_val_mae"]).all()
    np.testing.assert_allclose(h["theta_val_mae"], h["val_mae"])  # no separate read-out
    axes = reg.plot_collapse()
    assert len(axes) == 3


def test_read_out_options(heads, tiny_config, tiny_backbone):
    X, y, Xv, yv = heads
    cfg = tiny_config(readout_covariance="full", readout_holdout=0.5)
    reg = DeepInverseRegressor(tiny_backbone, cfg).fit(X, y, Xv, yv)
    assert reg.gllim_.covariance_type == "full"
    assert reg.gllim_.n_features_in_ == reg.net_.out_dim
    assert len(reg.initial_posteriors_) == len(X) - 28  # half of 56 held out
    assert reg.predict(Xv).shape == (len(Xv), 3)
    same_features = DeepInverseRegressor(tiny_backbone, tiny_config(readout_covariance="diag")).fit(
        X, y, Xv, yv
    )
    assert same_features.gllim_.covariance_type == "diag"
    assert not np.allclose(
        same_features.history_["theta_val_mae"], same_features.history_["val_mae"]
    )


def test_read_out_option_errors(heads, tiny_config, tiny_backbone):
    X, y, _, _ = heads
    with pytest.raises(ValueError, match="readout_covariance"):
        tiny_config(readout_covariance="spherical")
    with pytest.raises(ValueError, match="readout_holdout"):
        tiny_config(readout_holdout=1.0)
    with pytest.raises(ValueError, match="readout_holdout"):
        tiny_config(readout_holdout=-0.1)
    small = tiny_config(readout_holdout=0.1)  # 6 of 56 images: fewer than K (L + 2) = 10
    with pytest.raises(ValueError, match=r"each part needs at least K \(L \+ 2\) = 10"):
        DeepInverseRegressor(tiny_backbone, small).fit(X, y)


def test_the_m_network_step_moves_the_residual_into_span_a(heads, tiny_config, tiny_backbone):
    # issue 18 in miniature: from the whitened PCA start the residual share in span(A_k) starts
    # near L/D (independent noise) and the authors' SGD M-network steps drive it far above
    from hri_workbench.regression.training import TrainConfig

    X, y, Xv, yv = heads
    step = TrainConfig(
        optimizer="sgd", lr=0.1, nesterov=True, batch_size=16, max_epochs=2, progress=False
    )
    cfg = tiny_config(whiten_pca=True, max_outer=3, patience=5, network=step)
    h = DeepInverseRegressor(tiny_backbone, cfg).fit(X, y, Xv, yv).history_
    assert h["span_share"].iloc[0] < 2 * h["span_share_independent"].iloc[0]
    assert h["span_share"].iloc[1:].max() > 0.6


def test_a_tracked_read_out_is_the_fit_with_that_read_out(heads, tiny_config, tiny_backbone):
    X, y, Xv, yv = heads
    kw = dict(max_outer=4, frozen_e_steps=1, patience=1)

    def fit(**more):
        return DeepInverseRegressor(tiny_backbone, tiny_config(**kw, **more)).fit(X, y, Xv, yv)

    def same_fit(a, b):
        keep = [c for c in HISTORY_COLUMNS if c != "seconds"]
        pd.testing.assert_frame_equal(a.history_[keep], b.history_[keep])
        assert (a.best_iteration_, a.stopped_early_) == (b.best_iteration_, b.stopped_early_)
        assert a.gllim_.covariance_type == b.gllim_.covariance_type
        assert len(a.posteriors_) == len(b.posteriors_) == len(a.history_) - 1
        np.testing.assert_allclose(a.predict(Xv), b.predict(Xv), rtol=1e-6, atol=1e-6)

    plain, full, diag = fit(), fit(readout_covariance="full"), fit(readout_covariance="diag")
    # the two cases: a tracked read-out that stops before the predicting one, and one after it
    assert len(full.history_) < len(plain.history_) and len(full.history_) < len(diag.history_)
    first = fit(tracked_readouts=("full",))
    second = fit(readout_covariance="full", tracked_readouts=("diag",))
    # the predicting read-out is untouched by the read-outs tracked beside it ...
    same_fit(first, plain)
    same_fit(second, full)
    # ... and each tracked one is the fit with that read-out, without training the network again
    same_fit(first.with_readout("full"), full)
    same_fit(second.with_readout("diag"), diag)
    assert first.with_readout("full").config.readout_covariance == "full"
    same_fit(first, plain)  # with_readout left it as it was
    with pytest.raises(ValueError, match=r"read-out 'iso' was not tracked by this fit"):
        first.with_readout("iso")
    assert plain.readouts_ == {}


def test_tracked_read_out_errors(tiny_config):
    with pytest.raises(ValueError, match=r"a tuple of covariance types.*\('full',\)"):
        tiny_config(tracked_readouts="full")
    with pytest.raises(ValueError, match="tracked_readouts"):
        tiny_config(tracked_readouts=("spherical",))
