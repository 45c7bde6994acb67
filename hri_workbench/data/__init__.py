"""Synthetic data generators (pybullet renderers, scene simulators) and real-data loaders.

Submodules load on first use: ``hw.data.faces`` (rendered heads of §4.5), ``hw.data.cache``.
"""

from __future__ import annotations

import importlib
import importlib.util


def __getattr__(name: str):
    if not name.startswith("_") and importlib.util.find_spec(f"{__name__}.{name}") is not None:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
