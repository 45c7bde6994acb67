"""The chapter-3 experiment wiring (hri_workbench.gaze.chapter3)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import hri_workbench as hw
from hri_workbench.gaze import chapter3 as c3


def test_episode_rewards_are_per_episode_means_environment_by_environment():
    # 2 environments, 2 episodes of 3 steps
    rewards = np.array([[1, 0], [1, 0], [1, 0], [0, 3], [0, 3], [0, 0]], dtype=float)
    np.testing.assert_allclose(c3.episode_rewards(rewards, 3), [1, 0, 0, 2])
    with pytest.raises(ValueError, match="not whole episodes of 4"):
        c3.episode_rewards(rewards, 4)


def test_sizes_refuse_evaluations_that_cut_an_episode():
    sizes = hw.profile("ci").gaze
    with pytest.raises(ValueError, match="multiple of episode_steps"):
        dataclasses.replace(sizes, eval_steps=150)


def test_sizes_grow_from_ci_to_full():
    ci, cls, full = (hw.profile(p).gaze for p in ("ci", "class", "full"))
    assert ci.train_steps < cls.train_steps < full.train_steps == 150_000
    assert full.runs == full.study_runs == 5  # the thesis's 5 runs per row
    assert set(full.windows) == {1, 2, 3, 5, 10, 20, 128}  # Table 3.1's rows


def test_run_grid_reuses_runs_and_trains_the_rest(monkeypatch):
    calls = []

    def fake_train_run(seed, sizes, **row):
        calls.append((row.get("gamma"), seed))
        info = {**row, "run": seed, "seconds": 1.0}
        return c3.Run(None, 0.1 * seed, 0.2 * seed, np.zeros(2), info)

    monkeypatch.setattr(c3, "train_run", fake_train_run)
    sizes = dataclasses.replace(hw.profile("ci").gaze, study_runs=2)
    default_key = tuple(sorted({"net": "LFNet", "reward": "face"}.items()))
    reused = c3.Run(None, 9.0, 9.0, np.zeros(2), {"seconds": 5.0})
    table, out = c3.run_study(
        "gamma", (0.5, 0.9), sizes, reuse={default_key: [reused]}, progress=False
    )
    # γ = 0.9 is the default: its first run is reused, its second trained; γ = 0.5 trained twice
    assert calls == [(0.5, 0), (0.5, 1), (None, 1)]
    assert out[default_key][0] is reused
    assert table["gamma"].tolist() == [0.5, 0.5, 0.9, 0.9]
    assert table["final"].tolist() == [0.0, 0.1, 9.0, 0.1]
    with pytest.raises(ValueError, match="param must be"):
        c3.run_study("lr", (1e-3,), sizes)


def test_make_env_uses_the_profiles_episode_length():
    sizes = dataclasses.replace(hw.profile("ci").gaze, episode_steps=7, eval_steps=14)
    env = c3.make_env("speaker", 3, seed=0, sizes=sizes)
    assert env.episode_steps == 7 and env.num_envs == 3 and env.alpha > 0


def test_run_transfer_pairs_episodes_and_replays_the_recorded_one():
    sizes = dataclasses.replace(hw.profile("ci").gaze, nao_episodes=2, nao_episode_steps=6)
    table, episodes, rec = c3.run_transfer(
        sizes, {}, rewards=("face",), progress=False, record=("Ban+Body", "face", "median")
    )
    assert len(table) == 5 * 2  # every handcrafted policy on both episodes
    assert set(episodes) == {(name, "face") for name in table["policy"].unique()}
    assert all(len(v) == 2 for v in episodes.values())
    assert len(rec["frames"]) == len(rec["images"]) == 6 and rec["episode"] in (0, 1)
    # the replay of the recorded episode is the episode that was scored (same seed, same policy)
    from hri_workbench.gaze.nao.env import NaoGazeEnv
    from hri_workbench.gaze.policies import HANDCRAFTED

    env = NaoGazeEnv(reward="face", episode_steps=6)
    again = c3._nao_episode(
        env,
        env.as_vector(),
        HANDCRAFTED["Ban+Body"](seed=0),
        c3.EVAL_SEED + rec["episode"],
        6,
        None,
    )
    env.close()
    assert again["value"] == pytest.approx(episodes[("Ban+Body", "face")][rec["episode"]])
