"""DeepInverseRegressor's input checks."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.regression.deep_ir import DeepInverseRegressor


def test_input_errors(heads, tiny_config, tiny_backbone):
    X, y, Xv, _ = heads
    reg = DeepInverseRegressor(tiny_backbone, tiny_config())
    with pytest.raises(RuntimeError, match="not fitted"):
        reg.predict(X)
    with pytest.raises(ValueError, match="uint8 images"):
        reg.fit(X.astype(np.float32), y)
    with pytest.raises(ValueError, match=r"y must have shape \(56, L\)"):
        reg.fit(X, y[:10])
    with pytest.raises(ValueError, match="n_components=60 is larger than the number"):
        DeepInverseRegressor(tiny_backbone, tiny_config(n_components=60)).fit(X, y)
    with pytest.raises(ValueError, match="both X_val and y_val"):
        reg.fit(X, y, Xv)
    with pytest.raises(ValueError, match="at least proj_dim = 16 training images"):
        reg.fit(X[:8], y[:8])
