"""GLLiM's forward parameters θ* (eq. 4.3): the dense formulas, Woodbury, Bayes' inversion."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import multivariate_normal

from hri_workbench.regression.gllim import GLLiM

COVARIANCE_TYPES = ["iso", "diag", "full"]


@pytest.mark.parametrize("covariance_type", COVARIANCE_TYPES)
def test_forward_parameters_equal_the_dense_formulas(covariance_type, sample_gllim, dense_sigma):
    rng = np.random.default_rng(1)
    X, y, _, _ = sample_gllim(rng, K=3, D=6, L=2, N=500)
    model = GLLiM(3, covariance_type=covariance_type, random_state=0).fit(X, y)
    fp = model.forward_params_
    inv = np.linalg.inv
    for k in range(len(model.weights_)):
        A, b = model.A_[k], model.b_[k]
        c, G = model.means_[k], model.covariances_[k]
        S = dense_sigma(model, k)
        sigma_star = inv(inv(G) + A.T @ inv(S) @ A)
        np.testing.assert_allclose(fp.Sigma[k], sigma_star, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(fp.A[k], sigma_star @ A.T @ inv(S), rtol=1e-8, atol=1e-10)
        expected_b = sigma_star @ (inv(G) @ c - A.T @ inv(S) @ b)
        np.testing.assert_allclose(fp.b[k], expected_b, rtol=1e-8, atol=1e-10)
        np.testing.assert_allclose(fp.c[k], A @ c + b, rtol=1e-12)
        gamma_star = S + A @ G @ A.T
        np.testing.assert_allclose(fp.gamma_dense(k), gamma_star, rtol=1e-12)
        np.testing.assert_allclose(fp.log_det_Gamma[k], np.linalg.slogdet(gamma_star)[1])
    np.testing.assert_array_equal(fp.pi, model.weights_)


@pytest.mark.parametrize("covariance_type", COVARIANCE_TYPES)
def test_woodbury_gate_and_prediction_equal_the_dense_computation(
    covariance_type, sample_gllim, dense_sigma
):
    rng = np.random.default_rng(2)
    X, y, _, _ = sample_gllim(rng, K=3, D=8, L=2, N=600, sep=1.5)
    model = GLLiM(3, covariance_type=covariance_type, random_state=0).fit(X, y)
    X_new = X[:40] + 0.1 * rng.normal(size=(40, 8))
    K = len(model.weights_)
    log_w = np.empty((40, K))
    per_k = np.empty((K, 40, 2))
    for k in range(K):
        A, b, c, G = model.A_[k], model.b_[k], model.means_[k], model.covariances_[k]
        S = dense_sigma(model, k)
        log_w[:, k] = np.log(model.weights_[k]) + multivariate_normal(
            A @ c + b, S + A @ G @ A.T
        ).logpdf(X_new)
        Si, Gi = np.linalg.inv(S), np.linalg.inv(G)
        sigma_star = np.linalg.inv(Gi + A.T @ Si @ A)
        per_k[k] = X_new @ (sigma_star @ A.T @ Si).T + sigma_star @ (Gi @ c - A.T @ Si @ b)
    nu = np.exp(log_w - log_w.max(axis=1, keepdims=True))
    nu /= nu.sum(axis=1, keepdims=True)
    np.testing.assert_allclose(model.predict_components(X_new), nu, atol=1e-10)
    np.testing.assert_allclose(model.predict(X_new), np.einsum("nk,knl->nl", nu, per_k), atol=1e-9)


@pytest.mark.parametrize("covariance_type", COVARIANCE_TYPES)
def test_forward_density_is_the_numerical_bayes_inversion_of_the_inverse_model(
    covariance_type, sample_gllim, dense_sigma
):
    # p(y | x) ∝ Σ_k π_k N(y; c_k, Γ_k) N(x; A_k y + b_k, Σ_k), integrated over a fine grid of y
    # (L = 1): its normaliser is p(x) = Σ_k π*_k N(x; c*_k, Γ*_k) and its mean is predict(x).
    rng = np.random.default_rng(23)
    X, y, _, _ = sample_gllim(rng, K=2, D=2, L=1, N=600, sep=1.5, noise=(0.1, 0.4))
    model = GLLiM(2, covariance_type=covariance_type, random_state=0).fit(X, y)
    K = len(model.weights_)
    assert K == 2
    sd = np.sqrt(model.covariances_[:, 0, 0])
    lo, hi = np.min(model.means_[:, 0] - 15 * sd), np.max(model.means_[:, 0] + 15 * sd)
    grid = np.linspace(lo, hi, 40001)  # spacing ≪ the posterior standard deviations
    X_new = np.vstack([X[:4], X[:2].mean(axis=0), X.mean(axis=0) + np.array([0.5, -0.5])])
    fp = model.forward_params_
    p_x = np.exp(fp.log_gaussian(X_new)) @ fp.pi
    y_hat = model.predict(X_new)
    for i, x in enumerate(X_new):
        joint = np.zeros_like(grid)
        for k in range(K):
            c, G = model.means_[k, 0], model.covariances_[k, 0, 0]
            prior = np.exp(-0.5 * (grid - c) ** 2 / G) / np.sqrt(2 * np.pi * G)
            S = dense_sigma(model, k)
            diff = x - (grid[:, None] * model.A_[k, :, 0] + model.b_[k])  # (G, D)
            maha = np.einsum("gi,ij,gj->g", diff, np.linalg.inv(S), diff)
            lik = np.exp(-0.5 * maha) / np.sqrt(np.linalg.det(2 * np.pi * S))
            joint += model.weights_[k] * prior * lik
        norm = np.trapezoid(joint, grid)
        mean = np.trapezoid(grid * joint, grid) / norm
        np.testing.assert_allclose(norm, p_x[i], rtol=1e-6)
        np.testing.assert_allclose(mean, y_hat[i, 0], rtol=1e-6, atol=1e-6)
