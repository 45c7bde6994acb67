"""GLLiM: a Gaussian mixture of linear inverse regressions (thesis §4.3–4.4, eq. 4.1–4.6).

The regression layer of chapter 4's *deep mixture of linear inverse regressions* is the
Gaussian Locally-Linear Mapping (GLLiM) of Deleforge, Forbes & Horaud (2015), "High-dimensional
regression with Gaussian mixtures and partially-latent response variables" (thesis ref. [37]),
in its fully observed ("hybrid" with no latent response W) form. It is written here by hand
because no maintained Python library implements it (scikit-learn has no mixture of regressions;
the authors' reference implementations are MATLAB and the R package ``xLLiM``).

Model (inverse regression, eq. 4.1), with a low-dimensional target y ∈ ℝᴸ as the *input* and a
high-dimensional feature vector x ∈ ℝᴰ as the *output*::

    P(Z = k) = π_k,     y | Z=k ~ N(c_k, Γ_k),     x | y, Z=k ~ N(A_k y + b_k, Σ_k).

The inverse parameters θ = {π_k, c_k, Γ_k, A_k, b_k, Σ_k} are estimated by EM (§4.4,
Algorithm 1 without its M-network step); the forward parameters θ* of p(y | x) (eq. 4.3) follow
in closed form (the formulas after eq. 4.3) and give the prediction ŷ = E[y | x] (eq. 4.4).

M-step (derived from the expected complete-data log-likelihood, eq. 4.7)
-----------------------------------------------------------------------
With posteriors μ_nk, write r_k = Σ_n μ_nk, and

    Q(θ) = Σ_n Σ_k μ_nk [log π_k + log N(y_n; c_k, Γ_k) + log N(x_n; A_k y_n + b_k, Σ_k)].

*M-GMM*: the first two terms are a weighted Gaussian mixture in y, so

    π_k = r_k / Σ_j r_j,   c_k = Σ_n μ_nk y_n / r_k,   Γ_k = Σ_n μ_nk (y_n − c_k)(y_n − c_k)ᵀ / r_k.

*M-mapping*: for any fixed Σ_k the last term is maximised over (A_k, b_k) by minimising
Σ_n μ_nk ‖x_n − A_k y_n − b_k‖²_{Σ_k⁻¹}; since every sample of component k shares the same
Σ_k, this generalised least squares reduces to D weighted least squares of x on [y, 1]
(independent of Σ_k)::

    [A_k  b_k] = (Σ_n μ_nk x_n ỹ_nᵀ)(Σ_n μ_nk ỹ_n ỹ_nᵀ)⁻¹,  ỹ_n = [y_n; 1],

i.e. with the weighted means x̄_k = Σ_n μ_nk x_n / r_k and c_k,

    A_k = S_xy,k S_yy,k⁻¹,   b_k = x̄_k − A_k c_k,
    S_xy,k = Σ_n μ_nk (x_n − x̄_k)(y_n − c_k)ᵀ,   S_yy,k = Σ_n μ_nk (y_n − c_k)(y_n − c_k)ᵀ.

Then, with residuals e_nk = x_n − A_k y_n − b_k and S_k = Σ_n μ_nk e_nk e_nkᵀ / r_k, the
maximiser over Σ_k is S_k ("full"), diag(S_k) ("diag", the thesis's §4.3 assumption) or
tr(S_k)/D · I ("iso", Σ_k = λ_k⁻¹ I of eq. 4.9). When Σ_k is tied across components
(``shared_covariance=True``) the maximiser is the pooled Σ_k r_k S_k / Σ_k r_k, reduced the same
way. ``reg_covar`` is added to the diagonals of Γ_k and Σ_k (this is the exact maximiser of Q
penalised by −(reg_covar/2) Σ_k r_k tr(Γ_k⁻¹ + Σ_k⁻¹)).

E-step (eq. 4.5–4.6): log μ_nk = log π_k + log N(y_n; c_k, Γ_k) + log N(x_n; A_k y_n + b_k, Σ_k)
− log Σ_j (…), computed with log-sum-exp; its normaliser is the observed-data log-likelihood.

Forward parameters (after eq. 4.3; D×D matrices are never formed for "diag"/"iso" Σ)::

    c*_k = A_k c_k + b_k,   Γ*_k = Σ_k + A_k Γ_k A_kᵀ,   π*_k = π_k,
    Σ*_k = (Γ_k⁻¹ + A_kᵀ Σ_k⁻¹ A_k)⁻¹,   A*_k = Σ*_k A_kᵀ Σ_k⁻¹,
    b*_k = Σ*_k (Γ_k⁻¹ c_k − A_kᵀ Σ_k⁻¹ b_k).

N(x; c*_k, Γ*_k), needed by the gate ν*_k of eq. 4.3, is evaluated with the Woodbury identity
Γ*_k⁻¹ = Σ_k⁻¹ − Σ_k⁻¹ A_k Σ*_k A_kᵀ Σ_k⁻¹ and the matrix determinant lemma
log|Γ*_k| = log|Σ_k| + log|Γ_k| + log|Σ*_k⁻¹| (Γ*_k is Σ_k plus a rank-L term).
"""

