"""Shared fixtures of the body-pose tests: a tiny rendered set and a renderer of chosen poses."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.data import bodies
from hri_workbench.data.bodies import poses, renderer


@pytest.fixture(scope="session")
def small_bodies() -> bodies.BodyPoseData:
    """24 images of 4 people at 64 px, in memory (no cache); tests must not modify it."""
    return bodies.render_bodies(
        24, n_identities=4, image_size=64, n_workers=1, progress=False, use_cache=False
    )


def _frontal_draws(n: int = 1, **changes) -> poses.BodyDraws:
    """Draws of ``n`` images of person 0 facing the camera, arms at rest, legs straight, a plain
    background; ``changes`` replace fields (arrays of n rows)."""
    arms = np.tile(np.radians([0.0, 0.0, 10.0, 10.0, 8.0, 8.0]), (n, 1))
    fields = dict(
        identity=np.zeros(n, dtype=int),
        heading=np.zeros(n),
        arms=arms,
        legs=np.zeros((n, 4)),
        head_yaw=np.zeros(n),
        tilt=np.zeros((n, 2)),
        camera=np.tile([4.0, 1.0, 0.8, 0.0, 0.0], (n, 1)),
        light=np.tile([0.6, 0.0, 0.8, 0.5, 0.6, 0.0], (n, 1)),
        background=np.tile([[20.0, 20.0, 20.0], [40.0, 40.0, 40.0]], (n, 1, 1)),
        clutter=np.zeros((n, 8, 8)),
    )
    fields.update(changes)
    return poses.BodyDraws(**fields)


@pytest.fixture(scope="session")
def frontal_draws():
    """A function ``(n=1, **changes) -> BodyDraws`` (see :func:`_frontal_draws`)."""
    return _frontal_draws


@pytest.fixture(scope="session")
def render_draws():
    """A function ``(draws, image_size=64) -> dict`` rendering draws of the fixed test person."""
    people = poses.sample_people(1, seed=3)

    def render(draws, image_size=64):
        return renderer.render_parallel(people, draws, image_size, n_workers=1)

    return render
