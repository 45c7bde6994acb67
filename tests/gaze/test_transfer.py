"""Observation statistics of the gaze settings and the NAO-range randomisation (gaze.transfer)."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.data.avdiar_synth import make_synthetic
from hri_workbench.gaze import transfer
from hri_workbench.gaze.config import PeopleConfig
from hri_workbench.gaze.env import SimulatedGazeEnv
from hri_workbench.gaze.recorded import RecordedGazeEnv


def test_observation_stats_of_the_simulator_and_the_recorded_sequences(tmp_path):
    root = make_synthetic(tmp_path, n_train=2, n_test=1, seconds=4.2, seed=0)
    sim = transfer.observation_stats(SimulatedGazeEnv(8, seed=0), 40, seed=0)
    rec = transfer.observation_stats(RecordedGazeEnv(8, root=root, seed=0), 40, seed=0)
    for s in (sim, rec):
        assert s["steps"] == 320
        assert 0.0 <= s["face_in_view"] <= 1.0 and s["faces"] >= s["face_in_view"]
        assert len(s["face_v"]) == 3 and np.all(np.diff(s["face_v"]) >= 0)
        assert np.all(np.abs(s["face_v_values"]) <= 1.0 + 0.5)
    assert rec["faces"] > 0  # the recorded people are always there to be found
    table = transfer.compare_settings({"simulated": sim, "recorded": rec})
    assert list(table.index) == ["simulated", "recorded"]


def test_head_band_keeps_people_in_the_band_and_reach_v_the_head():
    people = PeopleConfig(head_band=(0.1, 0.4))
    env = SimulatedGazeEnv(16, people=people, seed=0, reach_v=(-0.3, 0.4))
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(200):
        active = env.active
        v = env.head[..., 1][active]
        assert ((v >= 0.1 - 1e-12) & (v <= 0.4 + 1e-12)).all()
        assert ((env.theta[:, 1] >= -0.3) & (env.theta[:, 1] <= 0.4)).all()
        env.step(rng.integers(0, 5, 16))


def test_defaults_leave_the_simulator_unchanged():
    a, b = SimulatedGazeEnv(4, seed=1), SimulatedGazeEnv(4, seed=1, people=PeopleConfig())
    rng = np.random.default_rng(0)
    for _ in range(50):
        act = rng.integers(0, 5, 4)
        oa, ra, *_ = a.step(act)
        ob, rb, *_ = b.step(act)
        np.testing.assert_array_equal(ra, rb)
        np.testing.assert_array_equal(oa["visual"], ob["visual"])


def test_bad_band_and_reach_are_refused():
    with pytest.raises(ValueError, match="head_band"):
        PeopleConfig(head_band=(0.5, 0.1))
    with pytest.raises(ValueError, match="reach_v"):
        SimulatedGazeEnv(1, reach_v=(0.5, -0.5))


def test_nao_range_follows_the_measured_face_band():
    settings = transfer.nao_range({"face_v": [0.15, 0.25, 0.35]})
    assert settings["head_band"] == pytest.approx((0.05, 0.45))
    assert settings["reach_v"] == transfer.NAO_REACH_V
    assert transfer.nao_range()["head_band"] == (0.0, 0.5)


def test_episodes_needed_is_the_normal_approximation():
    rng = np.random.default_rng(0)
    d = rng.normal(0.0, 0.4, 2000)
    n, sd = transfer.episodes_needed(d, gap=0.05)
    assert sd == pytest.approx(0.4, rel=0.05)
    assert n == pytest.approx((2.486 * sd / 0.05) ** 2, rel=0.02)