from __future__ import annotations

import contextlib
import dataclasses
import numbers
import warnings

import numpy as np
from scipy import linalg, sparse
from scipy.special import logsumexp
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted
from threadpoolctl import threadpool_limits

__all__ = ["ForwardParams", "GLLiM", "GLLiMWarning"]

_LOG_2PI = float(np.log(2.0 * np.pi))
_COVARIANCE_TYPES = ("iso", "diag", "full")
_INITS = ("gmm", "kmeans")
_REG_TRIES = 4  # a failed Cholesky is retried with 10×, 100×, 1000×, 10000× the regularisation
_SINGULAR_RTOL = 1e-12  # a variance below this fraction of the data's mean variance is zero
_LL_DECREASE_RTOL = 1e-7  # a larger relative drop of the log-likelihood is a numerical fault


class GLLiMWarning(UserWarning):
    """A degenerate situation that GLLiM handled (component removed, extra regularisation)."""


# --------------------------------------------------------------------------------------------
# input checks


def _as_finite_array(a, name: str) -> np.ndarray:
    if a is None:
        what = "the target y" if name == "y" else name
        raise ValueError(f"GLLiM requires {name} to be passed, but {what} is None")
    if sparse.issparse(a):
        raise ValueError(f"{name} is sparse; GLLiM needs a dense array (sparse input unsupported)")
    try:
        arr = np.asarray(a)
        if np.iscomplexobj(arr):
            raise ValueError(f"Complex data not supported: {name} is complex")
        arr = arr.astype(np.float64, copy=False)
    except TypeError as exc:
        raise ValueError(f"{name} must be an array of numbers: {exc}") from exc
    except ValueError as exc:
        if "Complex" in str(exc):
            raise
        raise ValueError(f"{name} must be an array of numbers: {exc}") from exc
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


# --------------------------------------------------------------------------------------------
# linear algebra helpers


def _cholesky(M: np.ndarray, reg: float, what: str, floor: float = 0.0) -> tuple[np.ndarray, float]:
    """Lower Cholesky factor of M and the extra diagonal that had to be added (0 if none).

    The factorisation fails when LAPACK refuses M or when a pivot (a squared diagonal entry
    of the factor) is ≤ ``floor`` (numerically singular). It is then retried with
    max(``reg``, ``floor``) (or 1e-10 of the mean diagonal when both are 0) times 10, 100, …
    added to the diagonal, with a :class:`GLLiMWarning`; after :data:`_REG_TRIES` failures a
    :class:`numpy.linalg.LinAlgError` says what was singular.
    """

    def attempt(extra):
        try:
            chol = linalg.cholesky(M + extra * eye, lower=True, check_finite=False)
        except linalg.LinAlgError:
            return None
        return chol if np.min(np.diag(chol)) ** 2 > floor else None

    eye = np.eye(len(M))
    chol = attempt(0.0)
    if chol is not None:
        return chol, 0.0
    scale = float(np.mean(np.abs(np.diag(M)))) or 1.0
    base = max(reg if reg > 0 else 1e-10 * scale, floor)
    for j in range(1, _REG_TRIES + 1):
        extra = base * 10.0**j
        chol = attempt(extra)
        if chol is not None:
            warnings.warn(
                f"{what} is singular; added {extra:.3g} to its diagonal",
                GLLiMWarning,
                stacklevel=4,
            )
            return chol, extra
    raise np.linalg.LinAlgError(
        f"{what} is not positive definite even after adding {extra:.3g} to its diagonal; "
        "increase reg_covar, use fewer components or remove constant features"
    )


