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


def start_runner(grid: Path, store: Path, *args: str) -> subprocess.Popen:
    """``hri-workbench study run GRID --store STORE`` in a process of its own."""
    env = {**os.environ, "PYTHONPATH": str(ROOT), "HRI_PROFILE": "ci"}
    cmd = [sys.executable, "-m", "hri_workbench.cli", "study", "run", str(grid)]
    return subprocess.Popen(
        [*cmd, "--store", str(store), *args],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
