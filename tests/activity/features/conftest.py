"""Fixtures of the feature tests: ActivitySequence-shaped sequences whose descriptors can be
worked out by hand (boxes moving at constant velocities, tracked points fixed on each box)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest


def _make_sequence(
    n_frames=40,
    n_samples=30,
    velocities=((0, 0), (3, 0), (-2, 1)),
    starts=((30, 30), (120, 25), (240, 40)),
    size=(36, 100),
    image=(160, 320),
    seed=0,
    name="s0",
):
    """Persons = boxes of ``size`` (one (w, h) or one per person) moving at ``velocities``
    px/frame, with tracked points fixed on them."""
    rng = np.random.default_rng(seed)
    n_persons = len(velocities)
    sizes = np.broadcast_to(np.asarray(size, dtype=float), (n_persons, 2))
    t = np.arange(n_frames)
    boxes = np.empty((n_frames, n_persons, 4))
    tracks = np.empty((n_frames, n_persons, n_samples, 2))
    offsets = rng.uniform([0.1, 0.05], [0.9, 0.95], size=(n_persons, n_samples, 2))
    offsets *= sizes[:, None, :]
    for p, ((vx, vy), (x0, y0)) in enumerate(zip(velocities, starts, strict=True)):
        corner = np.stack([x0 + vx * t, y0 + vy * t], axis=1).astype(float)
        boxes[:, p] = np.concatenate([corner, corner + sizes[p]], axis=1)
        tracks[:, p] = corner[:, None, :] + offsets[p][None]
    h, w = image
    frames = rng.integers(0, 40, size=(n_frames, h, w, 3), dtype=np.uint8)
    for k in range(n_frames):
        for p in range(n_persons):
            x0, y0, x1, y1 = boxes[k, p].astype(int)
            frames[k, y0:y1, x0:x1] = 60 + 60 * p % 180
            frames[k, y0 + 10 : y0 + 30, x0 + 8 : x1 - 8] = 250
    annotated = np.zeros(n_frames, bool)
    annotated[::10] = True
    return SimpleNamespace(
        name=name,
        dataset="A",
        frames=frames,
        camera={"K": np.eye(3), "R": np.eye(3), "t": np.zeros(3), "size": (w, h)},
        boxes=boxes,
        activity=np.tile(np.arange(n_persons) % 5, (n_frames, 1)),
        pose=np.tile(np.arange(n_persons) % 8, (n_frames, 1)),
        position=np.zeros((n_frames, n_persons, 2)),
        heading=np.zeros((n_frames, n_persons)),
        tracks=tracks,
        track_visible=np.ones((n_frames, n_persons, n_samples), bool),
        annotated=annotated,
        group=np.tile(np.arange(n_persons), (n_frames, 1)),
    )


@pytest.fixture(scope="session")
def make_sequence():
    """``make_sequence(n_frames=40, n_samples=30, velocities=..., starts=..., size=(36, 100),
    image=(160, 320), seed=0, name="s0")``: persons as boxes moving at ``velocities`` px/frame,
    with tracked points fixed on them (a fresh sequence each call)."""
    return _make_sequence
