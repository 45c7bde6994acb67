"""hri-workbench: the helper package behind the notebooks that reproduce Lathuilière (2018).

The thesis: *Deep Regression Models and Computer Vision Applications for Multiperson Human-Robot
Interaction* (Université Grenoble Alpes, 2018).

Importing the package is cheap: the subpackages (``stats``, ``reports``, ``widgets``,
``notebooks``, and the chapter folders) load on first use, ``hw.stats.compare(...)``.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

# torch's OpenMP threads sleep while they wait instead of spinning, unless the user chose
# otherwise. It is read once, when torch's OpenMP runtime starts, so it is set before anything
# of the package can import torch (the runner's kernels and worker processes inherit it).
# Measured on 2 cores, a small ConvNet's training steps with 2 threads
# (benchmarks/bench_threads.py): idle, 18.1 steps/s with the runtime's default, 17.8 sleeping;
# beside other work (load 5), 2.2 default and 3.7 sleeping, the spinning threads burning twice
# the CPU per step.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from ._lazy import lazy_getattr
from .profiles import Profile, profile, seed_everything

__version__ = "0.1.0"

__all__ = ["Profile", "__version__", "profile", "seed_everything"]

# for dir(): the shared modules and the chapter folders
_SUBMODULES = {
    *("cli", "notebooks", "paths", "profiles", "reports", "stats", "study", "validation"),
    "widgets",
    *("data", "regression", "activity", "gaze", "inverse", "robust", "analysis", "exercises"),
}

if TYPE_CHECKING:  # pragma: no cover
    from . import notebooks, paths, reports, stats, widgets  # noqa: F401


# any subpackage or module loads on first use (chapter folders included)
__getattr__ = lazy_getattr(__name__, {})


def __dir__() -> list[str]:
    return sorted([*__all__, *_SUBMODULES])
