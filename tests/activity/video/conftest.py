"""Fixtures of the synthetic-video tests: a pybullet client and simulated sequences."""

from __future__ import annotations

import pybullet as p
import pytest

from hri_workbench.activity import video as vid


@pytest.fixture(scope="module")
def client():
    """A pybullet DIRECT client for the module's tests."""
    cid = p.connect(p.DIRECT)
    yield cid
    p.disconnect(cid)


@pytest.fixture(scope="session")
def sim():
    """``sim(dataset, seed=0, n_frames=60, **kw)``: a fresh
    :func:`~hri_workbench.activity.video.simulate` sequence (6 s at 10 fps by default)."""

    def simulate(dataset, seed=0, n_frames=60, **kw):
        return vid.simulate(dataset, n_frames, seed=seed, **kw)

    return simulate
