"""GLLiM's two parametrisations: the inverse θ (eq. 4.1) that EM estimates, the forward θ* (4.3).

Forward parameters (after eq. 4.3; D×D matrices are never formed for "diag"/"iso" Σ)::

    c*_k = A_k c_k + b_k,   Γ*_k = Σ_k + A_k Γ_k A_kᵀ,   π*_k = π_k,
    Σ*_k = (Γ_k⁻¹ + A_kᵀ Σ_k⁻¹ A_k)⁻¹,   A*_k = Σ*_k A_kᵀ Σ_k⁻¹,
    b*_k = Σ*_k (Γ_k⁻¹ c_k − A_kᵀ Σ_k⁻¹ b_k).

N(x; c*_k, Γ*_k), needed by the gate ν*_k of eq. 4.3, is evaluated with the Woodbury identity
Γ*_k⁻¹ = Σ_k⁻¹ − Σ_k⁻¹ A_k Σ*_k A_kᵀ Σ_k⁻¹ and the matrix determinant lemma
log|Γ*_k| = log|Σ_k| + log|Γ_k| + log|Σ*_k⁻¹| (Γ*_k is Σ_k plus a rank-L term).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy import linalg
from scipy.special import logsumexp

from .linalg import LOG_2PI, cholesky, whiten

__all__ = ["ForwardParams", "InverseParams", "forward_params"]


@dataclasses.dataclass(frozen=True, eq=False)
class InverseParams:
    """The inverse parameters θ = {π_k, c_k, Γ_k, A_k, b_k, Σ_k} of eq. 4.1, as EM leaves them.

    Attributes
    ----------
    weights : ndarray of shape (K,)
        π_k.
    means : ndarray of shape (K, L)
        c_k.
    covariances : ndarray of shape (K, L, L)
        Γ_k, regularisation included.
    A : ndarray of shape (K, D, L)
        A_k.
    b : ndarray of shape (K, D)
        b_k.
    sigma : ndarray of shape (K,), (K, D) or (K, D, D)
        Σ_k for "iso", "diag" or "full".
    covariance_type : str
        "iso", "diag" or "full".
    gamma_chol : ndarray of shape (K, L, L)
        Lower Cholesky factors of Γ_k.
    sigma_sqrt : ndarray
        Standard deviations (K,) or (K, D) of Σ_k, or its lower Cholesky factors (K, D, D).
    """

    weights: np.ndarray
    means: np.ndarray
    covariances: np.ndarray
    A: np.ndarray
    b: np.ndarray
    sigma: np.ndarray
    covariance_type: str
    gamma_chol: np.ndarray = dataclasses.field(repr=False)
    sigma_sqrt: np.ndarray = dataclasses.field(repr=False)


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
        """K, the number of components."""
        return len(self.pi)

    def log_gaussian(self, X: np.ndarray) -> np.ndarray:
        """Log-densities log N(x_n; c*_k, Γ*_k), (N, K), by Woodbury and the determinant lemma.

        With z = Σ_k^{-1/2}(x − c*_k) and W = Σ_k^{-1/2} A_k, the Mahalanobis term is
        (x − c*_k)ᵀ Γ*_k⁻¹ (x − c*_k) = ‖z‖² − ‖P⁻¹ᐟ² Wᵀz‖², P = Γ_k⁻¹ + WᵀW = Σ*_k⁻¹.
        Cost O(N D L) per component for "diag"/"iso" (O(N D²) for "full").
        """
        X = np.asarray(X, dtype=np.float64)
        out = np.empty((X.shape[0], self.n_components))
        D = X.shape[1]
        for k in range(self.n_components):
            z = whiten(self.sigma_sqrt[k], self.covariance_type, (X - self.c[k]).T)  # (D, N)
            u = self.white_A[k].T @ z  # (L, N)
            v = linalg.solve_triangular(self.precision_chol[k], u, lower=True, check_finite=False)
            maha = np.einsum("ij,ij->j", z, z) - np.einsum("ij,ij->j", v, v)
            maha = np.maximum(maha, 0.0)  # Γ*_k is positive definite; clip rounding
            out[:, k] = -0.5 * (D * LOG_2PI + self.log_det_Gamma[k] + maha)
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


def forward_params(theta: InverseParams) -> ForwardParams:
    """θ* from θ (the formulas after eq. 4.3), without D×D matrices for "diag"/"iso"."""
    K, D, L = theta.A.shape
    ct = theta.covariance_type
    white_A = np.empty((K, D, L))
    prec_chol = np.empty((K, L, L))
    Sigma_star = np.empty((K, L, L))
    A_star = np.empty((K, L, D))
    b_star = np.empty((K, L))
    logdet = np.empty(K)
    c_star = np.einsum("kdl,kl->kd", theta.A, theta.means) + theta.b
    eye = np.eye(L)
    for k in range(K):
        W = whiten(theta.sigma_sqrt[k], ct, theta.A[k])  # Σ_k^{-1/2} A_k
        white_A[k] = W
        SiA = whiten(theta.sigma_sqrt[k], ct, W, transpose=True)  # Σ_k⁻¹ A_k
        gamma_inv = linalg.cho_solve((theta.gamma_chol[k], True), eye, check_finite=False)
        P = gamma_inv + W.T @ W  # Σ*_k⁻¹ = Γ_k⁻¹ + A_kᵀ Σ_k⁻¹ A_k
        prec_chol[k], _ = cholesky(P, 0.0, f"Σ*⁻¹ of component {k}")
        Sigma_star[k] = linalg.cho_solve((prec_chol[k], True), eye, check_finite=False)
        A_star[k] = Sigma_star[k] @ SiA.T
        b_star[k] = Sigma_star[k] @ (gamma_inv @ theta.means[k] - SiA.T @ theta.b[k])
        logdet_gamma = 2.0 * np.sum(np.log(np.diag(theta.gamma_chol[k])))
        logdet_precision = 2.0 * np.sum(np.log(np.diag(prec_chol[k])))
        logdet[k] = _log_det_sigma(theta, k) + logdet_gamma + logdet_precision
    return ForwardParams(
        pi=theta.weights.copy(),
        c=c_star,
        A=A_star,
        b=b_star,
        Sigma=Sigma_star,
        log_det_Gamma=logdet,
        covariance_type=ct,
        sigma_sqrt=theta.sigma_sqrt,
        white_A=white_A,
        precision_chol=prec_chol,
        inverse_A=theta.A,
        inverse_Gamma=theta.covariances,
    )


def _log_det_sigma(theta: InverseParams, k: int):
    """log|Σ_k| from its Cholesky factor ("full"), its diagonal ("diag") or its variance."""
    if theta.covariance_type == "full":
        return 2.0 * np.sum(np.log(np.diag(theta.sigma_sqrt[k])))
    if theta.covariance_type == "diag":
        return np.sum(np.log(theta.sigma[k]))
    return theta.A.shape[1] * np.log(theta.sigma[k])
