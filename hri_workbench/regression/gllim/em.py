"""The EM steps of GLLiM (§4.4, Algorithm 1 without its M-network step).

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

E-step (eq. 4.5–4.6)
--------------------
log μ_nk = log π_k + log N(y_n; c_k, Γ_k) + log N(x_n; A_k y_n + b_k, Σ_k) − log Σ_j (…),
computed with log-sum-exp from :func:`log_joint`; its normaliser is the observed-data
log-likelihood.
"""

from __future__ import annotations

import numpy as np
from scipy import linalg

from .linalg import LOG_2PI, cholesky, gauss_logpdf_chol, positive_variances, residuals
from .params import InverseParams

__all__ = ["log_joint", "m_step", "penalty"]


def m_step(
    X: np.ndarray,
    Y: np.ndarray,
    resp: np.ndarray,
    *,
    covariance_type: str,
    shared_covariance: bool,
    reg_covar: float,
    floors: tuple[float, float],
    X2: np.ndarray | None = None,
) -> tuple[InverseParams, bool]:
    """M-GMM and M-mapping steps from the posteriors ``resp`` (N, K), every component kept.

    Parameters
    ----------
    X, Y : ndarray of shape (N, D) and (N, L)
        Features and targets.
    resp : ndarray of shape (N, K)
        The posteriors μ_nk; every component must have enough mass (the estimator removes the
        others first).
    covariance_type, shared_covariance, reg_covar
        As :class:`~.estimator.GLLiM`'s parameters.
    floors : (float, float)
        Variances (pivots) of x and of y at or below which a matrix is singular.
    X2 : ndarray of shape (N, D), optional
        ``X * X``, reused across iterations by "diag"/"iso".

    Returns
    -------
    theta : InverseParams
        The maximiser of Q (penalised by ``reg_covar``).
    irregular : bool
        Whether a matrix needed extra regularisation (with a :class:`~.linalg.GLLiMWarning`).

    Raises
    ------
    FloatingPointError
        On non-finite covariances or mapping parameters.
    """
    reg = float(reg_covar)
    x_floor, y_floor = floors
    r = resp.sum(axis=0)
    full = covariance_type == "full"

    # M-GMM
    pi = r / r.sum()
    c = (resp.T @ Y) / r[:, None]
    # M-mapping: weighted least squares of x on [y, 1] (independent of Σ_k); Γ_k on the way
    Y1 = np.column_stack([Y, np.ones(len(Y))])
    G = _cross_moments(X, Y1, resp)
    A, b, gamma, irregular = _m_mapping(X, Y, resp, r, c, G, reg, y_floor)
    # Σ_k from the residuals of the mapping
    if full:
        S = _full_scatter(X, Y, resp, r, A, b)
    else:
        S = _diagonal_scatter(X * X if X2 is None else X2, resp, r, A, b, G, Y1)
    if shared_covariance:
        pooled = np.tensordot(r / r.sum(), S, axes=1)
        S = np.broadcast_to(pooled, S.shape)
    gamma += reg * np.eye(Y.shape[1])
    sigma = _regularised_noise(S, reg, covariance_type)
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(sigma))):
        raise FloatingPointError("GLLiM: non-finite mapping parameters in the M-step")

    # Cholesky factors (and extra regularisation where needed)
    gamma_chol, extra_gamma = _gamma_factors(gamma, reg, y_floor)
    sigma, sigma_sqrt, extra_sigma = _sigma_factors(
        sigma, reg, x_floor, covariance_type, shared_covariance
    )
    theta = InverseParams(pi, c, gamma, A, b, sigma, covariance_type, gamma_chol, sigma_sqrt)
    return theta, irregular or extra_gamma or extra_sigma


def _cross_moments(X: np.ndarray, Y1: np.ndarray, resp: np.ndarray) -> np.ndarray:
    """G_k = Σ_n μ_nk x_n ỹ_nᵀ with ỹ = (y, 1), all K at once: one GEMM (D, N) × (N, K(L+1))."""
    N, K, L1 = len(X), resp.shape[1], Y1.shape[1]
    return (X.T @ (resp[:, :, None] * Y1[:, None, :]).reshape(N, K * L1)).reshape(-1, K, L1)