def _positive_variances(
    v: np.ndarray, reg: float, what: str, floor: float = 0.0
) -> tuple[np.ndarray, float]:
    """Diagonal (or isotropic) variances kept above ``floor``, like :func:`_cholesky`."""
    if np.all(v > floor):
        return v, 0.0
    scale = float(np.mean(np.abs(v))) or 1.0
    extra = 10.0 * max(reg if reg > 0 else 1e-10 * scale, floor)
    warnings.warn(
        f"{what} has (near-)zero variances; added {extra:.3g} to them", GLLiMWarning, stacklevel=4
    )
    return v + extra, extra


def _residuals(X: np.ndarray, Y: np.ndarray, A: np.ndarray, b: np.ndarray, out: np.ndarray):
    """x_n − A y_n − b for all n, written into ``out`` (N, D) to spare N×D temporaries."""
    Y1 = np.column_stack([Y, np.ones(len(Y))])
    np.matmul(Y1, np.ascontiguousarray(np.column_stack([A, b]).T), out=out)  # one GEMM
    np.subtract(X, out, out=out)
    return out


def _gauss_logpdf_chol(diff: np.ndarray, chol: np.ndarray) -> np.ndarray:
    """log N(diff; 0, C) for the rows of ``diff`` (n, p), with C = chol cholᵀ."""
    z = linalg.solve_triangular(chol, diff.T, lower=True, check_finite=False)
    logdet = 2.0 * np.sum(np.log(np.diag(chol)))
    return -0.5 * (diff.shape[1] * _LOG_2PI + logdet + np.einsum("ij,ij->j", z, z))


def _whiten(sigma_sqrt: np.ndarray, covariance_type: str, M: np.ndarray, *, transpose=False):
    """Σ^{-1/2} M for M of shape (D, m); Σ^{-1/2} = L⁻¹ for "full" (Σ = L Lᵀ).

    With ``transpose`` it applies Σ^{-ᵀ/2} (L⁻ᵀ), so that two calls give Σ⁻¹ M.
    """
    if covariance_type == "full":
        return linalg.solve_triangular(
            sigma_sqrt, M, lower=True, trans="T" if transpose else "N", check_finite=False
        )
    s = np.asarray(sigma_sqrt)
    return M / (s[:, None] if s.ndim else s)


# --------------------------------------------------------------------------------------------
# forward parameters


