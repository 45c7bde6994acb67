"""Run profiles (``ci`` / ``class`` / ``full``) and seeding — DESIGN §3.

Every experiment size in the workbench (steps, epochs, images, runs, grid size) is read from the
active profile, never written in a notebook cell. The profile is chosen by the environment
variable ``HRI_PROFILE`` and defaults to ``class``:

=========  ===============================================  ==================================
profile    purpose                                          budget on 2 CPU cores
=========  ===============================================  ==================================
``ci``     prove that everything runs; tiny sizes           each notebook < 3 min
``class``  results that show the thesis's trends            each notebook < 15 min
``full``   the thesis's own sizes (150 000 DQN steps, ...)  hours; a GPU or a Dask cluster
=========  ===============================================  ==================================

Each chapter keeps its sizes in one place: a frozen dataclass per chapter, with one instance per
profile, registered under a *section* name with :func:`register_sizes`. The profile object then
exposes it as an attribute::

    P = hw.profile()
    P.name             # 'class'
    P.intro.n_test_samples

A section is looked up lazily: ``P.gaze`` imports ``hri_workbench.gaze`` (which registers the
``gaze`` sizes) the first time it is asked for.
"""

from __future__ import annotations

import dataclasses
import importlib
import importlib.util
import os
import random
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "DEFAULT_PROFILE",
    "PROFILE_NAMES",
    "IntroSizes",
    "Profile",
    "configure_torch",
    "n_cores",
    "profile",
    "register_sizes",
    "seed_everything",
]

PROFILE_NAMES: tuple[str, ...] = ("ci", "class", "full")
DEFAULT_PROFILE = "class"

_DESCRIPTIONS = {
    "ci": "prove that everything runs: tiny sizes, each notebook in under 3 minutes on 2 cores",
    "class": "results that show the thesis's trends: each notebook in under 15 minutes on 2 cores",
    "full": "the thesis's own sizes: hours, meant for a GPU or a Dask cluster",
}
# Seconds one notebook may run headlessly before the runner gives up on it. CI holds `ci` to its
# budget (DESIGN §3, with headroom for a slow machine); `class` and `full` run without a deadline:
# on a user's busy laptop a deadline only turns a slow run into a lost one (`--timeout` sets one).
_NOTEBOOK_TIMEOUTS = {"ci": 300, "class": None, "full": None}

_SECTIONS: dict[str, dict[str, Any]] = {}


def register_sizes(section: str, sizes: Mapping[str, Any]) -> None:
    """Register a chapter's experiment sizes, one value per profile.

    Parameters
    ----------
    section : str
        Attribute name under which the sizes appear on a :class:`Profile` (``"gaze"``).
    sizes : mapping
        ``{"ci": ..., "class": ..., "full": ...}``: one instance of the same frozen dataclass
        per profile.

    Raises
    ------
    ValueError
        When a profile is missing or unknown, or the values are not of one dataclass type.
    """
    if not section.isidentifier() or section.startswith("_"):
        raise ValueError(f"section name {section!r} must be a public Python identifier")
    if section in {f.name for f in dataclasses.fields(Profile)}:
        raise ValueError(f"section name {section!r} is taken by a Profile field")
    missing = [p for p in PROFILE_NAMES if p not in sizes]
    unknown = [p for p in sizes if p not in PROFILE_NAMES]
    if missing or unknown:
        raise ValueError(
            f"sizes for section {section!r} must give exactly the profiles {PROFILE_NAMES}; "
            f"missing {missing}, unknown {unknown}"
        )
    types = {type(sizes[p]) for p in PROFILE_NAMES}
    if len(types) != 1 or not dataclasses.is_dataclass(sizes["ci"]):
        raise ValueError(
            f"sizes for section {section!r} must be instances of one dataclass, got "
            f"{sorted(t.__name__ for t in types)}"
        )
    _SECTIONS[section] = {p: sizes[p] for p in PROFILE_NAMES}


