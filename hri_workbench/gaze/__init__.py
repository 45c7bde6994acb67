"""Chapter 3: audio-visual gaze control by deep reinforcement learning.

``hw.gaze.SimulatedGazeEnv`` (the Appendix A.1 environment, :mod:`.env`, with its settings in
:mod:`.config` and the contract every gaze environment keeps in :mod:`.contract`), the DQN
networks (:mod:`.networks`, §3.4) and their training (:mod:`.dqn`, §3.3, with
:mod:`.windows`, :mod:`.replay` and :mod:`.greedy`), the handcrafted policies of Table 3.5
(:mod:`.policies`), one evaluation protocol for all policies (:mod:`.evaluation`), the geometry
derived from NAO (:mod:`.geometry`), the notebook's experiments (:mod:`.experiments`, :mod:`.runs`),
the thesis's numbers and claims (:mod:`.thesis`) and figures (:mod:`.plots`); part 2's NAO
scene in :mod:`.nao`; ``hw.gaze.RecordedGazeEnv``, the recorded sequences of §3.6.1
(:mod:`.recorded`, on :mod:`hri_workbench.data.avdiar`); every one of them as a
Stable-Baselines3 ``VecEnv`` (:mod:`.sb3`). Submodules load on first use.
"""

from __future__ import annotations

from .._lazy import lazy_getattr
from . import sizes as sizes  # registers hw.profile().gaze

_EXPORTS = {
    "SimulatedGazeEnv": "env",
    "SingleGazeEnv": "env",
    "RecordedGazeEnv": "recorded",
    "SingleRecordedGazeEnv": "recorded",
    "PeopleConfig": "config",
    "PerceptionConfig": "config",
    "gaze_spaces": "contract",
    "DQNConfig": "dqn",
    "Agent": "dqn",
    "train_dqn": "dqn",
    "make_network": "networks",
    "HANDCRAFTED": "policies",
    "Evaluation": "evaluation",
    "evaluate": "evaluation",
    "evaluate_policy": "policies",
    "Runs": "runs",
    "SB3GazeVecEnv": "sb3",
}

_SUBMODULES = (
    "avdiar_column",
    "experiments",
    "config",
    "contract",
    "dqn",
    "env",
    "evaluation",
    "geometry",
    "greedy",
    "motion",
    "nao",
    "networks",
    "plots",
    "policies",
    "poses",
    "recorded",
    "replay",
    "runs",
    "sb3",
    "thesis",
    "windows",
)

__getattr__ = lazy_getattr(__name__, _EXPORTS)


def __dir__() -> list[str]:
    return sorted([*_EXPORTS, *_SUBMODULES])
