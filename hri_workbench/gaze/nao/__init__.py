"""Chapter 3, part 2: the NAO robot in a PyBullet scene, shown in meshcat (§3.6.2).

:mod:`.robot` (NAO as a URDF of primitive shapes, its head camera and microphones),
:mod:`.people` (articulated people moving by Algorithm 3 on the floor), :mod:`.env`
(``NaoGazeEnv``: perception and the gaze task with part 1's spaces) and :mod:`.viewer` (the
meshcat mirror and its HTML export). Submodules load on first use.
"""

from __future__ import annotations

import importlib
import importlib.util

_EXPORTS = {
    "NaoGazeEnv": "env",
    "NaoVectorEnv": "env",
    "NaoRobot": "robot",
    "Crowd": "people",
    "Viewer": "viewer",
}


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    if not name.startswith("_") and importlib.util.find_spec(f"{__name__}.{name}") is not None:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
