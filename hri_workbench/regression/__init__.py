"""Models of chapters 4–6: backbones, the training loop, metrics, vanilla deep regression.

Submodules load on first use: ``hw.regression.backbones``, ``hw.regression.training``,
``hw.regression.metrics``, ``hw.regression.vanilla``, ``hw.regression.pretraining``.
"""

from __future__ import annotations

from .._lazy import lazy_getattr
from . import sizes as sizes  # registers hw.profile().regression

# public names of DESIGN §5, importable from the package itself: hw.regression.GLLiM
_EXPORTS = {
    "GLLiM": "gllim",
    "GaussianUniformMixture": "gum",
    "DeepInverseRegressor": "deep_ir",
    "DeepRegressor": "vanilla",
}


__getattr__ = lazy_getattr(__name__, _EXPORTS)