@dataclasses.dataclass(frozen=True, eq=False)
class ForwardParams:
    """The forward parameters θ* of p(y | x) (eq. 4.3), derived from the inverse ones.

    Attributes
    ----------
    pi : ndarray of shape (K,)
        π*_k = π_k.
    c : ndarray of shape (K, D)
        c*_k = A_k c_k + b_k, the means of x in each component.
    A : ndarray of shape (K, L, D)
        A*_k = Σ*_k A_kᵀ Σ_k⁻¹.
    b : ndarray of shape (K, L)
        b*_k = Σ*_k (Γ_k⁻¹ c_k − A_kᵀ Σ_k⁻¹ b_k).
    Sigma : ndarray of shape (K, L, L)
        Σ*_k = (Γ_k⁻¹ + A_kᵀ Σ_k⁻¹ A_k)⁻¹, the covariance of y given x in component k.
    log_det_Gamma : ndarray of shape (K,)
        log|Γ*_k| by the matrix determinant lemma. Γ*_k = Σ_k + A_k Γ_k A_kᵀ itself (D×D) is
        not stored; :meth:`gamma_dense` forms it on demand.
    covariance_type : str
        The type of the inverse Σ_k ("iso", "diag" or "full").

    The remaining fields are what the Woodbury evaluation of N(x; c*_k, Γ*_k) needs: the
    whitening of the inverse noise (``sigma_sqrt``: standard deviations (K,) or (K, D), or the
    lower Cholesky factors (K, D, D) for "full"), the whitened A_k (``white_A`` = Σ_k^{-1/2} A_k,
    (K, D, L)), the lower Cholesky factor of Σ*_k⁻¹ (``precision_chol``, (K, L, L)), and the
    inverse A_k, Γ_k (for :meth:`gamma_dense`).
    """

    pi: np.ndarray
    c: np.ndarray
    A: np.ndarray
    b: np.ndarray
    Sigma: np.ndarray
    log_det_Gamma: np.ndarray
    covariance_type: str
    sigma_sqrt: np.ndarray = dataclasses.field(repr=False)
    white_A: np.ndarray = dataclasses.field(repr=False)
    precision_chol: np.ndarray = dataclasses.field(repr=False)
    inverse_A: np.ndarray = dataclasses.field(repr=False)
    inverse_Gamma: np.ndarray = dataclasses.field(repr=False)

    @property
    def n_components(self) -> int:
        return len(self.pi)

    def log_gaussian(self, X: np.ndarray) -> np.ndarray:
        """log N(x_n; c*_k, Γ*_k), shape (N, K), by Woodbury and the determinant lemma.

        With z = Σ_k^{-1/2}(x − c*_k) and W = Σ_k^{-1/2} A_k, the Mahalanobis term is
        (x − c*_k)ᵀ Γ*_k⁻¹ (x − c*_k) = ‖z‖² − ‖P⁻¹ᐟ² Wᵀz‖², P = Γ_k⁻¹ + WᵀW = Σ*_k⁻¹.
        Cost O(N D L) per component for "diag"/"iso" (O(N D²) for "full").
        """
        X = np.asarray(X, dtype=np.float64)
        out = np.empty((X.shape[0], self.n_components))
        D = X.shape[1]
        for k in range(self.n_components):
            z = _whiten(self.sigma_sqrt[k], self.covariance_type, (X - self.c[k]).T)  # (D, N)
            u = self.white_A[k].T @ z  # (L, N)
            v = linalg.solve_triangular(self.precision_chol[k], u, lower=True, check_finite=False)
            maha = np.einsum("ij,ij->j", z, z) - np.einsum("ij,ij->j", v, v)
            maha = np.maximum(maha, 0.0)  # Γ*_k is positive definite; clip rounding
            out[:, k] = -0.5 * (D * _LOG_2PI + self.log_det_Gamma[k] + maha)
        return out

    def gate(self, X: np.ndarray) -> np.ndarray:
        """ν*_k(x) ∝ π*_k N(x; c*_k, Γ*_k) (eq. 4.3), shape (N, K), computed in log space."""
        lw = np.log(self.pi) + self.log_gaussian(X)
        return np.exp(lw - logsumexp(lw, axis=1, keepdims=True))

    def gamma_dense(self, k: int) -> np.ndarray:
        """Γ*_k = Σ_k + A_k Γ_k A_kᵀ as a dense (D, D) matrix (for inspection and small D)."""
        A = self.inverse_A[k]
        if self.covariance_type == "full":
            sigma = self.sigma_sqrt[k] @ self.sigma_sqrt[k].T
        else:
            s2 = np.broadcast_to(np.asarray(self.sigma_sqrt[k]) ** 2, (A.shape[0],))
            sigma = np.diag(s2)
        return sigma + A @ self.inverse_Gamma[k] @ A.T


