"""GLLiM's EM (§4.4): the log-likelihood, the M-step's formulas, degenerate components."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import multivariate_normal
from sklearn.linear_model import LinearRegression

from hri_workbench.regression.gllim import GLLiM, GLLiMWarning, em

COVARIANCE_TYPES = ["iso", "diag", "full"]


@pytest.mark.parametrize("shared", [False, True])
@pytest.mark.parametrize("covariance_type", COVARIANCE_TYPES)
def test_em_log_likelihood_never_decreases(covariance_type, shared, sample_gllim):
    rng = np.random.default_rng(3)
    X, y, _, _ = sample_gllim(rng, K=3, D=10, L=2, N=450, sep=0.8)
    model = GLLiM(
        n_components=3,
        covariance_type=covariance_type,
        shared_covariance=shared,
        init="kmeans",
        tol=1e-10,
        max_iter=60,
        random_state=0,
    ).fit(X, y)
    ll = np.asarray(model.log_likelihood_)
    assert len(ll) == model.n_iter_ >= 3
    assert np.all(np.diff(ll) >= -1e-8 * np.abs(ll[:-1]))
    assert ll[-1] > ll[0]
    # the tracked value is the mean observed-data log-likelihood of the final parameters
    np.testing.assert_allclose(model.log_likelihood(X, y).mean(), ll[-1], rtol=1e-12)
    K, D, _ = model.A_.shape
    assert model.responsibilities_.shape == (450, K)
    np.testing.assert_allclose(model.responsibilities_.sum(axis=1), 1.0)
    np.testing.assert_allclose(model.weights_.sum(), 1.0)
    expected_sigma = {"iso": (K,), "diag": (K, D), "full": (K, D, D)}[covariance_type]
    assert model.sigma_.shape == expected_sigma
    if shared:
        assert np.all(model.sigma_ == model.sigma_[0])


def test_given_responsibilities_start_the_m_step(sample_gllim):
    rng = np.random.default_rng(4)
    X, y, z, _ = sample_gllim(rng, K=3, D=7, L=2, N=300)
    hard = np.eye(3)[z]
    model = GLLiM(3, init=hard, max_iter=1, reg_covar=1e-6).fit(X, y)
    assert model.n_iter_ == 1
    for k in range(3):
        Xk, yk = X[z == k], y[z == k]
        ols = LinearRegression().fit(yk, Xk)  # the M-mapping step: x on [y, 1]
        np.testing.assert_allclose(model.A_[k], ols.coef_, rtol=1e-9, atol=1e-10)
        np.testing.assert_allclose(model.b_[k], ols.intercept_, rtol=1e-9, atol=1e-10)
        residual_var = np.mean((Xk - ols.predict(yk)) ** 2, axis=0)
        np.testing.assert_allclose(model.sigma_[k], residual_var + 1e-6, rtol=1e-9)
        np.testing.assert_allclose(model.means_[k], yk.mean(axis=0), rtol=1e-12)
        gamma = np.cov(yk.T, bias=True) + 1e-6 * np.eye(2)
        np.testing.assert_allclose(model.covariances_[k], gamma, rtol=1e-9)
        np.testing.assert_allclose(model.weights_[k], np.mean(z == k), rtol=1e-12)

    # soft responsibilities are weights of the least squares; rows are normalised
    soft = rng.uniform(0.1, 1.0, (300, 3))
    a = GLLiM(3, init=soft, max_iter=1).fit(X, y)
    b = GLLiM(3, init=5.0 * soft, max_iter=1).fit(X, y)
    np.testing.assert_allclose(a.A_, b.A_, rtol=1e-10)
    w = soft[:, 0] / soft.sum(axis=1)
    ols = LinearRegression().fit(y, X, sample_weight=w)
    np.testing.assert_allclose(a.A_[0], ols.coef_, rtol=1e-8, atol=1e-10)


def test_an_empty_component_is_removed_with_a_warning(sample_gllim):
    rng = np.random.default_rng(6)
    X, y, z, _ = sample_gllim(rng, K=2, D=5, L=1, N=200)
    init = np.zeros((200, 3))
    init[np.arange(200), np.where(z == 0, 0, 2)] = 1.0  # component 1 gets nobody
    with pytest.warns(GLLiMWarning, match=r"component\(s\) \[1\] removed"):
        model = GLLiM(3, init=init, random_state=0).fit(X, y)
    assert model.removed_components_ == [1]
    assert model.weights_.shape == (2,)
    assert model.A_.shape == (2, 5, 1)
    assert model.responsibilities_.shape == (200, 2)
    assert model.predict_components(X).shape == (200, 2)
    assert model.score(X, y) > 0.9


def test_components_with_too_few_samples_are_removed(sample_gllim):
    rng = np.random.default_rng(8)
    X, y, _, _ = sample_gllim(rng, K=2, D=4, L=1, N=24)
    with pytest.warns(GLLiMWarning, match="removed"):
        model = GLLiM(12, init="kmeans", random_state=0).fit(X, y)
    assert len(model.removed_components_) >= 1
    assert len(model.weights_) == 12 - len(model.removed_components_)
    assert np.all(np.isfinite(model.predict(X)))
    with pytest.raises(ValueError, match="every GLLiM component has fewer than"):
        GLLiM(24, init="kmeans", random_state=0).fit(X, y)


def test_nan_or_decreasing_log_likelihood_stops_em(monkeypatch, sample_gllim):
    rng = np.random.default_rng(10)
    X, y, _, _ = sample_gllim(rng, K=2, D=5, L=1, N=200, sep=0.5)
    original = GLLiM._e_step
    calls = {"n": 0}

    def nan_at_third(self, X, Y):
        calls["n"] += 1
        ll, resp = original(self, X, Y)
        return (np.nan if calls["n"] == 3 else ll), resp

    monkeypatch.setattr(GLLiM, "_e_step", nan_at_third)
    with pytest.raises(FloatingPointError, match="iteration 3"):
        GLLiM(2, init="kmeans", tol=0.0, random_state=0).fit(X, y)

    calls["n"] = 0

    def drop_at_fourth(self, X, Y):
        calls["n"] += 1
        ll, resp = original(self, X, Y)
        return (ll - 1.0 if calls["n"] == 4 else ll), resp

    monkeypatch.setattr(GLLiM, "_e_step", drop_at_fourth)
    with pytest.raises(FloatingPointError, match="decreased at EM iteration 4"):
        GLLiM(2, init="kmeans", tol=0.0, random_state=0).fit(X, y)


@pytest.mark.parametrize("covariance_type", COVARIANCE_TYPES)
def test_joint_log_density_and_m_step_equal_the_direct_formulas(covariance_type, sample_gllim):
    # the "diag"/"iso" E- and M-steps expand the squares into GEMMs; check them against the
    # densities of scipy and the weighted residual variances computed directly
    rng = np.random.default_rng(7)
    X, y, _, _ = sample_gllim(rng, K=3, D=6, L=2, N=300)
    g = GLLiM(n_components=3, covariance_type=covariance_type, max_iter=3, random_state=0)
    g.fit(X, y)
    lj = g._log_joint(X, y)
    for k in range(3):
        cov = g.sigma_[k] if covariance_type == "full" else np.diag(np.broadcast_to(g.sigma_[k], 6))
        direct = (
            np.log(g.weights_[k])
            + multivariate_normal(g.means_[k], g.covariances_[k]).logpdf(y)
            + np.array(
                [
                    multivariate_normal(g.A_[k] @ yn + g.b_[k], cov).logpdf(xn)
                    for xn, yn in zip(X, y, strict=True)
                ]
            )
        )
        np.testing.assert_allclose(lj[:, k], direct, rtol=1e-9, atol=1e-9)
    # one M-step from the fitted posteriors, against the weighted least squares and residuals
    resp = g.responsibilities_
    theta, _ = em.m_step(
        X,
        y,
        resp,
        covariance_type=covariance_type,
        shared_covariance=False,
        reg_covar=g.reg_covar,
        floors=(0.0, 0.0),
    )
    for k in range(3):
        w = resp[:, k]
        Y1 = np.column_stack([y, np.ones(len(y))])
        coef = np.linalg.solve(Y1.T @ (w[:, None] * Y1), Y1.T @ (w[:, None] * X))
        np.testing.assert_allclose(theta.A[k], coef[:2].T, rtol=1e-6, atol=1e-8)
        np.testing.assert_allclose(theta.b[k], coef[2], rtol=1e-6, atol=1e-8)
        R = X - Y1 @ coef
        if covariance_type == "diag":
            expected = w @ R**2 / w.sum() + g.reg_covar
        elif covariance_type == "iso":
            expected = np.mean(w @ R**2 / w.sum()) + g.reg_covar
        else:
            expected = (R * w[:, None]).T @ R / w.sum() + g.reg_covar * np.eye(6)
        np.testing.assert_allclose(theta.sigma[k], expected, rtol=1e-6, atol=1e-9)
