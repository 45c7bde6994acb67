"""Shared pieces of the NAO-scene tests: a pybullet client, one meshcat viewer per test module,
the demonstration frames, and helpers that read a viewer's static page and watch processes."""

from __future__ import annotations

import base64
import re
import time

import numpy as np
import psutil
import pybullet as p
import pytest
import umsgpack

from hri_workbench.gaze.nao import viewer as nv


@pytest.fixture
def client():
    """A pybullet DIRECT client, disconnected after the test."""
    cid = p.connect(p.DIRECT)
    yield cid
    p.disconnect(cid)


@pytest.fixture(scope="module")
def viewer():
    """A viewer with its own meshcat server, for the whole test module."""
    with nv.Viewer() as v:
        yield v


@pytest.fixture(scope="session")
def demo_frames():
    """:func:`~hri_workbench.gaze.nao.demo.frames_demo` with 6 frames 0.4 s apart (do not
    modify them)."""
    return nv.frames_demo(n_frames=6, dt=0.4)


def _commands(html: str) -> list[dict]:
    blobs = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


@pytest.fixture(scope="session")
def meshcat_commands():
    """``meshcat_commands(html)``: the meshcat commands embedded in a static page, decoded."""
    return _commands


def _matrix(cmd: dict) -> np.ndarray:
    return np.array(cmd["matrix"], dtype=np.float64).reshape(4, 4).T  # meshcat sends M.T flat


@pytest.fixture(scope="session")
def command_matrix():
    """``command_matrix(cmd)``: the 4 × 4 matrix of a ``set_transform`` command."""
    return _matrix


def _alive(pid: int) -> bool:
    """Whether process ``pid`` runs (a zombie, dead but not yet reaped, does not)."""
    try:
        return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


def _wait_gone(pid: int, seconds: float = 10.0) -> bool:
    """Poll until ``pid`` has ended (no timing is asserted: only that it ends at all)."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if not _alive(pid):
            return True
        time.sleep(0.1)
    return not _alive(pid)


@pytest.fixture(scope="session")
def alive():
    """``alive(pid)``: whether the process runs (zombies do not)."""
    return _alive


@pytest.fixture(scope="session")
def wait_gone():
    """``wait_gone(pid, seconds=10)``: poll until the process has ended; whether it did."""
    return _wait_gone
