"""Notebooks 03 and 04 in ``full`` read the runs a study store holds instead of training them.

Real runs of the ci sizes fill a store through the engine (a tiny grid of the ``gaze.train`` and
``inverse.table_4_2_cell`` runs, profile ``ci``); the notebooks' helpers must then read them back
as the objects the chapters' experiment functions return, and those functions must not train.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import hri_workbench as hw
from hri_workbench import study
from hri_workbench.gaze import experiments as c3
from hri_workbench.gaze.dqn import Agent
from hri_workbench.gaze.runs import Run
from hri_workbench.inverse import experiments as c4


def _refuse(*args, **kwargs):
    raise AssertionError("trained a run that the study store holds")


def test_finished_runs_reads_nothing_without_a_store_or_for_another_profile(tmp_path, write_grid):
    grid = study.load_grid(
        write_grid(
            """
            [grid]
            name = "gaze-tiny"
            run = "gaze.train"
            seeds = 1
            profile = "ci"
            [[cases]]
            net = "LFNet"
            reward = "face"
            """
        )
    )
    store, done, note = study.finished_runs(grid, "ci", tmp_path / "none.sqlite")
    assert store is None and done == [] and "no study store" in note
    assert not (tmp_path / "none.sqlite").exists()  # looking does not create one
    store, done, note = study.finished_runs(grid, "class", tmp_path / "none.sqlite")
    assert store is None and done == [] and "ci profile" in note


@pytest.fixture(scope="module")
def gaze_store(tmp_path_factory):
    """A store with three real ci trainings: LFNet × both rewards, and LFNet/face, window 1."""
    root = tmp_path_factory.mktemp("gaze_store")
    path = root / "gaze-tiny.toml"
    path.write_text(
        """
[grid]
name = "gaze-tiny"
run = "gaze.train"
seeds = 1
profile = "ci"

[[cases]]
net = "LFNet"
reward = ["face", "speaker"]

[[cases]]
net = "LFNet"
reward = "face"
vary = { window = [1] }
"""
    )
    grid = study.load_grid(path)
    store = study.Store(root / "study.sqlite")
    summary = study.run(grid, store, workers=1, progress=False)
    assert summary.failed == 0 and summary.ran == 3
    yield grid, store
    store.close()


def test_the_gaze_runs_of_a_store_are_read_back_instead_of_trained(gaze_store, monkeypatch):
    grid, store = gaze_store
    sizes = hw.profile("ci").gaze
    stored = c3.stored_runs("ci", store, grid)
    assert len(stored) == 3
    monkeypatch.setattr(c3, "train_run", _refuse)
    table, runs = c3.run_table_3_4(sizes, nets=("LFNet",), reuse=stored, progress=False)
    results = store.results()
    for reward in ("face", "speaker"):
        (run,) = runs.get(net="LFNet", reward=reward)
        row = results[(results["reward"] == reward) & results["window"].isna()].iloc[0]
        assert run.final == row["final"] and run.greedy == row["greedy"]
        assert isinstance(run.agent, Agent) and run.agent.final_reward == run.final
        assert run.info["run"] == 0 and run.info["seconds"] > 0
        assert len(run.episodes) == sizes.eval_envs * sizes.eval_steps // sizes.episode_steps
    assert list(table["final"]) == [r[0].final for _, r in runs]
    windows, _ = c3.run_study("window", (1, 5), sizes, reuse=stored | runs, progress=False)
    assert set(windows["window"]) == {1, 5}


def test_a_stored_agent_acts_as_the_trained_one_did(gaze_store):
    grid, store = gaze_store
    sizes = hw.profile("ci").gaze
    (run,) = c3.stored_runs("ci", store, grid, verbose=False).get(net="LFNet", reward="face")
    env = c3.make_env("face", sizes.eval_envs, c3.EVAL_SEED, sizes)
    again = hw.gaze.evaluate(run.agent, env, sizes.eval_steps, seed=c3.EVAL_SEED)
    assert again.reward == pytest.approx(run.greedy)  # the same greedy policy, same episodes


def test_only_the_seeds_a_store_lacks_are_trained(gaze_store, monkeypatch):
    grid, store = gaze_store
    two_seeds = dataclasses.replace(grid, seeds=[0, 1])
    stored = c3.stored_runs("ci", store, two_seeds, verbose=False)
    calls = []

    def fake(net, reward, seed, sizes, **kwargs):
        calls.append((net, reward, seed))
        return Run(None, 0.0, 0.0, np.zeros(1), {"seconds": 0.0})

    monkeypatch.setattr(c3, "train_run", fake)
    sizes = dataclasses.replace(hw.profile("ci").gaze, runs=2)
    c3.run_table_3_4(sizes, nets=("LFNet",), reuse=stored, progress=False)
    assert sorted(calls) == [("LFNet", "face", 1), ("LFNet", "speaker", 1)]


def test_the_table_4_2_cells_of_a_store_are_read_back_instead_of_fitted(tmp_path, monkeypatch):
    path = tmp_path / "inverse-tiny.toml"
    path.write_text(
        """
[grid]
name = "inverse-tiny"
run = "inverse.table_4_2_cell"
seeds = 1
profile = "ci"

[[cases]]
dataset = "biwi"
K = 1
"""
    )
    grid = study.load_grid(path)
    store = study.Store(tmp_path / "study.sqlite")
    assert study.run(grid, store, workers=1, progress=False).failed == 0
    stored = c4.stored_table_4_2("ci", store, grid)
    assert len(stored) == 1
    monkeypatch.setattr(c4, "table_4_2_cell", _refuse)
    monkeypatch.setattr(c4, "table_4_2_data", _refuse)  # nothing left to fit: nothing rendered
    sizes = dataclasses.replace(hw.profile("ci").inverse, k_values=(1,), k_runs=1)
    setup = c4.Setup(None, None, sizes)
    (cell,) = c4.run_table_4_2(setup, 32, datasets=("biwi",), stored=stored, progress=False)
    row = store.results().iloc[0]
    assert cell.info == {"dataset": "biwi", "K": 1, "run": 0}
    assert cell.mae["mean"] == row["mae"] and cell.mae["yaw"] == row["mae_yaw"]
    np.testing.assert_array_equal(cell.errors, store.arrays(row["key"])["errors"])
    assert cell.errors.mean() == pytest.approx(row["mae"])
    frame = c4.results_frame([cell])
    assert list(frame.columns[:4]) == ["dataset", "K", "run", "method"]
