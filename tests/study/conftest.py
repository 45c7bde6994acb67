"""Shared fixtures of the study engine's tests: a store, grid files, a runner subprocess."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from hri_workbench.study import Store

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def store(tmp_path):
    s = Store(tmp_path / "study.sqlite")
    yield s
    s.close()


@pytest.fixture
def write_grid(tmp_path):
    """Write a grid file from indented text; returns its path."""

    def write(text: str, name: str = "grid.toml") -> Path:
        path = tmp_path / name
        path.write_text(textwrap.dedent(text))
        return path

    return write


def noise_grid_text(name: str, log: Path, n_configs: int, *, seeds: int = 1, sleep: float = 0.3):
    """A grid of ``demo.noise`` runs that log to ``log``: ``n_configs`` tags × ``seeds``."""
    tags = ", ".join(f'"t{i}"' for i in range(n_configs))
    return f"""
    [grid]
    name = "{name}"
    run = "demo.noise"
    seeds = {seeds}

    [base]
    n = 50
    sleep = {sleep}
    log = "{log}"

    [[cases]]
    tag = [{tags}]
    """


def start_runner(
    grid: Path, store: Path, *args: str, path: Path | None = None, env: dict | None = None
) -> subprocess.Popen:
    """``hri-workbench study run GRID --store STORE`` in a process of its own.

    ``path``: a folder put on its ``PYTHONPATH`` (a module of runs the test wrote); ``env``:
    more environment variables.
    """
    pythonpath = str(ROOT) if path is None else os.pathsep.join([str(ROOT), str(path)])
    env = {**os.environ, "PYTHONPATH": pythonpath, "HRI_PROFILE": "ci", **(env or {})}
    cmd = [sys.executable, "-m", "hri_workbench.cli", "study", "run", str(grid)]
    return subprocess.Popen(
        [*cmd, "--store", str(store), *args],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


#: A module of runs written by the tests that need it: ``crashy.run`` ends its own worker
#: process for the seed ``config["die_on"]`` (``os._exit(3)``, or SIGKILL when ``how`` is
#: ``"sigkill"``) and logs ``start TAG`` like ``demo.noise``; the other seeds return a result.
CRASHY_RUNS = """
import os
import signal

from hri_workbench.study import RunResult, register
from hri_workbench.study.runs import _log


@register("crashy.run", version="1")
def crash(config, seed):
    _log(config.get("log"), f"start {config['how']}/{seed} {os.getpid()}")
    if seed == config["die_on"]:
        if config["how"] == "sigkill":
            os.kill(os.getpid(), signal.SIGKILL)
        os._exit(3)
    return RunResult(metrics={"value": float(seed)})
"""


@pytest.fixture
def crashy(tmp_path, write_grid, monkeypatch):
    """Write the ``crashy_runs`` module into ``tmp_path``; return a grid writer for its run.

    ``crashy(name, hows, seeds)`` writes a grid of ``crashy.run`` (one configuration per
    ``how``, ``seeds`` seeds, seed 1 dies) logging to ``tmp_path / "log.txt"``.
    """
    (tmp_path / "crashy_runs.py").write_text(CRASHY_RUNS)
    monkeypatch.syspath_prepend(tmp_path)  # for load_grid here; runners get it on PYTHONPATH

    def grid(name: str, hows: list[str], seeds: int) -> Path:
        listed = ", ".join(f'"{h}"' for h in hows)
        return write_grid(
            f"""
            [grid]
            name = "{name}"
            run = "crashy.run"
            seeds = {seeds}
            modules = ["crashy_runs"]

            [base]
            die_on = 1
            log = "{tmp_path / "log.txt"}"

            [[cases]]
            how = [{listed}]
            """
        )

    return grid
