"""The GLLiM estimator: parameters, input checks, the EM loop (§4.4) and the predictions (eq. 4.4).

The EM steps are :mod:`.em`'s, the two parametrisations :mod:`.params`'s; this module holds what
a scikit-learn user calls (``fit``, ``predict``, …) and the loop's bookkeeping (removed
components, extra regularisation, convergence, the log-likelihood's decrease check).
"""

from __future__ import annotations

import contextlib
import warnings

import numpy as np
from scipy.special import logsumexp
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.cluster import KMeans
from sklearn.mixture import GaussianMixture
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted, validate_data
from threadpoolctl import threadpool_limits

from ...validation import check_choice, check_int, check_real
from ..arrays import float_array
from . import em
from .linalg import GLLiMWarning
from .params import ForwardParams, InverseParams, forward_params

__all__ = ["GLLiM"]

_COVARIANCE_TYPES = ("iso", "diag", "full")
_INITS = ("gmm", "kmeans")
_SINGULAR_RTOL = 1e-12  # a variance below this fraction of the data's mean variance is zero
_LL_DECREASE_RTOL = 1e-7  # a larger relative drop of the log-likelihood is a numerical fault


class GLLiM(RegressorMixin, BaseEstimator):
    """Gaussian mixture of linear inverse regressions (GLLiM), fitted by EM (thesis §4.3–4.4).

    The model (eq. 4.1) maps the low-dimensional targets y (N, L) onto the high-dimensional
    features X (N, D): X = Σ_k 1(Z=k)(A_k y + b_k + E_k), E_k ~ N(0, Σ_k), y | Z=k ~ N(c_k, Γ_k),
    P(Z=k) = π_k. The forward model p(y | x) (eq. 4.3) is derived analytically and
    :meth:`predict` returns its conditional expectation (eq. 4.4). See the module docstring
    for the M-step and the forward formulas.

    Parameters
    ----------
    n_components : int, default=2
        K, the number of affine regressions.
    covariance_type : {"iso", "diag", "full"}, default="diag"
        The form of the noise covariances Σ_k (D×D): "iso" is λ_k⁻¹ I (the assumption behind
        eq. 4.9), "diag" a diagonal matrix (the thesis's §4.3), "full" unconstrained. Γ_k
        (L×L) is always full.
    shared_covariance : bool, default=False
        Tie Σ_k across the components (one pooled Σ).
    init : {"gmm", "kmeans"} or array-like of shape (N, K), default="gmm"
        Initial posteriors μ⁽⁰⁾ (§4.4). "gmm": K-means on y (10 restarts) then a full-covariance
        Gaussian mixture on y started from its centres; its responsibilities are μ⁽⁰⁾.
        "kmeans": the hard K-means assignments. An array gives μ⁽⁰⁾ directly (non-negative,
        each row with a positive sum; rows are normalised); the first EM iteration is then the
        M-step from it (as the frozen E-step of deep inverse regression needs).
    max_iter : int, default=100
        The most EM iterations (each one M-step followed by one E-step).
    tol : float, default=1e-6
        Stop when the relative change |ℓᵢ − ℓᵢ₋₁| / |ℓᵢ₋₁| of the per-sample log-likelihood
        ℓ falls below ``tol`` (``tol=0`` runs ``max_iter`` iterations).
    reg_covar : float, default=1e-6
        Added to the diagonals of Γ_k and Σ_k. A matrix that is still numerically singular
        (Cholesky fails, or a pivot/variance ≤ 1e-12 × the data's mean variance) gets 10×,
        100×, … up to 10⁴× more, with a :class:`GLLiMWarning`, then a ``LinAlgError``.
    random_state : int, RandomState instance or None, default=None
        Seeds the K-means and Gaussian-mixture initialisation.
    verbose : bool, default=False
        Print the log-likelihood at each iteration.
    blas_threads : int or None, default=1
        BLAS threads used by :meth:`fit` and the prediction methods (threadpoolctl). EM's work is
        many small L×L solves and K GEMMs a step, for which thread start-up costs more than it
        brings on few cores: at N=8000, D=512, L=3, K=10 on 2 idle cores, 0.29 s per iteration
        with one thread against 0.58 s with two (measured). ``None`` keeps the process's setting.

    Attributes
    ----------
    weights_ : ndarray of shape (K,)
        π_k.
    means_ : ndarray of shape (K, L)
        c_k.
    covariances_ : ndarray of shape (K, L, L)
        Γ_k.
    A_ : ndarray of shape (K, D, L)
        A_k.
    b_ : ndarray of shape (K, D)
        b_k.
    sigma_ : ndarray of shape (K,), (K, D) or (K, D, D)
        Σ_k: the variance λ_k⁻¹ for "iso", the diagonal for "diag", the matrix for "full". The
        leading K is kept when ``shared_covariance`` (all rows equal).
    responsibilities_ : ndarray of shape (N, K)
        μ_nk of the last E-step.
    forward_params_ : ForwardParams
        θ* (the formulas after eq. 4.3).
    log_likelihood_ : list of float
        The observed-data log-likelihood, averaged per sample, after each iteration.
    n_iter_ : int
        Iterations run.
    converged_ : bool
        Whether ``tol`` was reached before ``max_iter``.
    removed_components_ : list of int
        Indices (into the initial K components) of the components removed because their total
        responsibility fell below L + 2 effective samples; K is ``len(weights_)`` afterwards.
    n_features_in_ : int
        D.
    n_targets_ : int
        L.

    Notes
    -----
    Data are converted to float64. With a 1-D ``y`` at fit (L = 1), :meth:`predict` returns a
    1-D array, the scikit-learn convention.

    Degenerate cases: a component whose total responsibility Σ_n μ_nk falls below L + 2
    (the thesis's minimum number of samples for one affine regression, §4.4) is dropped before
    the M-step, with a :class:`GLLiMWarning` and its index in ``removed_components_``; the
    other posteriors are left as they are (π is renormalised). EM cannot decrease the
    log-likelihood, except by the O(``reg_covar``) amount its regularisation allows (see
    :meth:`_penalty`); a larger drop, or a NaN, raises ``FloatingPointError`` naming the
    iteration. The drop check (and, after a removal, the convergence test) is skipped on
    iterations that removed a component or added extra regularisation.

    The K-means and GMM of the initialisation run on one thread: y has L ≤ a few dimensions,
    where threads only add overhead.
    """

    def __init__(
        self,
        n_components=2,
        covariance_type="diag",
        shared_covariance=False,
        init="gmm",
        max_iter=100,
        tol=1e-6,
        reg_covar=1e-6,
        random_state=None,
        verbose=False,
        blas_threads=1,
    ):
        self.n_components = n_components
        self.covariance_type = covariance_type
        self.shared_covariance = shared_covariance
        self.init = init
        self.max_iter = max_iter
        self.tol = tol
        self.reg_covar = reg_covar
        self.random_state = random_state
        self.verbose = verbose
        self.blas_threads = blas_threads

    def _blas(self):
        """BLAS threads for fit and predict (``blas_threads``; None leaves them as they are)."""
        if self.blas_threads is None:
            return contextlib.nullcontext()
        return threadpool_limits(limits=int(self.blas_threads), user_api="blas")

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        return tags

    # ---------------------------------------------------------------- parameters and inputs

    def _check_params(self, n_samples: int) -> None:
        K = check_int(self.n_components, "n_components", low=1)
        if K > n_samples:
            raise ValueError(f"n_components={K} is larger than the number of samples ({n_samples})")
        check_choice(self.covariance_type, "covariance_type", _COVARIANCE_TYPES)
        check_int(self.max_iter, "max_iter", low=1)
        check_real(self.tol, "tol", low=0)
        check_real(self.reg_covar, "reg_covar", low=0)
        if isinstance(self.init, str) and self.init not in _INITS:
            raise ValueError(f"init must be one of {_INITS} or an array, got {self.init!r}")

    def _validated_fit_data(self, X, y) -> tuple[np.ndarray, np.ndarray, bool]:
        """X (N, D) and Y (N, L) as float64, and whether ``y`` was 1-D.

        Checked against each other and the parameters; sets ``n_features_in_``.
        """
        X = _check_X(X)
        validate_data(self, X, reset=True, skip_check_array=True)
        y = _as_finite_array(y, "y")
        Y = _check_y(y)
        if len(X) != len(Y):
            raise ValueError(f"X and y have different numbers of samples: {len(X)} and {len(Y)}")
        N, L = len(Y), Y.shape[1]
        self._check_params(N)
        if N < L + 2:
            raise ValueError(
                f"GLLiM needs at least L + 2 = {L + 2} samples (thesis §4.4), got n_samples={N}"
            )
        return X, Y, y.ndim == 1

    def _check_predict_X(self, X) -> np.ndarray:
        check_is_fitted(self, "forward_params_")
        X = _check_X(X)
        validate_data(self, X, reset=False, skip_check_array=True)
        return X

    def initial_responsibilities(self, y) -> np.ndarray:
        """μ⁽⁰⁾ of shape (N, K) according to ``init`` (§4.4: K-means, then a GMM, on y).

        Exposed so that deep inverse regression can freeze the E-step at these posteriors and
        pass them back as ``init``. With K = 1 every posterior is 1 (no clustering is run).
        """
        y = _check_y(y)
        N = len(y)
        self._check_params(N)
        K = self.n_components
        if not isinstance(self.init, str):
            return self._given_responsibilities(N, K)
        if K == 1:
            return np.ones((N, 1))
        rng = check_random_state(self.random_state)
        # y is low-dimensional: threads only add overhead (and stall on a busy machine)
        with threadpool_limits(1):
            km = KMeans(n_clusters=K, n_init=10, random_state=rng).fit(y)
            if self.init == "kmeans":
                return np.eye(K)[km.labels_]
            gmm = GaussianMixture(
                n_components=K,
                covariance_type="full",
                means_init=km.cluster_centers_,
                reg_covar=max(self.reg_covar, 1e-6),
                random_state=rng,
            ).fit(y)
            return gmm.predict_proba(y)

    def _given_responsibilities(self, N: int, K: int) -> np.ndarray:
        """``init`` as posteriors (N, K): checked, rows normalised."""
        resp = _as_finite_array(self.init, "init")
        if resp.shape != (N, K):
            raise ValueError(
                f"init must have shape (n_samples, n_components) = {(N, K)}, got {resp.shape}"
            )
        if np.any(resp < 0):
            raise ValueError("init responsibilities must be non-negative")
        sums = resp.sum(axis=1)
        if np.any(sums <= 0):
            row = int(np.flatnonzero(sums <= 0)[0])
            raise ValueError(f"init responsibilities sum to zero at row {row}")
        return resp / sums[:, None]

    # ---------------------------------------------------------------- EM

    def fit(self, X, y):
        """Estimate θ by EM (Algorithm 1 without the network step), then derive θ*.

        Parameters
        ----------
        X : array-like of shape (N, D)
            High-dimensional features (the *outputs* of the inverse regression).
        y : array-like of shape (N, L) or (N,)
            Low-dimensional targets.

        Returns
        -------
        self : GLLiM

        Raises
        ------
        ValueError
            Bad shapes, NaN/inf, bad parameters, or every component removed.
        FloatingPointError
            The log-likelihood became NaN or decreased (a numerical fault), with the iteration.
        numpy.linalg.LinAlgError
            A covariance stayed singular after the extra regularisation.
        """
        with self._blas():
            try:
                return self._fit_impl(X, y)
            finally:  # x² of the training features: only while fitting
                self.__dict__.pop("_X2", None)

    def _fit_impl(self, X, y):
        self.__dict__.pop("forward_params_", None)  # a failed refit leaves no usable model
        X, Y, y_1d = self._validated_fit_data(X, y)
        resp = self.initial_responsibilities(Y)

        self.n_targets_ = Y.shape[1]
        self._y_1d = y_1d
        self.removed_components_ = []
        self._component_ids = np.arange(resp.shape[1])
        # variances (pivots) at or below these are numerically zero and get regularised
        self._floors = tuple(
            _SINGULAR_RTOL * (float(np.mean(np.var(a, axis=0))) or 1.0) for a in (X, Y)
        )
        self.log_likelihood_ = []
        self.converged_ = False
        self._X2 = None if self.covariance_type == "full" else X * X  # reused by every step
        self.responsibilities_ = self._run_em(X, Y, resp)
        self.forward_params_ = self._forward_params()
        del self._removed, self._irregular, self._floors
        return self

    def _run_em(self, X: np.ndarray, Y: np.ndarray, resp: np.ndarray) -> np.ndarray:
        """EM iterations from the posteriors ``resp``, until ``tol`` or ``max_iter``.

        Each iteration is an M-step, then the E-step that scores it; returns the last posteriors.
        """
        prev = pen_prev = None
        for it in range(1, self.max_iter + 1):
            self._removed = self._irregular = False  # set by removals / extra regularisation
            r_before = resp.sum(axis=0)
            resp = self._m_step(X, Y, resp)
            pen_new = None if self._irregular or prev is None else self._penalty(r_before)
            ll, resp = self._e_step(X, Y)
            self._record(it, ll)
            if prev is not None and pen_new is not None:
                # EM with reg_covar cannot lose more than the drop of its penalty (see _penalty)
                self._check_no_decrease(it, prev, ll, max(pen_prev - pen_new, 0.0))
            # converged: relative change below tol (not after a removal, which changes K)
            if prev is not None and not self._removed:
                if abs(ll - prev) < self.tol * (abs(prev) if prev != 0 else 1.0):
                    self.converged_ = True
                    break
            prev, pen_prev = ll, self._penalty(resp.sum(axis=0))
        return resp

    def _record(self, it: int, ll: float) -> None:
        """Keep iteration ``it``'s log-likelihood ``ll``, which must be finite."""
        if not np.isfinite(ll):
            raise FloatingPointError(
                f"GLLiM: the log-likelihood is {ll} at EM iteration {it}; scale the "
                "features or increase reg_covar"
            )
        self.log_likelihood_.append(ll)
        if self.verbose:
            print(f"GLLiM iteration {it}: log-likelihood {ll:.8g} (K={len(self.weights_)})")
        self.n_iter_ = it

    @staticmethod
    def _check_no_decrease(it: int, prev: float, ll: float, allowed: float) -> None:
        """EM cannot decrease the log-likelihood (beyond ``allowed`` and rounding): a fault."""
        slack = _LL_DECREASE_RTOL * max(abs(prev), 1.0) + allowed
        if ll < prev - slack:
            raise FloatingPointError(
                f"GLLiM: the log-likelihood decreased at EM iteration {it} "
                f"({prev:.10g} -> {ll:.10g}); EM cannot decrease it, so this is a "
                "numerical fault: scale the features or increase reg_covar"
            )

    def _m_step(self, X: np.ndarray, Y: np.ndarray, resp: np.ndarray) -> np.ndarray:
        """M-GMM and M-mapping steps from the posteriors; returns them without removed columns."""
        resp = self._drop_small_components(resp, Y.shape[1])
        theta, irregular = em.m_step(
            X,
            Y,
            resp,
            covariance_type=self.covariance_type,
            shared_covariance=self.shared_covariance,
            reg_covar=self.reg_covar,
            floors=self._floors,
            X2=getattr(self, "_X2", None),
        )
        self._irregular |= irregular
        self.weights_, self.means_, self.covariances_ = (
            theta.weights,
            theta.means,
            theta.covariances,
        )
        self.A_, self.b_, self.sigma_ = theta.A, theta.b, theta.sigma
        self._gamma_chol, self._sigma_sqrt = theta.gamma_chol, theta.sigma_sqrt
        return resp

    def _drop_small_components(self, resp: np.ndarray, L: int) -> np.ndarray:
        """The posteriors without the components of fewer than L + 2 effective samples (§4.4).

        Their indices (into the initial K) join ``removed_components_``, with a
        :class:`GLLiMWarning`; raises ValueError when none would be left.
        """
        r = resp.sum(axis=0)
        keep = r >= L + 2
        if keep.all():
            return resp
        gone = self._component_ids[~keep].tolist()
        if keep.sum() == 0:
            raise ValueError(
                f"every GLLiM component has fewer than L + 2 = {L + 2} effective samples "
                f"(N={len(resp)}, K={len(r)}); use fewer components or more data"
            )
        warnings.warn(
            f"GLLiM component(s) {gone} removed: fewer than L + 2 = {L + 2} effective "
            f"samples (total responsibilities {np.round(r[~keep], 3).tolist()})",
            GLLiMWarning,
            stacklevel=5,  # GLLiM.fit
        )
        self.removed_components_.extend(gone)
        self._component_ids = self._component_ids[keep]
        self._removed = self._irregular = True
        return resp[:, keep]

    def _inverse_params(self) -> InverseParams:
        """θ as fitted so far (the attributes ``weights_`` … ``sigma_`` and their factors)."""
        return InverseParams(
            self.weights_,
            self.means_,
            self.covariances_,
            self.A_,
            self.b_,
            self.sigma_,
            self.covariance_type,
            self._gamma_chol,
            self._sigma_sqrt,
        )

    def _penalty(self, r: np.ndarray) -> float:
        """The penalty of ``reg_covar`` at the current parameters (:func:`.em.penalty`)."""
        return em.penalty(self.reg_covar, r, self._inverse_params())

    def _log_joint(self, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
        """Joint log-densities of every sample and component, (N, K) (:func:`.em.log_joint`)."""
        return em.log_joint(X, Y, self._inverse_params(), getattr(self, "_X2", None))

    def _e_step(self, X: np.ndarray, Y: np.ndarray) -> tuple[float, np.ndarray]:
        """Posteriors μ_nk (eq. 4.5–4.6) and the per-sample observed-data log-likelihood."""
        lj = self._log_joint(X, Y)
        norm = logsumexp(lj, axis=1)
        with np.errstate(invalid="ignore"):
            resp = np.exp(lj - norm[:, None])
        return float(np.mean(norm)), resp

    def _forward_params(self) -> ForwardParams:
        """θ* from θ (:func:`.params.forward_params`)."""
        return forward_params(self._inverse_params())

    # ---------------------------------------------------------------- prediction

    def predict_components(self, X) -> np.ndarray:
        """The forward gate ν*_k(x) ∝ π_k N(x; c*_k, Γ*_k) (eq. 4.3), shape (N, K)."""
        with self._blas():
            return self._predict_components_impl(X)

    def _predict_components_impl(self, X) -> np.ndarray:
        X = self._check_predict_X(X)
        return self.forward_params_.gate(X)

    def predict(self, X) -> np.ndarray:
        """ŷ = E[y | x] = Σ_k ν*_k(x)(A*_k x + b*_k) (eq. 4.4).

        Returns
        -------
        ndarray of shape (N, L), or (N,) when ``y`` was 1-D at fit.
        """
        with self._blas():
            return self._predict_impl(X)

    def _predict_impl(self, X) -> np.ndarray:
        X = self._check_predict_X(X)
        fp = self.forward_params_
        nu = fp.gate(X)
        per_k = np.einsum("nd,kld->knl", X, fp.A) + fp.b[:, None, :]
        y_hat = np.einsum("nk,knl->nl", nu, per_k)
        return y_hat[:, 0] if self._y_1d else y_hat

    def log_likelihood(self, X, y) -> np.ndarray:
        """Per-sample observed-data log-likelihood log Σ_k π_k N(y_n; c_k, Γ_k) N(x_n; …)."""
        with self._blas():
            return self._log_likelihood_impl(X, y)

    def _log_likelihood_impl(self, X, y) -> np.ndarray:
        X = self._check_predict_X(X)
        Y = _check_y(y)
        if Y.shape[1] != self.n_targets_:
            raise ValueError(
                f"y has {Y.shape[1]} targets, but GLLiM was fitted with {self.n_targets_}"
            )
        if len(X) != len(Y):
            raise ValueError(f"X and y have different numbers of samples: {len(X)} and {len(Y)}")
        return logsumexp(self._log_joint(X, Y), axis=1)


# --------------------------------------------------------------------------------------------
# input checks


def _as_finite_array(a, name: str) -> np.ndarray:
    if a is None:
        what = "the target y" if name == "y" else name
        raise ValueError(f"GLLiM requires {name} to be passed, but {what} is None")
    arr = float_array(a, name)
    if arr.ndim == 0:
        raise ValueError(f"{name} must be an array, got a scalar")
    bad = ~np.isfinite(arr)
    if bad.any():
        row = int(np.flatnonzero(bad.reshape(len(arr), -1).any(axis=1))[0])
        raise ValueError(f"{name} contains NaN or infinity (first at row {row})")
    return arr


def _check_X(X) -> np.ndarray:
    X = _as_finite_array(X, "X")
    if X.ndim != 2:
        raise ValueError(
            f"X must be 2-D (n_samples, n_features), got shape {X.shape}. Reshape your data "
            "with X.reshape(-1, 1) for one feature or X.reshape(1, -1) for one sample."
        )
    if X.shape[0] == 0:
        raise ValueError(f"Found X with 0 sample(s) (shape={X.shape}) while 1 is required.")
    if X.shape[1] == 0:
        raise ValueError(
            f"Found X with 0 feature(s) (shape={X.shape}) while a minimum of 1 is required."
        )
    return X


def _check_y(y) -> np.ndarray:
    y = _as_finite_array(y, "y")
    if y.ndim == 1:
        y = y[:, None]
    if y.ndim != 2:
        raise ValueError(f"y must be 1-D or 2-D (n_samples, n_targets), got shape {y.shape}")
    if y.shape[1] == 0:
        raise ValueError(f"y must have at least one target, got shape {y.shape}")
    return y
