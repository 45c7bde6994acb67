"""Toy paired errors for teaching §6.4 (``01_introduction``): no model, only the statistics.

A test set has samples of varying difficulty; every configuration is evaluated on the same
samples, so its errors share that difficulty (this is what makes the samples *paired*):

    e_{c,n} = s_c · d_n · u_{c,n},    d_n ~ LogNormal(0, σ_d),   u_{c,n} ~ LogNormal(0, σ_u),

with s_c the configuration's scale. Errors are positive and right-skewed, like the absolute
errors of a regressor, and the median of e_{c,·} is s_c (the median of a product of independent
log-normals centred at 0 is 1).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

__all__ = ["paired_errors"]


def paired_errors(
    scales: Mapping[str, float],
    n_samples: int,
    *,
    difficulty_spread: float = 0.6,
    noise_spread: float = 0.25,
    seed: int = 0,
) -> dict[str, np.ndarray]:
    """Draw paired per-sample errors for configurations with the given median scales.

    Parameters
    ----------
    scales : mapping
        Configuration name → s_c > 0, the true median error.
    n_samples : int
        Test samples (the same for all configurations).
    difficulty_spread : float
        σ_d, how much the samples' difficulty varies (shared by all configurations).
    noise_spread : float
        σ_u, each configuration's own variation on a sample.
    seed : int

    Returns
    -------
    dict
        Configuration name → errors, shape (n_samples,).
    """
    if n_samples < 2:
        raise ValueError(f"n_samples must be at least 2, got {n_samples}")
    bad = {k: v for k, v in scales.items() if not v > 0}
    if bad:
        raise ValueError(f"scales must be positive; got {bad}")
    if difficulty_spread < 0 or noise_spread < 0:
        raise ValueError("difficulty_spread and noise_spread must be non-negative")
    rng = np.random.default_rng(seed)
    difficulty = rng.lognormal(0.0, difficulty_spread, size=n_samples)
    return {
        name: float(scale) * difficulty * rng.lognormal(0.0, noise_spread, size=n_samples)
        for name, scale in scales.items()
    }
