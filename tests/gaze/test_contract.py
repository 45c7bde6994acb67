"""The contract every gaze environment keeps (hri_workbench.gaze.contract)."""

from __future__ import annotations

import pytest
from gymnasium import spaces

from hri_workbench.gaze.config import PerceptionConfig
from hri_workbench.gaze.contract import OBS_KEYS, SPEAKER_ALPHA, gaze_spaces, speaker_weight
from hri_workbench.gaze.env import SimulatedGazeEnv, SingleGazeEnv
from hri_workbench.gaze.nao.env import NaoGazeEnv


def test_the_spaces_are_the_observation_of_section_3_3():
    observation, action = gaze_spaces()
    assert set(observation.spaces) == set(OBS_KEYS)
    assert observation["motor"] == spaces.Box(-1.0, 1.0, shape=(2,), dtype="float32")
    assert observation["visual"].shape == (7, 5, 18) and observation["audio"].shape == (7, 5)
    assert action == spaces.Discrete(5)


def test_every_environment_has_the_contracts_spaces():
    observation, action = gaze_spaces()
    sim = SimulatedGazeEnv(n_envs=3)
    assert (sim.single_observation_space, sim.single_action_space) == (observation, action)
    single = SingleGazeEnv()
    assert (single.observation_space, single.action_space) == (observation, action)
    nao = NaoGazeEnv()
    try:
        assert (nao.observation_space, nao.action_space) == (observation, action)
        vec = nao.as_vector()
        assert vec.single_observation_space == observation
        assert vec.observation_space == SimulatedGazeEnv(n_envs=1).observation_space
    finally:
        nao.close()
    other = PerceptionConfig(grid=(5, 3), audio_grid=(9, 1))
    observation, _ = gaze_spaces(other.grid, other.audio_grid)
    assert SimulatedGazeEnv(perception=other).single_observation_space == observation
    assert observation["visual"].shape == (5, 3, 18) and observation["audio"].shape == (9, 1)


def test_speaker_weight_is_alpha_of_eq_3_1():
    assert speaker_weight("face") == 0.0
    assert speaker_weight("speaker") == SPEAKER_ALPHA == 1.0
    assert speaker_weight("speaker", 2.5) == 2.5
    with pytest.raises(ValueError, match=r"alpha must be a real number in \[0, 0\]"):
        speaker_weight("face", 1.0)
    with pytest.raises(ValueError, match=r"alpha must be a real number in \[0, inf\)"):
        speaker_weight("speaker", -1.0)
    with pytest.raises(ValueError, match="reward must be one of"):
        speaker_weight("faces")
