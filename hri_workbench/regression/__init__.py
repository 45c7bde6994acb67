"""Models of chapters 4–6: backbones, the training loop, metrics, vanilla deep regression.

Submodules load on first use: ``hw.regression.backbones``, ``hw.regression.training``,
``hw.regression.metrics``, ``hw.regression.vanilla``, ``hw.regression.pretraining``.
"""

from __future__ import annotations

import importlib
import importlib.util

from . import sizes as sizes  # registers hw.profile().regression

# public names of DESIGN §5, importable from the package itself: hw.regression.GLLiM
_EXPORTS = {
    "GLLiM": "gllim",
    "GaussianUniformMixture": "gum",
    "DeepInverseRegressor": "deep_ir",
    "DeepRegressor": "vanilla",
}


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    if not name.startswith("_") and importlib.util.find_spec(f"{__name__}.{name}") is not None:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