def _m_mapping(X, Y, resp, r, c, G, reg: float, y_floor: float):
    """A_k, b_k by weighted least squares, and Γ_k (before regularisation).

    Also returns whether a weighted target scatter needed extra regularisation.
    """
    K, D, L = len(r), X.shape[1], Y.shape[1]
    xbar = (resp.T @ X) / r[:, None]
    gamma = np.empty((K, L, L))
    A = np.empty((K, D, L))
    b = np.empty((K, D))
    irregular = False
    for k in range(K):
        w = resp[:, k]
        Yc = Y - c[k]
        wYc = Yc * w[:, None]
        Syy = Yc.T @ wYc
        if not np.all(np.isfinite(Syy)):
            raise FloatingPointError("GLLiM: non-finite target covariance in the M-step")
        gamma[k] = Syy / r[k]
        chol, extra = cholesky(
            Syy, reg * r[k], f"the weighted target scatter of component {k}", y_floor * r[k]
        )
        irregular |= extra > 0
        # Σ_n μ_nk x_n (y_n − c_k)ᵀ = Σ_n μ_nk (x_n − x̄_k)(y_n − c_k)ᵀ
        Sxy = G[:, k, :L] - np.outer(G[:, k, L], c[k])
        A[k] = linalg.cho_solve((chol, True), Sxy.T, check_finite=False).T
        b[k] = xbar[k] - A[k] @ c[k]
    return A, b, gamma, irregular


def _full_scatter(X, Y, resp, r, A, b) -> np.ndarray:
    """S_k = Σ_n μ_nk e_nk e_nkᵀ / r_k, shape (K, D, D)."""
    K, D = len(r), X.shape[1]
    buf = np.empty_like(X)
    S = np.empty((K, D, D))
    for k in range(K):
        R = residuals(X, Y, A[k], b[k], buf)
        R *= np.sqrt(resp[:, k])[:, None]
        S[k] = R.T @ R / r[k]
    return S


def _diagonal_scatter(X2, resp, r, A, b, G, Y1) -> np.ndarray:
    """diag(S_k), shape (K, D), without a pass over the (N, D) residuals of each component.

    Σ_n μ_nk (x_nd − ã_kdᵀ ỹ_n)² expanded: Σ μ x² − 2 ã_kdᵀ G_kd + ã_kdᵀ C_k ã_kd with
    C_k = Σ_n μ_nk ỹ_n ỹ_nᵀ — two GEMMs instead of K passes over an (N, D) residual.
    """
    At = np.concatenate([A, b[:, :, None]], axis=2)  # (K, D, L+1)
    C = np.einsum("nk,nj,nl->kjl", resp, Y1, Y1)
    S = (
        resp.T @ X2
        - 2.0 * np.einsum("kdj,dkj->kd", At, G)
        + np.einsum("kdj,kjl,kdl->kd", At, C, At)
    ) / r[:, None]
    np.maximum(S, 0.0, out=S)  # rounding of the expansion
    return S


def _regularised_noise(S: np.ndarray, reg: float, covariance_type: str) -> np.ndarray:
    """Σ_k from S_k: S_k ("full"), diag(S_k) ("diag") or tr(S_k)/D ("iso"), plus ``reg``."""
    if covariance_type == "full":
        return S + reg * np.eye(S.shape[-1])
    if covariance_type == "diag":
        return S + reg
    return S.mean(axis=1) + reg


def _gamma_factors(gamma: np.ndarray, reg: float, y_floor: float) -> tuple[np.ndarray, bool]:
    """Cholesky factors of the Γ_k; a singular one gets extra regularisation, in place."""
    L = gamma.shape[1]
    gamma_chol = np.empty_like(gamma)
    irregular = False
    for k in range(len(gamma)):
        gamma_chol[k], extra = cholesky(gamma[k], reg, f"Γ of component {k}", y_floor)
        if extra:
            gamma[k] += extra * np.eye(L)
            irregular = True
    return gamma_chol, irregular


def _sigma_factors(
    sigma: np.ndarray, reg: float, x_floor: float, covariance_type: str, shared: bool
) -> tuple[np.ndarray, np.ndarray, bool]:
    """Σ_k (a writable copy, regularised where singular), its square root and whether it was.

    The square root is the lower Cholesky factor for "full", the standard deviations otherwise.
    """
    sigma = np.array(sigma)  # writable copy (it may be a broadcast view)
    if covariance_type != "full":
        what = "the shared Σ" if shared else "Σ"
        sigma, extra = positive_variances(sigma, reg, what, x_floor)
        return sigma, np.sqrt(sigma), bool(extra > 0)
    D = sigma.shape[-1]
    sigma_sqrt = np.empty_like(sigma)
    irregular = False
    for k in range(1 if shared else len(sigma)):
        what = "the shared Σ" if shared else f"Σ of component {k}"
        sigma_sqrt[k], extra = cholesky(sigma[k], reg, what, x_floor)
        if extra:
            sigma[k] += extra * np.eye(D)
            irregular = True
    if shared:
        sigma[:] = sigma[0]
        sigma_sqrt[:] = sigma_sqrt[0]
    return sigma, sigma_sqrt, irregular


