"""The AVDIAR column of notebook 03 on recorded sequences (hri_workbench.gaze.avdiar_column)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest

import hri_workbench as hw
from hri_workbench.gaze import avdiar_column as avd
from hri_workbench.gaze import experiments as c3


@pytest.fixture
def sizes(tmp_path, monkeypatch):
    monkeypatch.setenv("HRI_CACHE_DIR", str(tmp_path))
    return dataclasses.replace(
        hw.profile("ci").gaze,
        avdiar_sequences=(2, 1),
        avdiar_seconds=8.2,
        avdiar_train_steps=160,
        learning_starts=64,
        n_envs=4,
    )


def test_a_recorded_training_is_scored_on_training_and_test_episodes(sizes):
    run = c3.train_run("LFNet", "face", 0, sizes, env="recorded")
    assert run.info["env"] == "recorded" and np.isfinite(run.info["train_greedy"])
    # every test episode once: 1 sequence and its flip, 3 passes, 40 decisions each
    assert len(run.episodes) == 6 and np.isclose(run.episodes.mean(), run.greedy)


def test_table_3_4_and_3_5_on_recorded_data_beside_the_thesis(sizes, monkeypatch):
    def fake(net, reward, seed, sizes, **row):
        v = {"AudNet": 0.5, "VisNet": 1.0, "EFNet": 1.2, "LFNet": 1.5}[net]
        info = {"net": net, "reward": reward, "run": seed, "seconds": 1.0, "train_greedy": v + 0.1}
        return c3.Run(None, v, v, np.full(6, v), {**info, **row})

    monkeypatch.setattr(c3, "train_run", fake)
    table, runs = avd.run_table_3_4(sizes, progress=False)
    assert set(table["env"]) == {"recorded"} and len(table) == 8
    laid = avd.table_3_4(table)
    assert laid.loc["LFNet", ("this run (greedy)", "face", "train")] == "1.60"
    assert laid.loc["LFNet", ("thesis (AVDIAR)", "speaker", "test")] == "2.29 ± 0.02"
    rows, episodes = avd.run_table_3_5(sizes, runs, nets=("LFNet",), progress=False)
    assert len(rows) == 2 * 5 * 2 + 2
    assert all(len(ep) == 6 for ep in episodes.values())  # the same paired test episodes
    claims = avd.claims(table, rows)
    assert {c.claim.split(":")[1].strip()[:5] for c in claims} == {"LFNet", "Ban+C"}
    assert "Ban+Center" in avd.table_3_5(rows).index


def test_study_rows_reuse_table_3_4s_default_run(sizes, monkeypatch):
    calls = []

    def fake(net, reward, seed, sizes, **row):
        calls.append(row.get("window"))
        return c3.Run(None, 1.0, 1.0, np.ones(6), {"seconds": 1.0, "train_greedy": 1.2, **row})

    monkeypatch.setattr(c3, "train_run", fake)
    _, runs = avd.run_table_3_4(sizes, nets=("LFNet",), progress=False)
    calls.clear()
    table, _ = avd.run_study("window", sizes, values=(1, 5), reuse=runs, progress=False)
    assert calls == [1] and table["window"].tolist() == [1, 5]
    laid = avd.study_table(table, "window")
    assert laid.loc[128, ("this run", "test")] == hw.reports.NOT_RUN


def test_real_rows_are_kept_apart_from_the_synthetic_ones(sizes, monkeypatch, tmp_path):
    from hri_workbench.gaze import recorded

    jobs = []

    def fake(net, reward, seed, sizes, **row):
        jobs.append(row)
        v = 2.0 if row.get("dataset") else 1.0
        info = {"seconds": 1.0, "train_greedy": v, **{k: row[k] for k in row if k == "dataset"}}
        return c3.Run(None, v, v, np.full(6, v), info)

    monkeypatch.setattr(c3, "train_run", fake)
    monkeypatch.setattr(recorded, "dataset_root", lambda dataset, sizes=None, **kw: tmp_path)
    monkeypatch.setenv("HRI_DATA", str(tmp_path / "registry"))
    assert avd.row() == avd.row("synthetic") == {"env": "recorded"}  # synthetic keys unchanged
    synthetic, runs = avd.run_table_3_4(sizes, nets=("LFNet",), progress=False)
    assert "dataset" not in synthetic and all("registry_root" not in j for j in jobs)
    jobs.clear()
    # the synthetic runs are not reused for the real set: both rows train again
    real, real_runs = avd.run_table_3_4(
        sizes, nets=("LFNet",), progress=False, reuse=runs, dataset="avdiar"
    )
    assert len(jobs) == 2 and {j["dataset"] for j in jobs} == {"avdiar"}
    assert {j["registry_root"] for j in jobs} == {str(tmp_path / "registry")}  # a plain path
    assert set(real["dataset"]) == {"avdiar"} and set(real["greedy"]) == {2.0}
    assert (runs | real_runs).get(net="LFNet", reward="face", env="recorded")[0].greedy == 1.0
    assert "this run (greedy)" in avd.table_3_4(synthetic).columns.get_level_values(0)
    assert "this run (greedy, avdiar)" in avd.table_3_4(real).columns.get_level_values(0)
    with pytest.raises(ValueError, match="mix data sets"):
        avd.table_3_4(pd.concat([synthetic, real]))
    jobs.clear()
    table, _ = avd.run_study("window", sizes, values=(1, 5), reuse=real_runs, dataset="avdiar")
    assert [j.get("window") for j in jobs] == [1] and set(table["dataset"]) == {"avdiar"}
    assert ("this run (avdiar)", "test") in avd.study_table(table, "window").columns


def test_a_dataset_is_checked(sizes):
    assert c3.make_env("face", 1, 0, sizes, dataset="synthetic").num_envs == 1  # the default
    with pytest.raises(ValueError, match="env='recorded' only"):
        c3.make_env("face", 1, 0, sizes, dataset="avdiar")
    with pytest.raises(ValueError, match="'biwi'"):
        c3.make_env("face", 1, 0, sizes, env="recorded", dataset="biwi")
    with pytest.raises(ValueError, match="'biwi'"):
        avd.run_table_3_4(sizes, dataset="biwi", progress=False)


def test_an_unregistered_real_set_is_refused_before_any_training(sizes, tmp_path, monkeypatch):
    from hri_workbench.data.registry import NotRegisteredError

    monkeypatch.setenv("HRI_DATA", str(tmp_path / "empty"))
    monkeypatch.setattr(c3, "train_run", lambda **job: pytest.fail("trained"))
    with pytest.raises(NotRegisteredError, match="hri-workbench data add avdiar"):
        c3.make_env("face", None, 0, sizes, env="recorded", dataset="avdiar")
    with pytest.raises(NotRegisteredError, match="hri-workbench data add avdiar"):
        avd.run_table_3_4(sizes, nets=("LFNet",), dataset="avdiar", progress=False)