@dataclass(frozen=True)
class Profile:
    """The active run profile: its name, its notebook time limit, and the chapters' sizes.

    Chapter sizes are attributes named by section (``P.intro``, ``P.gaze``, ...); see
    :func:`register_sizes`.

    Attributes
    ----------
    name : str
        ``"ci"``, ``"class"`` or ``"full"``.
    description : str
        What the profile is for.
    notebook_timeout : int or None
        Seconds a notebook may run headlessly (:func:`hri_workbench.notebooks.execute`); None: no
        deadline.
    """

    name: str
    description: str
    notebook_timeout: int | None

    def __getattr__(self, section: str) -> Any:
        if section.startswith("_"):
            raise AttributeError(section)
        if section not in _SECTIONS:
            module = f"hri_workbench.{section}"  # its package registers the section
            try:
                found = importlib.util.find_spec(module) is not None
            except ModuleNotFoundError:
                found = False
            if found:
                importlib.import_module(module)
        if section not in _SECTIONS:
            raise AttributeError(
                f"profile {self.name!r} has no section {section!r}; "
                f"registered sections: {sorted(_SECTIONS)}"
            )
        return _SECTIONS[section][self.name]

    def sections(self) -> dict[str, Any]:
        """Every registered section's sizes in this profile, by section name."""
        return {s: v[self.name] for s, v in sorted(_SECTIONS.items())}

    def to_dict(self) -> dict[str, Any]:
        """The profile as plain data (for reports): name, timeout and every section's sizes."""
        return {
            "name": self.name,
            "description": self.description,
            "notebook_timeout": self.notebook_timeout,
            "sections": {s: dataclasses.asdict(v) for s, v in self.sections().items()},
        }


def profile(name: str | None = None) -> Profile:
    """Return a run profile: ``name`` if given, else ``$HRI_PROFILE``, else ``class``.

    Raises
    ------
    ValueError
        When the name (or ``HRI_PROFILE``) is not one of ``ci``, ``class``, ``full``.
    """
    source = "argument name"
    if name is None:
        name = os.environ.get("HRI_PROFILE", "").strip() or DEFAULT_PROFILE
        source = "environment variable HRI_PROFILE"
    if name not in PROFILE_NAMES:
        raise ValueError(
            f"{source} is {name!r}, which is not a profile; "
            f"choose one of {', '.join(PROFILE_NAMES)}"
        )
    return Profile(
        name=name, description=_DESCRIPTIONS[name], notebook_timeout=_NOTEBOOK_TIMEOUTS[name]
    )


def n_cores() -> int:
    """CPU cores this process may use (``HRI_NUM_THREADS`` overrides; 2 on our machines)."""
    override = os.environ.get("HRI_NUM_THREADS", "").strip()
    if override:
        if not override.isdigit() or int(override) < 1:
            raise ValueError(f"HRI_NUM_THREADS must be a positive integer, got {override!r}")
        return int(override)
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # macOS and Windows have no affinity call
        return os.cpu_count() or 1


def configure_torch() -> int:
    """Make torch use every core this process may use; returns the thread count.

    torch defaults to the number of *physical* cores, which on a 2-vCPU virtual machine is often 1.
    Does nothing (returns 0) when torch is not installed.
    """
    try:
        import torch  # local: `import hri_workbench` must not load torch (it loads profiles)
    except ImportError:
        return 0
    threads = n_cores()
    torch.set_num_threads(threads)
    return threads


def seed_everything(seed: int) -> np.random.Generator:
    """Seed Python's ``random``, numpy's global generator and torch; return a fresh numpy Generator.

    Also calls :func:`configure_torch`, so that torch uses the machine's cores. A fixed seed and
    profile give the same tables on the same machine (DESIGN §3); torch's CPU kernels are
    deterministic for the operations the workbench uses.

    Parameters
    ----------
    seed : int
        In ``[0, 2**32)``.

    Returns
    -------
    numpy.random.Generator
        ``np.random.default_rng(seed)``: pass it on rather than using the global state.
    """
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise TypeError(f"seed must be an integer, got {type(seed).__name__} {seed!r}")
    seed = int(seed)
    if not 0 <= seed < 2**32:
        raise ValueError(f"seed must be in [0, 2**32), got {seed}")
    random.seed(seed)
    np.random.seed(seed)  # noqa: NPY002 — libraries that use the legacy global state
    try:
        import torch  # local, as in configure_torch
    except ImportError:
        pass
    else:
        torch.manual_seed(seed)
        configure_torch()
    return np.random.default_rng(seed)


@dataclass(frozen=True)
class IntroSizes:
    """Sizes of ``01_introduction`` (the §6.4 primer).

    Attributes
    ----------
    n_test_samples : int
        Paired per-sample errors per configuration in the toy comparison.
    coverage_trials : int
        Samples drawn to check the coverage of the 95% median interval.
    coverage_sample_size : int
        Size of each of those samples.
    """

    n_test_samples: int
    coverage_trials: int
    coverage_sample_size: int


register_sizes(
    "intro",
    {
        "ci": IntroSizes(n_test_samples=200, coverage_trials=500, coverage_sample_size=100),
        "class": IntroSizes(n_test_samples=500, coverage_trials=2000, coverage_sample_size=100),
        "full": IntroSizes(n_test_samples=1000, coverage_trials=20000, coverage_sample_size=100),
    },
)
