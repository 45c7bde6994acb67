"""Data drawn from a known GLLiM, and Σ_k as a matrix: shared by the GLLiM tests."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture(scope="session")
def sample_gllim():
    """``sample_gllim(rng, *, K, D, L, N, sep=3.0, noise=(0.05, 0.3), ...)`` → (X, y, z, truth)."""

    def sample(rng, *, K, D, L, N, sep=3.0, noise=(0.05, 0.3), weights=None, c=None, gamma=None):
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

    return sample


@pytest.fixture(scope="session")
def dense_sigma():
    """``dense_sigma(model, k)``: Σ_k of a fitted GLLiM as a (D, D) matrix."""

    def dense(model, k):
        s = model.sigma_[k]
        D = model.n_features_in_
        if model.covariance_type == "full":
            return s
        return np.diag(np.broadcast_to(s, (D,)))

    return dense