def penalty(reg_covar: float, r: np.ndarray, theta: InverseParams) -> float:
    """(reg_covar / 2N) Σ_k r_k (tr Γ_k⁻¹ + tr Σ_k⁻¹) at the parameters ``theta``.

    Adding ``reg_covar`` to the covariances makes the M-step the exact maximiser of
    Q(θ) − Pen(θ; r) with this penalty, so one EM iteration θ → θ' (with the posterior
    totals r of θ) changes the log-likelihood by at least Pen(θ'; r) − Pen(θ; r): the
    log-likelihood can fall by as much as the penalty does, and not more. The decrease
    check of :meth:`~.estimator.GLLiM.fit` allows that drop.
    """
    if reg_covar == 0:
        return 0.0
    D = theta.A.shape[1]
    tr = np.empty(len(r))
    for k in range(len(r)):
        Lg = theta.gamma_chol[k]
        tr[k] = np.sum(linalg.solve_triangular(Lg, np.eye(len(Lg)), lower=True) ** 2)
        if theta.covariance_type == "full":
            Ls = theta.sigma_sqrt[k]
            tr[k] += np.sum(linalg.solve_triangular(Ls, np.eye(D), lower=True) ** 2)
        elif theta.covariance_type == "diag":
            tr[k] += np.sum(1.0 / theta.sigma[k])
        else:
            tr[k] += D / theta.sigma[k]
    return float(reg_covar * (r @ tr) / (2.0 * r.sum()))


def log_joint(
    X: np.ndarray, Y: np.ndarray, theta: InverseParams, X2: np.ndarray | None = None
) -> np.ndarray:
    """Joint log-densities of every sample and component, shape (N, K).

    That is log π_k + log N(y_n; c_k, Γ_k) + log N(x_n; A_k y_n + b_k, Σ_k). ``X2`` is
    ``X * X`` when the caller has it ("diag"/"iso").
    """
    K = len(theta.weights)
    out = np.empty((len(X), K))
    for k in range(K):
        out[:, k] = np.log(theta.weights[k]) + gauss_logpdf_chol(
            Y - theta.means[k], theta.gamma_chol[k]
        )
    if theta.covariance_type == "full":
        buf = np.empty_like(X)
        for k in range(K):
            R = residuals(X, Y, theta.A[k], theta.b[k], buf)
            out[:, k] += gauss_logpdf_chol(R, theta.sigma_sqrt[k])
        return out
    out += _diagonal_log_gaussian(X, Y, theta, X * X if X2 is None else X2)
    return out


def _diagonal_log_gaussian(X, Y, theta: InverseParams, X2) -> np.ndarray:
    """Log-densities log N(x_n; A_k y_n + b_k, Σ_k) for diagonal / isotropic Σ_k, (N, K).

    ‖x − Ã_k ỹ‖²_Σ⁻¹ = Σ x²/s − 2 xᵀ Σ⁻¹ Ã_k ỹ + ỹᵀ Ã_kᵀ Σ⁻¹ Ã_k ỹ, with ỹ = (y, 1): two GEMMs
    over the (N, D) features instead of K passes.
    """
    N, D = X.shape
    K = len(theta.weights)
    L1 = Y.shape[1] + 1
    Y1 = np.column_stack([Y, np.ones(N)])
    inv = 1.0 / np.asarray(theta.sigma, dtype=np.float64)  # (K, D) or (K,)
    At = np.concatenate([theta.A, theta.b[:, :, None]], axis=2)  # (K, D, L+1)
    if theta.covariance_type == "diag":
        quad = X2 @ inv.T  # (N, K)
        B = At * inv[:, :, None]
        M = np.einsum("kdj,kdl->kjl", B, At)
        logdet = np.sum(np.log(theta.sigma), axis=1)
    else:
        quad = X2.sum(axis=1)[:, None] * inv[None, :]
        B = At * inv[:, None, None]
        M = np.einsum("kdj,kdl->kjl", At, At) * inv[:, None, None]
        logdet = D * np.log(theta.sigma)
    XB = (X @ B.transpose(1, 0, 2).reshape(D, K * L1)).reshape(N, K, L1)
    maha = quad - 2.0 * np.einsum("nkj,nj->nk", XB, Y1)
    maha += np.einsum("nj,kjl,nl->nk", Y1, M, Y1)
    np.maximum(maha, 0.0, out=maha)  # rounding of the expansion
    return -0.5 * (D * LOG_2PI + logdet[None, :] + maha)
