"""Tukey's biweight on MAD-scaled residuals: the Biweight baseline of chapter 5 (§5.4, ref. [9]).

Belagiannis et al. (2015), thesis ref. [9]: Tukey's biweight ρ_c on residuals scaled by
1.4826 × MAD (:func:`tukey_biweight`, :func:`mad_scale`), c = 4.685, component by component; a
component beyond c is ignored (:func:`biweight_outliers`). :func:`~.deepgum.train_robust` trains
with it.
"""

from __future__ import annotations

import numpy as np
import torch

__all__ = ["BIWEIGHT_C", "MAD_SCALE", "biweight_outliers", "mad_scale", "tukey_biweight"]

#: Tukey's tuning constant (95% efficiency under Gaussian noise), as [9].
BIWEIGHT_C = 4.685
#: 1.4826 × MAD estimates the standard deviation of Gaussian residuals, as [9].
MAD_SCALE = 1.4826


def tukey_biweight(u, c: float = BIWEIGHT_C):
    """Tukey's biweight ρ_c(u) = c²/6 · (1 − (1 − (u/c)²)³) for |u| ≤ c, c²/6 beyond.

    Works on numpy arrays and torch tensors (differentiable). Near 0 it equals u²/2 to second
    order, so it is L2 up to the constant ½; beyond c it is flat (zero gradient: the sample is
    ignored).
    """
    if torch.is_tensor(u):
        inside = (1.0 - (u / c) ** 2).clamp(min=0.0)
    else:
        inside = np.clip(1.0 - (np.asarray(u, dtype=np.float64) / c) ** 2, 0.0, None)
    return (c**2 / 6.0) * (1.0 - inside**3)


def mad_scale(residuals) -> np.ndarray:
    """1.4826 × the median absolute deviation of each component of ``residuals`` (N, D), as [9].

    A component whose MAD is 0 gets scale 1 (no rescaling) rather than a division by zero.
    """
    r = np.asarray(residuals, dtype=np.float64)
    if r.ndim != 2 or len(r) == 0:
        raise ValueError(f"residuals must have shape (N, D) with N > 0, got {r.shape}")
    mad = np.median(np.abs(r - np.median(r, axis=0)), axis=0)
    scale = MAD_SCALE * mad
    return np.where(scale > 0, scale, 1.0)


def biweight_outliers(residuals, scale, c: float = BIWEIGHT_C) -> np.ndarray:
    """Components the biweight ignores, |δ / scale| > c (boolean, the shape of ``residuals``)."""
    r = np.asarray(residuals, dtype=np.float64)
    return np.abs(r / np.asarray(scale, dtype=np.float64)) > c
