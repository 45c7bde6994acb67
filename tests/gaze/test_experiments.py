"""The chapter-3 experiment wiring (hri_workbench.gaze.experiments)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest

import hri_workbench as hw
from hri_workbench.gaze import experiments as c3
from hri_workbench.gaze.evaluation import evaluate
from hri_workbench.gaze.nao.env import NaoGazeEnv
from hri_workbench.gaze.policies import HANDCRAFTED


def _fake_run(seed, value, **row):
    return c3.Run(None, value, 2 * value, np.full(2, value), {**row, "run": seed, "seconds": 1.0})


def test_run_grid_reuses_runs_and_trains_the_rest(monkeypatch):
    calls = []

    def fake_train_run(seed, sizes, **row):
        calls.append((row.get("gamma"), seed))
        return _fake_run(seed, 0.1 * seed, **row)

    monkeypatch.setattr(c3, "train_run", fake_train_run)
    sizes = dataclasses.replace(hw.profile("ci").gaze, study_runs=2)
    reused = c3.Run(None, 9.0, 9.0, np.zeros(2), {"seconds": 5.0})
    reuse = c3.Runs()
    reuse.add({"net": "LFNet", "reward": "face"}, [reused])
    table, out = c3.run_study("gamma", (0.5, 0.9), sizes, reuse=reuse, progress=False)
    # γ = 0.9 is the default: its first run is reused, its second trained; γ = 0.5 trained twice
    assert calls == [(0.5, 0), (0.5, 1), (None, 1)]
    assert out.get(net="LFNet", reward="face")[0] is reused
    assert len(out.get(net="LFNet", reward="face", gamma=0.5)) == 2
    assert table["gamma"].tolist() == [0.5, 0.5, 0.9, 0.9]
    assert table["final"].tolist() == [0.0, 0.1, 9.0, 0.1]
    with pytest.raises(ValueError, match="param must be"):
        c3.run_study("lr", (1e-3,), sizes)


def test_make_env_uses_the_profiles_episode_length():
    sizes = dataclasses.replace(hw.profile("ci").gaze, episode_steps=7, eval_steps=14)
    env = c3.make_env("speaker", 3, seed=0, sizes=sizes, landmarks="face")
    assert env.episode_steps == 7 and env.num_envs == 3 and env.alpha > 0
    assert env.perception.landmarks == "face"


def test_table_3_5_sets_the_agents_beside_the_handcrafted_policies(monkeypatch):
    sizes = dataclasses.replace(hw.profile("ci").gaze, eval_envs=2, eval_steps=100)
    runs = c3.Runs()
    for reward in c3.REWARDS:
        runs.add({"net": "LFNet", "reward": reward}, [_fake_run(0, 0.3), _fake_run(1, 0.5)])
    rows, episodes = c3.run_table_3_5(sizes, runs, nets=("LFNet",), progress=False)
    agents = rows[rows["policy"] == "LFNet"]
    assert agents["value"].tolist() == [0.6, 1.0, 0.6, 1.0] and set(agents["speed"]) == {"equal"}
    assert len(rows) == 2 * 5 * 2 + 4
    np.testing.assert_array_equal(episodes[("LFNet", "face", "equal")], [0.3, 0.3])
    assert episodes[("Bennewitz", "speaker", "infinite")].shape == (2,)  # one per episode
    table = c3.table_3_5(rows)
    assert table.loc["LFNet", ("this run (greedy, evaluation episodes)", "face", "equal")] == 0.8
    assert table.loc["Ban+Rand", ("thesis (Simulated)", "face", "equal/infinite")] == "0.25/0.26"


def test_study_table_puts_the_thesis_row_beside_ours():
    runs = pd.DataFrame(
        {
            "window": [1, 1, 5],
            "final": [0.1, 0.3, 0.4],
            "greedy": [0.2, 0.2, 0.5],
            "seconds": [1.0, 3.0, 2.0],
        }
    )
    table = c3.study_table(runs, "window")
    assert table.loc[1, ("this run", "final")] == "0.20 ± 0.14"
    assert table.loc[1, ("this run", "seconds")] == 2.0
    assert table.loc[5, ("thesis (Simulated)", "reward")] == 0.43
    assert list(table.index) == [1, 2, 3, 5, 10, 20, 128]  # the thesis's rows too


def test_run_transfer_pairs_episodes_and_replays_the_recorded_one():
    sizes = dataclasses.replace(hw.profile("ci").gaze, nao_episodes=2, nao_episode_steps=6)
    table, episodes, rec = c3.run_transfer(
        sizes, {}, rewards=("face",), progress=False, record=("Ban+Body", "face", "median")
    )
    assert len(table) == 5 * 2  # every handcrafted policy on both episodes
    assert set(episodes) == {(name, "face") for name in table["policy"].unique()}
    assert all(len(v) == 2 for v in episodes.values())
    assert len(rec["frames"]) == len(rec["images"]) == 6 and rec["episode"] in (0, 1)
    assert [f["time"] for f in rec["frames"]] == pytest.approx([0.3 * t for t in range(6)])
    # the replay of the recorded episode is the episode that was scored (same seed, same policy)
    env = NaoGazeEnv(reward="face", episode_steps=6)
    again = evaluate(
        HANDCRAFTED["Ban+Body"](seed=0), env.as_vector(), 6, seed=c3.EVAL_SEED + rec["episode"]
    )
    env.close()
    assert again.reward == pytest.approx(episodes[("Ban+Body", "face")][rec["episode"]])
    summary = c3.nao_summary(table, sizes, "ci")
    assert summary["episodes"] == 2 and set(summary["reward"]) == {
        f"{name}/face" for name in HANDCRAFTED
    }
