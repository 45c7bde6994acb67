"""hri-workbench: the helper package behind the notebooks that reproduce Lathuilière (2018),
*Deep Regression Models and Computer Vision Applications for Multiperson Human-Robot Interaction*.

Importing the package is cheap: the subpackages (``stats``, ``reports``, ``widgets``,
``notebooks``, and the chapter folders) load on first use, ``hw.stats.compare(...)``.
"""

from __future__ import annotations

import importlib
import importlib.util
from typing import TYPE_CHECKING

from .profiles import Profile, profile, seed_everything

__version__ = "0.1.0"

__all__ = ["Profile", "__version__", "profile", "seed_everything"]

_SUBMODULES = {"cli", "notebooks", "paths", "profiles", "reports", "stats", "widgets"}  # for dir()

if TYPE_CHECKING:  # pragma: no cover
    from . import notebooks, paths, reports, stats, widgets  # noqa: F401


def __getattr__(name: str):
    # Any subpackage or module loads on first use (chapter folders included).
    if not name.startswith("_") and importlib.util.find_spec(f"{__name__}.{name}") is not None:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'hri_workbench' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*__all__, *_SUBMODULES])
