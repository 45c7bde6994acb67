"""The simulator's settings as data (hri_workbench.gaze.config)."""

from __future__ import annotations

import dataclasses

import pytest

from hri_workbench.gaze import geometry as geo
from hri_workbench.gaze.config import PeopleConfig, PerceptionConfig
from hri_workbench.gaze.env import SimulatedGazeEnv


def test_defaults_are_the_thesis_values_and_ours():
    people, sense = PeopleConfig(), PerceptionConfig()
    assert people.max_persons == 3 and people.xi == geo.XI == 1.4  # Algorithm 3, §3.6.3
    assert sense.grid == sense.audio_grid == (7, 5) and sense.landmarks == "body"  # §3.6.3
    assert (people.dt, people.tau, people.pose_candidates) == (0.05, 0.75, 10)  # ours


def test_configs_are_frozen_and_replace_checks_again():
    people = PeopleConfig()
    with pytest.raises(dataclasses.FrozenInstanceError):
        people.tau = 0.5
    assert dataclasses.replace(people, tau=0.5).tau == 0.5
    with pytest.raises(ValueError, match=r"tau must be a real number in \(0, inf\)"):
        dataclasses.replace(people, tau=0.0)


@pytest.mark.parametrize(
    ("cls", "field", "value"),
    [
        (PeopleConfig, "max_persons", 0),
        (PeopleConfig, "xi", 0.9),
        (PeopleConfig, "dt", 0.0),
        (PeopleConfig, "speech_start", 1.5),
        (PeopleConfig, "size_range", (1.0,)),
        (PeopleConfig, "pose_candidates", 2.5),
        (PerceptionConfig, "landmarks", "hands"),
        (PerceptionConfig, "grid", (7, 0)),
        (PerceptionConfig, "face_miss", 1.5),
        (PerceptionConfig, "false_speech", -0.1),
    ],
)
def test_bad_settings_are_named(cls, field, value):
    with pytest.raises(ValueError, match=field):
        cls(**{field: value})


def test_pairs_are_stored_as_tuples():
    assert PerceptionConfig(grid=[5, 3]).grid == (5, 3)
    assert PeopleConfig(size_range=[0.4, 0.8]).size_range == (0.4, 0.8)


def test_the_environment_uses_its_settings():
    env = SimulatedGazeEnv(
        n_envs=2,
        people=PeopleConfig(max_persons=1),
        perception=PerceptionConfig(grid=(5, 3), audio_grid=(9, 2)),
        seed=0,
    )
    obs, _ = env.reset(seed=0)
    assert obs["visual"].shape == (2, 5, 3, geo.J) and obs["audio"].shape == (2, 9, 2)
    assert env.active.sum(axis=1).tolist() == [1, 1]
