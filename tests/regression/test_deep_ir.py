"""Deep inverse regression (VGG-IR-FT, thesis §4.3–4.5, Algorithm 1) on tiny rendered heads."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch

import hri_workbench as hw
from hri_workbench.regression import deep_ir
from hri_workbench.regression.backbones import BackboneConfig, build_backbone
from hri_workbench.regression.deep_ir import (
    HISTORY_COLUMNS,
    DeepInverseRegressor,
    DeepIRConfig,
    DeepIRNet,
    inverse_regression_loss,
    network_targets,
)
from hri_workbench.regression.gllim import GLLiM
from hri_workbench.regression.training import TrainConfig, images_to_tensor, weighted_l2

TINY = BackboneConfig(arch="vgg16", width=0.125, input_size=32, conv_batch_norm=True)
STEP = TrainConfig(max_epochs=1, batch_size=16, progress=False)


def tiny_config(**kw) -> DeepIRConfig:
    base = dict(
        n_components=2,
        proj_dim=16,
        em_iterations=30,
        frozen_e_steps=1,
        max_outer=1,
        patience=2,
        network=STEP,
        progress=False,
    )
    return DeepIRConfig(**{**base, **kw})


@pytest.fixture(scope="module")
def heads():
    data = hw.data.faces.render_heads(
        80, n_identities=6, image_size=32, seed=4, n_workers=1, progress=False, use_cache=False
    )
    return data.images[:56], data.pose[:56], data.images[56:], data.pose[56:]


# ------------------------------------------------------------------ eq. 4.9 as a weighted L2


@pytest.mark.parametrize("diagonal", [False, True])
def test_eq_4_9_is_a_weighted_l2_up_to_a_constant(diagonal):
    rng = np.random.default_rng(0)
    N, K, D, L = 7, 3, 5, 2
    mu = rng.dirichlet(np.ones(K), size=N)
    lam = rng.uniform(0.5, 3.0, size=(K, D) if diagonal else K)
    A, b, y = rng.normal(size=(K, D, L)), rng.normal(size=(K, D)), rng.normal(size=(N, L))
    targets, weights = network_targets(y, mu, A, b, lam)
    assert weights.shape == ((N, D) if diagonal else (N,))

    def both(phi_np):
        phi = torch.tensor(phi_np, dtype=torch.float64, requires_grad=True)
        direct = inverse_regression_loss(phi, y, mu, A, b, lam)
        (g_direct,) = torch.autograd.grad(direct, phi)
        phi2 = phi.detach().clone().requires_grad_(True)
        w = torch.as_tensor(weights)
        w = w[:, None] if w.ndim == 1 else w
        reduced = (w * (phi2 - torch.as_tensor(targets)) ** 2).sum()
        (g_reduced,) = torch.autograd.grad(reduced, phi2)
        return float(direct.detach()), float(reduced.detach()), g_direct, g_reduced

    d1, r1, gd, gr = both(rng.normal(size=(N, D)))
    torch.testing.assert_close(gd, gr, rtol=1e-10, atol=1e-10)
    d2, r2, _, _ = both(rng.normal(size=(N, D)) * 3)
    assert d1 - r1 == pytest.approx(d2 - r2, rel=1e-10)  # the gap does not depend on φ
    # training.fit's loss with these weights is the same objective divided by N·D
    phi = torch.as_tensor(rng.normal(size=(N, D)))
    w = torch.as_tensor(weights)
    value = weighted_l2(phi, torch.as_tensor(targets), w) * N * D
    expected = ((w[:, None] if w.ndim == 1 else w) * (phi - torch.as_tensor(targets)) ** 2).sum()
    torch.testing.assert_close(value, expected)


# ------------------------------------------------------------------ the network


def test_pca_initialisation_matches_sklearn(heads):
    X = heads[0]
    torch.manual_seed(0)
    net = DeepIRNet(build_backbone(TINY), proj_dim=16)
    pca = net.init_projection(X)
    net.eval()
    with torch.no_grad():
        x = images_to_tensor(X)
        trunk = net.trunk_features(x)
        proj = net.proj(trunk).numpy()
        phi = net(x).numpy()
    expected = pca.transform(trunk.numpy().astype(np.float64))
    np.testing.assert_allclose(proj, expected, atol=1e-4, rtol=1e-4)
    # BN starts by whitening the scores: (score − 0) / √(explained variance + eps)
    white = expected / np.sqrt(pca.explained_variance_ + net.bn.eps)
    np.testing.assert_allclose(phi, white, atol=1e-4, rtol=1e-4)
    np.testing.assert_allclose(phi.std(axis=0, ddof=1), 1.0, rtol=1e-2)  # eps aside
    assert net.out_dim == 16 and pca.n_components_ == 16
    # the backbone's own head is not trained; its frozen blocks stay frozen
    trainable = {id(p) for p in net.trainable_parameters()}
    assert id(net.backbone.reg.weight) not in trainable
    assert id(net.proj.weight) in trainable and id(net.bn.weight) in trainable
    assert not any(p.requires_grad for p in net.backbone.cb1.parameters())


def test_projection_is_capped_by_the_feature_dimension_and_needs_enough_images(heads):
    trunk = build_backbone(TINY)
    assert DeepIRNet(trunk, proj_dim=10_000).out_dim == trunk.feature_dim
    with pytest.raises(ValueError, match="at least proj_dim = 16 images"):
        DeepIRNet(build_backbone(TINY), proj_dim=16).init_projection(heads[0][:10])


# ------------------------------------------------------------------ the EM


def test_fit_predict_history_and_frozen_e_step(heads):
    X, y, Xv, yv = heads
    reg = DeepInverseRegressor(TINY, tiny_config(max_outer=2, patience=5, frozen_e_steps=1))
    reg.fit(X, y, Xv, yv)
    pred = reg.predict(Xv)
    assert pred.shape == yv.shape and np.isfinite(pred).all()
    assert reg.features(Xv[:3]).shape == (3, 16)

    h = reg.history_
    assert list(h.columns) == list(HISTORY_COLUMNS)
    assert list(h["iteration"]) == [0, 1, 2]
    assert list(h["e_step_frozen"]) == [True, False, False]
    assert np.isnan(h["net_loss"][0]) and np.isfinite(h["net_loss"][1:]).all()
    assert (h["gllim_iterations"][h["e_step_frozen"]] == 1).all()
    assert np.isfinite(h[["log_likelihood", "train_mae", "val_mae"]].to_numpy()).all()
    best = int(h["val_mae"].idxmin())
    assert reg.best_iteration_ == best
    np.testing.assert_allclose(
        np.abs(pred - yv).mean(), h["val_mae"][best], rtol=1e-4
    )  # the kept network and GLLiM are those of the best row

    # frozen E-step: the first network step uses μ⁽⁰⁾ exactly, the second real posteriors
    y64 = y.astype(np.float64)  # fit standardises in float64
    mu0 = GLLiM(2, random_state=0).initial_responsibilities((y64 - y64.mean(0)) / y64.std(0))
    np.testing.assert_array_equal(reg.initial_posteriors_, mu0)
    assert len(reg.posteriors_) == 2
    np.testing.assert_array_equal(reg.posteriors_[0], reg.initial_posteriors_)
    assert reg.posteriors_[1].shape == mu0.shape
    assert not np.allclose(reg.posteriors_[1], mu0, atol=1e-3)

    ax = reg.plot_history()
    assert ax.get_xlabel().startswith("outer iteration")
    import matplotlib.pyplot as plt

    plt.close("all")


def test_network_step_gets_the_eq_4_9_targets_and_normalised_weights(heads, monkeypatch):
    X, y, _, _ = heads
    seen = {}
    real_fit = deep_ir.algorithm.fit

    def spy(net, train, val, config, sample_weights=None):
        seen.update(targets=train[1], weights=sample_weights, val=val, config=config)
        return real_fit(net, train, val, config, sample_weights=sample_weights)

    monkeypatch.setattr(deep_ir.algorithm, "fit", spy)  # the loop of Algorithm 1 calls these

    def spy_targets(*args):
        seen["args"] = args
        return network_targets(*args)

    monkeypatch.setattr(deep_ir.algorithm, "network_targets", spy_targets)
    reg = DeepInverseRegressor(TINY, tiny_config(max_outer=1, frozen_e_steps=1))
    reg.fit(X, y)
    y_std, mu, A, b, lam = seen["args"]
    assert mu is not None and np.array_equal(mu, reg.initial_posteriors_)
    targets, weights = network_targets(y_std, mu, A, b, lam)
    np.testing.assert_allclose(seen["targets"], targets, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(seen["weights"], weights / weights.mean(), rtol=1e-6)
    assert seen["val"] is None and seen["config"].seed == STEP.seed + 1
    assert not seen["config"].mirror
    # without validation data the last row is kept
    assert reg.best_iteration_ == 1 and np.isnan(reg.history_["val_mae"]).all()


def test_early_stopping_on_noise_targets(heads):
    X, _, Xv, _ = heads
    rng = np.random.default_rng(1)
    y, yv = rng.normal(size=(len(X), 3)), rng.normal(size=(len(Xv), 3))
    cfg = tiny_config(max_outer=5, patience=1, frozen_e_steps=0)
    reg = DeepInverseRegressor(TINY, cfg).fit(X, y, Xv, yv)
    assert reg.stopped_early_
    assert len(reg.history_) < 6


def test_cnn_ir_without_fine_tuning_is_a_gllim_on_the_whitened_pca_features(heads):
    X, y, Xv, yv = heads
    cfg = tiny_config(max_outer=0)
    reg = DeepInverseRegressor(TINY, cfg).fit(X, y, Xv, yv)
    assert len(reg.history_) == 1 and not reg.history_["e_step_frozen"][0]
    assert reg.posteriors_ == []

    # by hand: the same trunk (same seed), PCA, then GLLiM from μ⁽⁰⁾ on standardised targets
    hw.profiles.seed_everything(cfg.seed)
    trunk = build_backbone(dataclasses.replace(TINY, output_dim=3)).eval()
    with torch.no_grad():
        f, fv = (trunk.features(images_to_tensor(a)).numpy().astype(np.float64) for a in (X, Xv))
    pca = reg.pca_
    eps = reg.net_.bn.eps

    def white(a):  # the PCA scores, standardised by the batch normaliser's initial statistics
        return pca.transform(a) / np.sqrt(pca.explained_variance_ + eps)

    np.testing.assert_allclose(white(f), reg.features(X), atol=1e-4, rtol=1e-4)
    y64 = y.astype(np.float64)
    mean, scale = y64.mean(0), y64.std(0)
    z = (y64 - mean) / scale
    mu0 = GLLiM(2, covariance_type="iso", random_state=0).initial_responsibilities(z)
    by_hand = GLLiM(
        2,
        covariance_type="iso",
        init=mu0,
        max_iter=cfg.em_iterations,
        tol=cfg.em_tol,
        reg_covar=cfg.reg_covar,
        random_state=0,
    ).fit(white(f), z)
    expected = by_hand.predict(white(fv)) * scale + mean
    np.testing.assert_allclose(reg.predict(Xv), expected, rtol=1e-3, atol=1e-3)


# ------------------------------------------------------------------ errors


def test_input_errors(heads):
    X, y, Xv, _ = heads
    reg = DeepInverseRegressor(TINY, tiny_config())
    with pytest.raises(RuntimeError, match="not fitted"):
        reg.predict(X)
    with pytest.raises(ValueError, match="uint8 images"):
        reg.fit(X.astype(np.float32), y)
    with pytest.raises(ValueError, match=r"y must have shape \(56, L\)"):
        reg.fit(X, y[:10])
    with pytest.raises(ValueError, match="n_components=60 is larger than the number"):
        DeepInverseRegressor(TINY, tiny_config(n_components=60)).fit(X, y)
    with pytest.raises(ValueError, match="both X_val and y_val"):
        reg.fit(X, y, Xv)
    with pytest.raises(ValueError, match="at least proj_dim = 16 training images"):
        reg.fit(X[:8], y[:8])
    with pytest.raises(ValueError, match="mirror must be False"):
        tiny_config(network=dataclasses.replace(STEP, mirror=True))
    with pytest.raises(ValueError, match="covariance_type"):
        tiny_config(covariance_type="full")
    with pytest.raises(ValueError, match="max_outer"):
        tiny_config(max_outer=-1)
