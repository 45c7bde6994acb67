"""GLLiM, the Gaussian mixture of linear inverse regressions of chapter 4 (§4.3–4.4)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.stats import multivariate_normal
from sklearn.base import clone
from sklearn.exceptions import NotFittedError
from sklearn.linear_model import LinearRegression
from sklearn.utils.estimator_checks import parametrize_with_checks

from hri_workbench.regression.gllim import GLLiM, GLLiMWarning

COVARIANCE_TYPES = ["iso", "diag", "full"]


def sample_gllim(rng, *, K, D, L, N, sep=3.0, noise=(0.05, 0.3), weights=None, c=None, gamma=None):
    """Draw (X, y, z) from a known GLLiM (eq. 4.1) with diagonal Σ_k; returns the truth too."""
    pi = np.full(K, 1.0 / K) if weights is None else np.asarray(weights)
    c = rng.normal(0.0, sep, (K, L)) if c is None else np.asarray(c, dtype=float)
    if gamma is None:
        gamma = np.empty((K, L, L))
        for k in range(K):
            M = rng.normal(size=(L, L))
            gamma[k] = 0.3 * (M @ M.T / L + np.eye(L))
    A = rng.normal(size=(K, D, L))
    b = rng.normal(size=(K, D))
    sigma = rng.uniform(*noise, (K, D))
    z = rng.choice(K, N, p=pi)
    y = np.empty((N, L))
    for k in range(K):
        idx = z == k
        y[idx] = rng.multivariate_normal(c[k], gamma[k], idx.sum())
    X = np.einsum("ndl,nl->nd", A[z], y) + b[z] + rng.normal(size=(N, D)) * np.sqrt(sigma[z])
    truth = dict(pi=pi, c=c, gamma=gamma, A=A, b=b, sigma=sigma)
    return X, y, z, truth


def dense_sigma(model, k):
    s = model.sigma_[k]
    D = model.n_features_in_
    if model.covariance_type == "full":
        return s
    return np.diag(np.broadcast_to(s, (D,)))


# --------------------------------------------------------------------------------- EM


@pytest.mark.parametrize("shared", [False, True])
@pytest.mark.parametrize("covariance_type", COVARIANCE_TYPES)
def test_em_log_likelihood_never_decreases(covariance_type, shared):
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


def test_single_full_component_is_ordinary_least_squares():
    # With K = 1 the model is one joint Gaussian of (x, y); its forward conditional mean is
    # the least-squares regression of y on x.
    rng = np.random.default_rng(0)
    X = rng.normal(size=(300, 6)) @ rng.normal(size=(6, 6))
    y = X @ rng.normal(size=(6, 2)) + 0.3 * rng.normal(size=(300, 2)) + 1.0
    model = GLLiM(n_components=1, covariance_type="full", reg_covar=0.0).fit(X, y)
    ols = LinearRegression().fit(X, y)
    X_new = rng.normal(size=(50, 6)) @ rng.normal(size=(6, 6))
    np.testing.assert_allclose(model.predict(X_new), ols.predict(X_new), atol=1e-6)
    np.testing.assert_allclose(model.forward_params_.A[0], ols.coef_, atol=1e-6)
    np.testing.assert_allclose(model.forward_params_.b[0], ols.intercept_, atol=1e-6)
    assert model.converged_


def test_recovers_a_known_two_component_model():
    rng = np.random.default_rng(7)
    weights = np.array([0.4, 0.6])
    c, gamma = np.array([[-3.0], [3.0]]), np.full((2, 1, 1), 0.5)  # well-separated c_k
    X, y, _, truth = sample_gllim(
        rng, K=2, D=5, L=1, N=4000, weights=weights, c=c, gamma=gamma, noise=(0.02, 0.1)
    )
    X_train, y_train, X_test, y_test = X[:3000], y[:3000, 0], X[3000:], y[3000:, 0]

    model = GLLiM(n_components=2, random_state=0).fit(X_train, y_train)
    assert model.converged_
    order = np.argsort(model.means_[:, 0])  # the truth's c is sorted: match labels by c_k
    np.testing.assert_allclose(model.means_[order], truth["c"], atol=0.1)
    np.testing.assert_allclose(model.weights_[order], weights, atol=0.03)
    np.testing.assert_allclose(model.A_[order], truth["A"], atol=0.05)
    np.testing.assert_allclose(model.b_[order], truth["b"], atol=0.2)
    np.testing.assert_allclose(model.sigma_[order], truth["sigma"], rtol=0.15)
    np.testing.assert_allclose(model.covariances_[order], truth["gamma"], rtol=0.15)

    y_hat = model.predict(X_test)
    assert y_hat.shape == y_test.shape  # 1-D y at fit: 1-D predictions
    rmse = np.sqrt(np.mean((y_hat - y_test) ** 2))
    assert rmse < 0.25
    assert model.score(X_test, y_test) > 0.99
    gate = model.predict_components(X_test)
    assert gate.shape == (1000, 2)
    np.testing.assert_allclose(gate.sum(axis=1), 1.0)


@pytest.mark.parametrize("covariance_type", COVARIANCE_TYPES)
def test_forward_parameters_equal_the_dense_formulas(covariance_type):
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
def test_woodbury_gate_and_prediction_equal_the_dense_computation(covariance_type):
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


def test_given_responsibilities_start_the_m_step():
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


def test_initial_responsibilities_follow_kmeans_then_gmm():
    rng = np.random.default_rng(5)
    _, y, z, _ = sample_gllim(rng, K=3, D=4, L=2, N=300, sep=4.0)
    est = GLLiM(3, random_state=0)
    mu0 = est.initial_responsibilities(y)
    assert mu0.shape == (300, 3)
    np.testing.assert_allclose(mu0.sum(axis=1), 1.0)
    np.testing.assert_array_equal(mu0, GLLiM(3, random_state=0).initial_responsibilities(y))
    hard = GLLiM(3, init="kmeans", random_state=0).initial_responsibilities(y)
    assert set(np.unique(hard)) == {0.0, 1.0}
    # well-separated clusters: the GMM posteriors agree with the true labels up to permutation
    labels = mu0.argmax(axis=1)
    agreement = max(np.mean(labels == p[z]) for p in _permutations(3))
    assert agreement > 0.98
    assert not hasattr(est, "weights_")  # no fitted state from the initialisation


def _permutations(n):
    import itertools

    return [np.array(p) for p in itertools.permutations(range(n))]


# --------------------------------------------------------------------------------- degenerate


def test_an_empty_component_is_removed_with_a_warning():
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


def test_components_with_too_few_samples_are_removed():
    rng = np.random.default_rng(8)
    X, y, _, _ = sample_gllim(rng, K=2, D=4, L=1, N=24)
    with pytest.warns(GLLiMWarning, match="removed"):
        model = GLLiM(12, init="kmeans", random_state=0).fit(X, y)
    assert len(model.removed_components_) >= 1
    assert len(model.weights_) == 12 - len(model.removed_components_)
    assert np.all(np.isfinite(model.predict(X)))
    with pytest.raises(ValueError, match="every GLLiM component has fewer than"):
        GLLiM(24, init="kmeans", random_state=0).fit(X, y)


def test_singular_covariances_are_regularised():
    rng = np.random.default_rng(9)
    X, y, _, _ = sample_gllim(rng, K=2, D=5, L=1, N=200)
    X[:, 2] = 1.5  # a dead feature: zero residual variance
    with pytest.warns(GLLiMWarning, match="zero variances"):
        model = GLLiM(2, reg_covar=0.0, random_state=0).fit(X, y)
    assert np.all(model.sigma_ > 0)
    assert np.all(np.isfinite(model.predict(X)))
    with warnings.catch_warnings():
        warnings.simplefilter("error", GLLiMWarning)
        GLLiM(2, random_state=0).fit(X, y)  # reg_covar > 0 suffices: no warning
    # full Σ from fewer samples than features is singular without reg_covar
    X_small, y_small, _, _ = sample_gllim(rng, K=1, D=30, L=1, N=20)
    with pytest.warns(GLLiMWarning, match="singular"):
        full = GLLiM(1, covariance_type="full", reg_covar=0.0).fit(X_small, y_small)
    assert np.all(np.isfinite(full.predict(X_small)))


def test_nan_or_decreasing_log_likelihood_stops_em(monkeypatch):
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


# --------------------------------------------------------------------------------- inputs


@pytest.fixture(scope="module")
def fitted():
    rng = np.random.default_rng(11)
    X, y, _, _ = sample_gllim(rng, K=2, D=12, L=2, N=120)
    return GLLiM(2, random_state=0).fit(X, y), X, y


@pytest.mark.parametrize(
    ("X", "y", "message"),
    [
        (np.zeros(10), np.zeros((10, 1)), r"X must be 2-D .* got shape \(10,\)"),
        (np.zeros((10, 3)), np.zeros((10, 2, 1)), r"y must be 1-D or 2-D"),
        (np.zeros((10, 3)), np.zeros((9, 1)), r"different numbers of samples: 10 and 9"),
        (np.zeros((0, 3)), np.zeros((0, 1)), r"0 sample\(s\)"),
        (np.zeros((4, 0)), np.zeros((4, 1)), r"0 feature\(s\)"),
        (np.zeros((2, 3)), np.zeros((2, 1)), r"at least L \+ 2 = 3 samples .* n_samples=2"),
        (np.zeros((3, 3)) + 1j, np.zeros(3), r"Complex data not supported"),
        ("abc", np.zeros(3), r"X must be an array of numbers"),
    ],
)
def test_bad_shapes_are_refused(X, y, message):
    with pytest.raises(ValueError, match=message):
        GLLiM(1).fit(X, y)


def test_nan_and_inf_name_the_array_and_the_row():
    rng = np.random.default_rng(12)
    X, y = rng.normal(size=(20, 4)), rng.normal(size=(20, 2))
    X_bad = X.copy()
    X_bad[7, 2] = np.nan
    X_bad[11, 0] = np.nan
    with pytest.raises(ValueError, match=r"X contains NaN or infinity \(first at row 7\)"):
        GLLiM(1).fit(X_bad, y)
    y_bad = y.copy()
    y_bad[3, 1] = np.inf
    with pytest.raises(ValueError, match=r"y contains NaN or infinity \(first at row 3\)"):
        GLLiM(1).fit(X, y_bad)
    y1 = y[:, 0].copy()
    y1[5] = -np.inf
    with pytest.raises(ValueError, match=r"y contains NaN or infinity \(first at row 5\)"):
        GLLiM(1).fit(X, y1)


@pytest.mark.parametrize(
    ("params", "message"),
    [
        (dict(n_components=21), r"n_components=21 is larger than the number of samples \(20\)"),
        (dict(n_components=0), r"n_components must be an integer in \[1, inf\), got 0"),
        (dict(covariance_type="spherical"), r"covariance_type must be one of"),
        (dict(init="random"), r"init must be one of"),
        (dict(init=np.ones((20, 3))), r"init must have shape .* \(20, 2\)"),
        (dict(init=-np.ones((20, 2))), r"non-negative"),
        (dict(max_iter=0), r"max_iter must be an integer in \[1, inf\), got 0"),
        (dict(reg_covar=-1.0), r"reg_covar must be a real number in \[0, inf\), got -1.0"),
    ],
)
def test_bad_parameters_are_refused_at_fit(params, message):
    rng = np.random.default_rng(13)
    X, y = rng.normal(size=(20, 4)), rng.normal(size=(20, 1))
    with pytest.raises(ValueError, match=message):
        GLLiM(**{"n_components": 2, **params}).fit(X, y)


def test_predict_checks_the_number_of_features(fitted):
    model, X, y = fitted
    # scikit-learn's wording (validate_data), which its estimator checks expect
    with pytest.raises(ValueError, match="X has 7 features, but GLLiM is expecting 12 features"):
        model.predict(X[:, :7])
    with pytest.raises(ValueError, match="X has 7 features, but GLLiM is expecting 12 features"):
        model.predict_components(X[:, :7])
    with pytest.raises(ValueError, match=r"X contains NaN or infinity \(first at row 0\)"):
        model.predict(np.full((2, 12), np.nan))
    with pytest.raises(ValueError, match="y has 1 targets, but GLLiM was fitted with 2"):
        model.log_likelihood(X, y[:, 0])
    with pytest.raises(NotFittedError):
        GLLiM().predict(X)


# --------------------------------------------------------------------------------- sklearn


def test_scikit_learn_conventions(fitted):
    est = GLLiM(n_components=3, covariance_type="full", init=np.ones((5, 3)))
    assert est.get_params()["n_components"] == 3
    assert not [k for k in vars(est) if k.endswith("_")]  # the constructor only stores
    twin = clone(est)
    assert twin is not est and twin.get_params()["covariance_type"] == "full"
    clone(GLLiM(n_components=3))

    model, X, y = fitted
    assert model.n_features_in_ == 12 and model.n_targets_ == 2
    assert model.predict(X).shape == (120, 2)  # 2-D y at fit: 2-D predictions
    assert model.fit(X, y) is model
    assert isinstance(model.score(X, y), float)
    assert GLLiM(1).fit(X, y[:, :1]).predict(X).shape == (120, 1)


def test_gllim_is_importable_from_the_package():
    import hri_workbench as hw
    from hri_workbench.regression.gllim import GLLiM as Direct

    assert hw.regression.GLLiM is Direct


# --------------------------------------------------------------------------------- invariances


@pytest.mark.parametrize("covariance_type", COVARIANCE_TYPES)
def test_predictions_do_not_depend_on_the_order_of_the_training_rows(covariance_type):
    # An explicit μ⁽⁰⁾ (permuted with the rows) keeps K-means randomness out of the comparison;
    # tol=0 runs the same number of iterations on both, so only summation order differs.
    rng = np.random.default_rng(21)
    X, y, z, _ = sample_gllim(rng, K=3, D=6, L=2, N=400, sep=2.0)
    X_new = X[:50] + 0.05 * rng.normal(size=(50, 6))
    X, y, z = X[50:], y[50:], z[50:]
    init = 0.7 * np.eye(3)[z] + 0.3 * rng.uniform(size=(len(z), 3))
    perm = rng.permutation(len(z))
    params = dict(n_components=3, covariance_type=covariance_type, max_iter=15, tol=0.0)
    a = GLLiM(init=init, **params).fit(X, y)
    b = GLLiM(init=init[perm], **params).fit(X[perm], y[perm])
    assert a.n_iter_ == b.n_iter_ == 15
    np.testing.assert_allclose(b.responsibilities_, a.responsibilities_[perm], atol=1e-8)
    np.testing.assert_allclose(b.predict(X_new), a.predict(X_new), rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(b.log_likelihood_, a.log_likelihood_, rtol=1e-10)


@pytest.mark.parametrize("covariance_type", ["iso", "diag"])
def test_one_component_inverts_noiseless_linear_data_exactly(covariance_type):
    # x = A y + b with no noise: Σ → reg_covar, and E[y | x] = (AᵀA)⁻¹Aᵀ(x − b) + O(reg_covar).
    rng = np.random.default_rng(22)
    D, L, N = 6, 2, 50
    A, b = rng.normal(size=(D, L)), rng.normal(size=D)
    y = rng.normal(size=(N, L)) * [1.0, 2.0] + [0.5, -1.0]
    X = y @ A.T + b
    model = GLLiM(1, covariance_type=covariance_type, reg_covar=1e-10).fit(X, y)
    np.testing.assert_allclose(model.A_[0], A, rtol=1e-8, atol=1e-9)
    np.testing.assert_allclose(model.b_[0], b, rtol=1e-8, atol=1e-9)
    np.testing.assert_allclose(model.predict(X), y, atol=1e-6)
    y_new = rng.normal(size=(20, L)) * 3.0  # held out, also outside the training cloud
    np.testing.assert_allclose(model.predict(y_new @ A.T + b), y_new, atol=1e-6)


@pytest.mark.parametrize("covariance_type", COVARIANCE_TYPES)
def test_forward_density_is_the_numerical_bayes_inversion_of_the_inverse_model(covariance_type):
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


def test_blas_thread_setting_does_not_change_the_fit():
    rng = np.random.default_rng(3)
    y = rng.normal(size=(300, 2))
    X = y @ rng.normal(size=(2, 12)) + 0.1 * rng.normal(size=(300, 12))
    kw = dict(n_components=3, covariance_type="diag", random_state=0)
    one = GLLiM(blas_threads=1, **kw).fit(X, y)
    free = GLLiM(blas_threads=None, **kw).fit(X, y)
    np.testing.assert_allclose(one.predict(X), free.predict(X), rtol=1e-8, atol=1e-10)
    assert one.get_params()["blas_threads"] == 1


@pytest.mark.parametrize("covariance_type", COVARIANCE_TYPES)
def test_joint_log_density_and_m_step_equal_the_direct_formulas(covariance_type):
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
    g._floors, g._removed, g._irregular = (0.0, 0.0), False, False
    g._component_ids = np.arange(3)
    g.removed_components_ = []
    g._m_step(X, y, resp)
    for k in range(3):
        w = resp[:, k]
        Y1 = np.column_stack([y, np.ones(len(y))])
        coef = np.linalg.solve(Y1.T @ (w[:, None] * Y1), Y1.T @ (w[:, None] * X))
        np.testing.assert_allclose(g.A_[k], coef[:2].T, rtol=1e-6, atol=1e-8)
        np.testing.assert_allclose(g.b_[k], coef[2], rtol=1e-6, atol=1e-8)
        R = X - Y1 @ coef
        if covariance_type == "diag":
            expected = w @ R**2 / w.sum() + g.reg_covar
        elif covariance_type == "iso":
            expected = np.mean(w @ R**2 / w.sum()) + g.reg_covar
        else:
            expected = (R * w[:, None]).T @ R / w.sum() + g.reg_covar * np.eye(6)
        np.testing.assert_allclose(g.sigma_[k], expected, rtol=1e-6, atol=1e-9)


# --------------------------------------------------------------------------------- estimator checks


@parametrize_with_checks([GLLiM(), GLLiM(covariance_type="full", shared_covariance=True)])
def test_scikit_learn_estimator_checks(estimator, check):
    # every check applies (GLLiM is a multi-output regressor on dense float input) and passes
    check(estimator)
