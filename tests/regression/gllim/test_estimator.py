"""The GLLiM estimator (§4.3–4.4): what it recovers and predicts, its inputs, scikit-learn's API."""

from __future__ import annotations

import itertools
import warnings

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.exceptions import NotFittedError
from sklearn.linear_model import LinearRegression
from sklearn.utils.estimator_checks import parametrize_with_checks

import hri_workbench as hw
from hri_workbench.regression.gllim import GLLiM, GLLiMWarning

COVARIANCE_TYPES = ["iso", "diag", "full"]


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


def test_recovers_a_known_two_component_model(sample_gllim):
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


def test_initial_responsibilities_follow_kmeans_then_gmm(sample_gllim):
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
    return [np.array(p) for p in itertools.permutations(range(n))]


@pytest.fixture(scope="module")
def fitted(sample_gllim):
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
    assert hw.regression.GLLiM is GLLiM  # DESIGN §5


@pytest.mark.parametrize("covariance_type", COVARIANCE_TYPES)
def test_predictions_do_not_depend_on_the_order_of_the_training_rows(covariance_type, sample_gllim):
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


def test_blas_thread_setting_does_not_change_the_fit():
    rng = np.random.default_rng(3)
    y = rng.normal(size=(300, 2))
    X = y @ rng.normal(size=(2, 12)) + 0.1 * rng.normal(size=(300, 12))
    kw = dict(n_components=3, covariance_type="diag", random_state=0)
    one = GLLiM(blas_threads=1, **kw).fit(X, y)
    free = GLLiM(blas_threads=None, **kw).fit(X, y)
    np.testing.assert_allclose(one.predict(X), free.predict(X), rtol=1e-8, atol=1e-10)
    assert one.get_params()["blas_threads"] == 1


@parametrize_with_checks(
    [GLLiM(random_state=0), GLLiM(covariance_type="full", shared_covariance=True, random_state=0)]
)
def test_scikit_learn_estimator_checks(estimator, check):
    # every check applies (GLLiM is a multi-output regressor on dense float input) and passes.
    # Seeded: on the checks' tiny data sets (11 samples, 5 targets) an unlucky K-means start
    # leaves both components below the L + 2 = 7 samples of §4.4 (1 start in 60 unseeded). On
    # those data GLLiM says, as it should, that it regularised or removed a component: the
    # warnings are expected there, and would only bury the suite's other warnings.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GLLiMWarning)
        check(estimator)
