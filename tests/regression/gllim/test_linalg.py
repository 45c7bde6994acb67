"""Singular covariances get extra regularisation, with a warning (DESIGN §8)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from hri_workbench.regression.gllim import GLLiM, GLLiMWarning


def test_singular_covariances_are_regularised(sample_gllim):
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
