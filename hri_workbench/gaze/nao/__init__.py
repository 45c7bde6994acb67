"""Chapter 3, part 2: the NAO robot in a PyBullet scene, shown in meshcat (§3.6.2).

:mod:`.robot` (NAO as a URDF of primitive shapes, its head camera and microphones),
:mod:`.people` (articulated people moving by Algorithm 3 on the floor), :mod:`.env`
(``NaoGazeEnv``: perception and the gaze task with part 1's spaces) and :mod:`.viewer` (the
meshcat mirror of :mod:`.scene_frames`, with its server :mod:`.meshcat_server`, animations
:mod:`.recording`, HTML export :mod:`.html_export` and a demonstration scene :mod:`.demo`).
Submodules load on first use.
"""

from __future__ import annotations

from ..._lazy import lazy_getattr

_EXPORTS = {
    "NaoGazeEnv": "env",
    "NaoVectorEnv": "env",
    "NaoRobot": "robot",
    "Crowd": "people",
    "CrowdConfig": "people",
    "Viewer": "viewer",
}


__getattr__ = lazy_getattr(__name__, _EXPORTS)
