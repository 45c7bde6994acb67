"""The M-network step of Algorithm 1 (eq. 4.9) as a weighted L2 regression.

Write t_nk = A_k y_n + b_k (fixed during the step), w_n = Σ_k μ_nk λ_k and
t̄_n = Σ_k μ_nk λ_k t_nk / w_n. Expanding the squares,

    Σ_k μ_nk λ_k ‖t_nk − φ_n‖² = w_n ‖φ_n‖² − 2 φ_nᵀ Σ_k μ_nk λ_k t_nk + Σ_k μ_nk λ_k ‖t_nk‖²
                               = w_n ‖φ_n − t̄_n‖² + (Σ_k μ_nk λ_k ‖t_nk‖² − w_n ‖t̄_n‖²),

and the bracket does not depend on w. So eq. 4.9 is, up to a constant, the per-sample weighted
L2 loss of regressing φ(i_n) onto the fixed targets t̄_n with weights w_n — exactly what
:func:`~..training.fit` minimises with ``sample_weights`` (:func:`network_targets` computes
(t̄, w); :func:`inverse_regression_loss` is eq. 4.9 itself, for checking). The weights are
divided by their mean, which rescales the loss by a constant (the gradient step of SGD changes
scale with it; Adam's steps are invariant to it). With a diagonal Σ_k = diag(λ_kd)⁻¹ (§4.3's
assumption, eq. 4.8) the same algebra holds coordinate by coordinate: w_nd = Σ_k μ_nk λ_kd and
t̄_nd = Σ_k μ_nk λ_kd t_nkd / w_nd, i.e. per-component weights (N, D).
"""

from __future__ import annotations

import numpy as np
import torch

from ..gllim import GLLiM

__all__ = ["inverse_regression_loss", "network_targets", "precisions"]


def precisions(gllim: GLLiM) -> np.ndarray:
    """λ_k = 1 / σ_k²: (K,) for "iso", (K, D) for "diag"."""
    if gllim.covariance_type not in ("iso", "diag"):
        raise ValueError("the M-network step needs an 'iso' or 'diag' GLLiM covariance")
    return 1.0 / np.asarray(gllim.sigma_, dtype=np.float64)


def network_targets(y, posteriors, A, b, precision) -> tuple[np.ndarray, np.ndarray]:
    """The targets t̄_n and weights w_n that turn eq. 4.9 into a weighted L2 loss.

    t_nk = A_k y_n + b_k, w_n = Σ_k μ_nk λ_k, t̄_n = Σ_k μ_nk λ_k t_nk / w_n, so that
    Σ_k μ_nk λ_k ‖t_nk − φ_n‖² = w_n ‖φ_n − t̄_n‖² + a term without φ (module docstring).

    Parameters
    ----------
    y : array (N, L)
        Targets (the GLLiM's inputs, here standardised).
    posteriors : array (N, K)
        μ_nk.
    A : array (K, D, L)
    b : array (K, D)
    precision : array (K,) or (K, D)
        λ_k (isotropic Σ_k, eq. 4.9) or per-coordinate λ_kd (diagonal Σ_k, eq. 4.8).

    Returns
    -------
    targets : ndarray (N, D)
        t̄_n (0 where the weight is 0).
    weights : ndarray (N,) for isotropic precisions, (N, D) for diagonal ones
        w_n (or w_nd).
    """
    y = np.asarray(y, dtype=np.float64)
    mu = np.asarray(posteriors, dtype=np.float64)
    A = np.asarray(A, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    lam = np.asarray(precision, dtype=np.float64)
    t = np.einsum("kdl,nl->nkd", A, y) + b[None]  # t_nk, (N, K, D)
    if lam.ndim == 1:  # isotropic: one weight per sample
        c = mu * lam[None, :]  # μ_nk λ_k, (N, K)
        weights = c.sum(axis=1)
        num = np.einsum("nk,nkd->nd", c, t)
        den = weights[:, None]
    else:  # diagonal: one weight per sample and coordinate
        c = mu[:, :, None] * lam[None]  # μ_nk λ_kd, (N, K, D)
        weights = c.sum(axis=1)
        num = (c * t).sum(axis=1)
        den = weights
    targets = np.divide(num, den, out=np.zeros_like(num), where=den > 0)
    return targets, weights


def inverse_regression_loss(phi: torch.Tensor, y, posteriors, A, b, precision) -> torch.Tensor:
    """Eq. 4.9, L(w) = Σ_n Σ_k μ_nk λ_k ‖A_k y_n + b_k − φ_n‖², differentiable in φ (N, D).

    Eq. 4.8's Mahalanobis form with per-coordinate λ_kd for a diagonal Σ_k. The training uses
    the equivalent weighted L2 of :func:`network_targets`; this direct form is there to check
    the equivalence.
    """
    dt = phi.dtype
    y, mu, A, b, lam = (
        torch.as_tensor(np.asarray(a), dtype=dt) for a in (y, posteriors, A, b, precision)
    )
    t = torch.einsum("kdl,nl->nkd", A, y) + b[None]
    sq = (t - phi[:, None, :]) ** 2  # (N, K, D)
    if lam.ndim == 1:
        return (mu * lam[None] * sq.sum(dim=2)).sum()
    return (mu[:, :, None] * lam[None] * sq).sum()
