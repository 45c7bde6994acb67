"""Chapter 3: audio-visual gaze control by deep reinforcement learning.

``hw.gaze.SimulatedGazeEnv`` (the Appendix A.1 environment, :mod:`.env`), the DQN networks
(:mod:`.networks`, §3.4) and their training (:mod:`.dqn`, §3.3), the handcrafted policies of
Table 3.5 (:mod:`.policies`), the geometry derived from NAO (:mod:`.geometry`) and the
notebook's experiments (:mod:`.chapter3`). Submodules load on first use.
"""

from __future__ import annotations

from .._lazy import lazy_getattr
from . import sizes as sizes  # registers hw.profile().gaze

_EXPORTS = {
    "SimulatedGazeEnv": "env",
    "SingleGazeEnv": "env",
    "DQNConfig": "dqn",
    "Agent": "dqn",
    "train_dqn": "dqn",
    "make_network": "networks",
    "HANDCRAFTED": "policies",
    "evaluate_policy": "policies",
}


__getattr__ = lazy_getattr(__name__, _EXPORTS)


def __dir__() -> list[str]:
    return sorted([*_EXPORTS, "chapter3", "dqn", "env", "geometry", "networks", "policies"])