# --------------------------------------------------------------------------------------------
# the estimator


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
        K = self.n_components
        if not isinstance(K, numbers.Integral) or isinstance(K, bool) or K < 1:
            raise ValueError(f"n_components must be a positive integer, got {K!r}")
        if K > n_samples:
            raise ValueError(f"n_components={K} is larger than the number of samples ({n_samples})")
        if self.covariance_type not in _COVARIANCE_TYPES:
            raise ValueError(
                f"covariance_type must be one of {_COVARIANCE_TYPES}, got {self.covariance_type!r}"
            )
        if not isinstance(self.max_iter, numbers.Integral) or self.max_iter < 1:
            raise ValueError(f"max_iter must be a positive integer, got {self.max_iter!r}")
        if not (isinstance(self.tol, numbers.Real) and self.tol >= 0):
            raise ValueError(f"tol must be a non-negative number, got {self.tol!r}")
        if not (isinstance(self.reg_covar, numbers.Real) and self.reg_covar >= 0):
            raise ValueError(f"reg_covar must be a non-negative number, got {self.reg_covar!r}")
        if isinstance(self.init, str) and self.init not in _INITS:
            raise ValueError(f"init must be one of {_INITS} or an array, got {self.init!r}")

    def _check_predict_X(self, X) -> np.ndarray:
        check_is_fitted(self, "forward_params_")
        X = _check_X(X)
        if X.shape[1] != self.n_features_in_:
            raise ValueError(
                f"X has {X.shape[1]} features, but GLLiM was fitted with "
                f"{self.n_features_in_} features"
            )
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
        if K == 1:
            return np.ones((N, 1))
        from sklearn.cluster import KMeans
        from sklearn.mixture import GaussianMixture
        from threadpoolctl import threadpool_limits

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
        X = _check_X(X)
        y = _as_finite_array(y, "y")
        y_in_ndim = y.ndim
        Y = _check_y(y)
        if len(X) != len(Y):
            raise ValueError(f"X and y have different numbers of samples: {len(X)} and {len(Y)}")
        N, D = X.shape
        L = Y.shape[1]
        self._check_params(N)
        if N < L + 2:
            raise ValueError(
                f"GLLiM needs at least L + 2 = {L + 2} samples (thesis §4.4), got n_samples={N}"
            )
        resp = self.initial_responsibilities(Y)

        self.n_features_in_ = D
        self.n_targets_ = L
        self._y_1d = y_in_ndim == 1
        self.removed_components_ = []
        self._component_ids = np.arange(resp.shape[1])
        # variances (pivots) at or below these are numerically zero and get regularised
        self._floors = tuple(
            _SINGULAR_RTOL * (float(np.mean(np.var(a, axis=0))) or 1.0) for a in (X, Y)
        )
        self.log_likelihood_ = []
        self.converged_ = False
        self._X2 = None if self.covariance_type == "full" else X * X  # reused by every step
        prev = pen_prev = None
        for it in range(1, self.max_iter + 1):
            self._removed = self._irregular = False  # set by removals / extra regularisation
            r_before = resp.sum(axis=0)
            resp = self._m_step(X, Y, resp)
            pen_new = None if self._irregular or prev is None else self._penalty(r_before)
            ll, resp = self._e_step(X, Y)
            if not np.isfinite(ll):
                raise FloatingPointError(
                    f"GLLiM: the log-likelihood is {ll} at EM iteration {it}; scale the "
                    "features or increase reg_covar"
                )
            self.log_likelihood_.append(ll)
            if self.verbose:
                print(f"GLLiM iteration {it}: log-likelihood {ll:.8g} (K={len(self.weights_)})")
            self.n_iter_ = it
            if prev is not None and pen_new is not None:
                # EM with reg_covar cannot lose more than the drop of its penalty (see _penalty)
                slack = _LL_DECREASE_RTOL * max(abs(prev), 1.0) + max(pen_prev - pen_new, 0.0)
                if ll < prev - slack:
                    raise FloatingPointError(
                        f"GLLiM: the log-likelihood decreased at EM iteration {it} "
                        f"({prev:.10g} -> {ll:.10g}); EM cannot decrease it, so this is a "
                        "numerical fault: scale the features or increase reg_covar"
                    )
            # converged: relative change below tol (not after a removal, which changes K)
            if prev is not None and not self._removed:
                if abs(ll - prev) < self.tol * (abs(prev) if prev != 0 else 1.0):
                    self.converged_ = True
                    break
            prev, pen_prev = ll, self._penalty(resp.sum(axis=0))
        self.responsibilities_ = resp
        self.forward_params_ = self._forward_params()
        del self._removed, self._irregular, self._floors
        return self

    def _m_step(self, X: np.ndarray, Y: np.ndarray, resp: np.ndarray) -> np.ndarray:
        """M-GMM and M-mapping steps from the posteriors; returns them without removed columns."""
        N, D = X.shape
        L = Y.shape[1]
        reg = float(self.reg_covar)
        xfl, yfl = self._floors
        r = resp.sum(axis=0)
        keep = r >= L + 2
        if not keep.all():
            gone = self._component_ids[~keep].tolist()
            if keep.sum() == 0:
                raise ValueError(
                    f"every GLLiM component has fewer than L + 2 = {L + 2} effective samples "
                    f"(N={N}, K={len(r)}); use fewer components or more data"
                )
            warnings.warn(
                f"GLLiM component(s) {gone} removed: fewer than L + 2 = {L + 2} effective "
                f"samples (total responsibilities {np.round(r[~keep], 3).tolist()})",
                GLLiMWarning,
                stacklevel=3,
            )
            self.removed_components_.extend(gone)
            self._component_ids = self._component_ids[keep]
            resp, r = resp[:, keep], r[keep]
            self._removed = self._irregular = True
        K = len(r)

        # M-GMM
        pi = r / r.sum()
        c = (resp.T @ Y) / r[:, None]
        xbar = (resp.T @ X) / r[:, None]
        gamma = np.empty((K, L, L))
        A = np.empty((K, D, L))
        b = np.empty((K, D))
        full = self.covariance_type == "full"
        # G_k = Σ_n μ_nk x_n ỹ_nᵀ with ỹ = (y, 1), all K at once: one GEMM (D, N) × (N, K(L+1))
        Y1 = np.column_stack([Y, np.ones(N)])
        G = (X.T @ (resp[:, :, None] * Y1[:, None, :]).reshape(N, K * (L + 1))).reshape(D, K, L + 1)
        buf = np.empty_like(X) if full else None
        S = np.empty((K, D, D)) if full else None
        for k in range(K):
            w = resp[:, k]
            Yc = Y - c[k]
            wYc = Yc * w[:, None]
            Syy = Yc.T @ wYc
            if not np.all(np.isfinite(Syy)):
                raise FloatingPointError("GLLiM: non-finite target covariance in the M-step")
            gamma[k] = Syy / r[k]
            # M-mapping: weighted least squares of x on [y, 1] (independent of Σ_k)
            chol, extra = _cholesky(
                Syy, reg * r[k], f"the weighted target scatter of component {k}", yfl * r[k]
            )
            self._irregular |= extra > 0
            # Σ_n μ_nk x_n (y_n − c_k)ᵀ = Σ_n μ_nk (x_n − x̄_k)(y_n − c_k)ᵀ
            Sxy = G[:, k, :L] - np.outer(G[:, k, L], c[k])
            A[k] = linalg.cho_solve((chol, True), Sxy.T, check_finite=False).T
            b[k] = xbar[k] - A[k] @ c[k]
            if full:
                R = _residuals(X, Y, A[k], b[k], buf)
                R *= np.sqrt(w)[:, None]
                S[k] = R.T @ R / r[k]
        if not full:
            # Σ_n μ_nk (x_nd − ã_kdᵀ ỹ_n)² expanded: Σ μ x² − 2 ã_kdᵀ G_kd + ã_kdᵀ C_k ã_kd with
            # C_k = Σ_n μ_nk ỹ_n ỹ_nᵀ — two GEMMs instead of K passes over an (N, D) residual
            At = np.concatenate([A, b[:, :, None]], axis=2)  # (K, D, L+1)
            C = np.einsum("nk,nj,nl->kjl", resp, Y1, Y1)
            X2 = self._X2 if getattr(self, "_X2", None) is not None else X * X
            S = (
                resp.T @ X2
                - 2.0 * np.einsum("kdj,dkj->kd", At, G)
                + np.einsum("kdj,kjl,kdl->kd", At, C, At)
            ) / r[:, None]
            np.maximum(S, 0.0, out=S)  # rounding of the expansion
        if self.shared_covariance:
            pooled = np.tensordot(r / r.sum(), S, axes=1)
            S = np.broadcast_to(pooled, S.shape)
        gamma += reg * np.eye(L)
        if full:
            sigma = S + reg * np.eye(D)
        elif self.covariance_type == "diag":
            sigma = S + reg
        else:
            sigma = S.mean(axis=1) + reg
        if not (np.all(np.isfinite(A)) and np.all(np.isfinite(sigma))):
            raise FloatingPointError("GLLiM: non-finite mapping parameters in the M-step")

        # Cholesky factors (and extra regularisation where needed)
        gamma_chol = np.empty_like(gamma)
        for k in range(K):
            gamma_chol[k], extra = _cholesky(gamma[k], reg, f"Γ of component {k}", yfl)
            if extra:
                gamma[k] += extra * np.eye(L)
                self._irregular = True
        sigma = np.array(sigma)  # writable copy (it may be a broadcast view)
        if full:
            sigma_sqrt = np.empty_like(sigma)
            n_distinct = 1 if self.shared_covariance else K
            for k in range(n_distinct):
                what = "the shared Σ" if self.shared_covariance else f"Σ of component {k}"
                sigma_sqrt[k], extra = _cholesky(sigma[k], reg, what, xfl)
                if extra:
                    sigma[k] += extra * np.eye(D)
                    self._irregular = True
            if self.shared_covariance:
                sigma[:] = sigma[0]
                sigma_sqrt[:] = sigma_sqrt[0]
        else:
            what = "the shared Σ" if self.shared_covariance else "Σ"
            sigma, extra = _positive_variances(sigma, reg, what, xfl)
            self._irregular |= extra > 0
            sigma_sqrt = np.sqrt(sigma)

        self.weights_, self.means_, self.covariances_ = pi, c, gamma
        self.A_, self.b_, self.sigma_ = A, b, sigma
        self._gamma_chol, self._sigma_sqrt = gamma_chol, sigma_sqrt
        return resp

    def _penalty(self, r: np.ndarray) -> float:
        """(reg_covar / 2N) Σ_k r_k (tr Γ_k⁻¹ + tr Σ_k⁻¹) at the current parameters.

        Adding ``reg_covar`` to the covariances makes the M-step the exact maximiser of
        Q(θ) − Pen(θ; r) with this penalty, so one EM iteration θ → θ' (with the posterior
        totals r of θ) changes the log-likelihood by at least Pen(θ'; r) − Pen(θ; r): the
        log-likelihood can fall by as much as the penalty does, and not more. The decrease
        check of :meth:`fit` allows that drop.
        """
        if self.reg_covar == 0:
            return 0.0
        D = self.A_.shape[1]
        tr = np.empty(len(r))
        for k in range(len(r)):
            Lg = self._gamma_chol[k]
            tr[k] = np.sum(linalg.solve_triangular(Lg, np.eye(len(Lg)), lower=True) ** 2)
            if self.covariance_type == "full":
                Ls = self._sigma_sqrt[k]
                tr[k] += np.sum(linalg.solve_triangular(Ls, np.eye(D), lower=True) ** 2)
            elif self.covariance_type == "diag":
                tr[k] += np.sum(1.0 / self.sigma_[k])
            else:
                tr[k] += D / self.sigma_[k]
        return float(self.reg_covar * (r @ tr) / (2.0 * r.sum()))

    def _log_joint(self, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
        """log π_k + log N(y_n; c_k, Γ_k) + log N(x_n; A_k y_n + b_k, Σ_k), shape (N, K)."""
        N, D = X.shape
        K = len(self.weights_)
        out = np.empty((N, K))
        for k in range(K):
            out[:, k] = np.log(self.weights_[k]) + _gauss_logpdf_chol(
                Y - self.means_[k], self._gamma_chol[k]
            )
        if self.covariance_type == "full":
            buf = np.empty_like(X)
            for k in range(K):
                R = _residuals(X, Y, self.A_[k], self.b_[k], buf)
                out[:, k] += _gauss_logpdf_chol(R, self._sigma_sqrt[k])
            return out
        # diagonal / isotropic Σ_k: ‖x − Ã_k ỹ‖²_Σ⁻¹ = Σ x²/s − 2 xᵀ Σ⁻¹ Ã_k ỹ + ỹᵀ Ã_kᵀ Σ⁻¹ Ã_k ỹ,
        # with ỹ = (y, 1): two GEMMs over the (N, D) features instead of K passes
        L1 = Y.shape[1] + 1
        Y1 = np.column_stack([Y, np.ones(N)])
        inv = 1.0 / np.asarray(self.sigma_, dtype=np.float64)  # (K, D) or (K,)
        At = np.concatenate([self.A_, self.b_[:, :, None]], axis=2)  # (K, D, L+1)
        X2 = self._X2 if getattr(self, "_X2", None) is not None else X * X
        if self.covariance_type == "diag":
            quad = X2 @ inv.T  # (N, K)
            B = At * inv[:, :, None]
            M = np.einsum("kdj,kdl->kjl", B, At)
            logdet = np.sum(np.log(self.sigma_), axis=1)
        else:
            quad = X2.sum(axis=1)[:, None] * inv[None, :]
            B = At * inv[:, None, None]
            M = np.einsum("kdj,kdl->kjl", At, At) * inv[:, None, None]
            logdet = D * np.log(self.sigma_)
        XB = (X @ B.transpose(1, 0, 2).reshape(D, K * L1)).reshape(N, K, L1)
        maha = quad - 2.0 * np.einsum("nkj,nj->nk", XB, Y1)
        maha += np.einsum("nj,kjl,nl->nk", Y1, M, Y1)
        np.maximum(maha, 0.0, out=maha)  # rounding of the expansion
        out += -0.5 * (D * _LOG_2PI + logdet[None, :] + maha)
        return out

    def _e_step(self, X: np.ndarray, Y: np.ndarray) -> tuple[float, np.ndarray]:
        """Posteriors μ_nk (eq. 4.5–4.6) and the per-sample observed-data log-likelihood."""
        lj = self._log_joint(X, Y)
        norm = logsumexp(lj, axis=1)
        with np.errstate(invalid="ignore"):
            resp = np.exp(lj - norm[:, None])
        return float(np.mean(norm)), resp

    def _forward_params(self) -> ForwardParams:
        """θ* from θ (the formulas after eq. 4.3), without D×D matrices for "diag"/"iso"."""
        K, D, L = self.A_.shape
        ct = self.covariance_type
        white_A = np.empty((K, D, L))
        prec_chol = np.empty((K, L, L))
        Sigma_star = np.empty((K, L, L))
        A_star = np.empty((K, L, D))
        b_star = np.empty((K, L))
        logdet = np.empty(K)
        c_star = np.einsum("kdl,kl->kd", self.A_, self.means_) + self.b_
        eye = np.eye(L)
        for k in range(K):
            W = _whiten(self._sigma_sqrt[k], ct, self.A_[k])  # Σ_k^{-1/2} A_k
            white_A[k] = W
            SiA = _whiten(self._sigma_sqrt[k], ct, W, transpose=True)  # Σ_k⁻¹ A_k
            gamma_inv = linalg.cho_solve((self._gamma_chol[k], True), eye, check_finite=False)
            P = gamma_inv + W.T @ W  # Σ*_k⁻¹ = Γ_k⁻¹ + A_kᵀ Σ_k⁻¹ A_k
            prec_chol[k], _ = _cholesky(P, 0.0, f"Σ*⁻¹ of component {k}")
            Sigma_star[k] = linalg.cho_solve((prec_chol[k], True), eye, check_finite=False)
            A_star[k] = Sigma_star[k] @ SiA.T
            b_star[k] = Sigma_star[k] @ (gamma_inv @ self.means_[k] - SiA.T @ self.b_[k])
            if ct == "full":
                logdet_sigma = 2.0 * np.sum(np.log(np.diag(self._sigma_sqrt[k])))
            elif ct == "diag":
                logdet_sigma = np.sum(np.log(self.sigma_[k]))
            else:
                logdet_sigma = D * np.log(self.sigma_[k])
            logdet_gamma = 2.0 * np.sum(np.log(np.diag(self._gamma_chol[k])))
            logdet[k] = logdet_sigma + logdet_gamma + 2.0 * np.sum(np.log(np.diag(prec_chol[k])))
        return ForwardParams(
            pi=self.weights_.copy(),
            c=c_star,
            A=A_star,
            b=b_star,
            Sigma=Sigma_star,
            log_det_Gamma=logdet,
            covariance_type=ct,
            sigma_sqrt=self._sigma_sqrt,
            white_A=white_A,
            precision_chol=prec_chol,
            inverse_A=self.A_,
            inverse_Gamma=self.covariances_,
        )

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
