"""Fixtures of the model tests: synthetic encoded scenes whose activities only pairs reveal."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture(scope="session")
def synthetic_scenes(look_at_camera, boxes_of):
    """``synthetic_scenes(seed, n_sequences=6, frames_per_sequence=8, noise=0.6)``: encoded scenes
    of one 3-person group whose HOG and trajectory features reveal activity 2 only, and whose
    pairwise features y_ij reveal all three activities (0 and 1 only from the pairs)."""

    def make(seed, n_sequences=6, frames_per_sequence=8, noise=0.6):
        rng = np.random.default_rng(seed)
        camera = look_at_camera([0.0, -7.0, 3.0], [0.0, 3.0, 0.0])
        scenes = []
        for s in range(n_sequences):
            for t in range(frames_per_sequence):
                a = (s + t) % 3
                centre = np.array([rng.uniform(-2, 2), rng.uniform(2, 6)])
                ground = centre + rng.normal(0, 0.8, (3, 2))
                activity = np.full(3, a)
                unary_cue = np.where(activity == 2, 2.0, 0.0)[:, None]
                x_hog = rng.normal(size=(3, 4)) + unary_cue * [1, 0, 0, 0]
                x_traj = rng.normal(size=(3, 4)) + unary_cue * [0, 1, 0, 0]
                y = rng.normal(0, noise, (3, 3, 3)) + 2.0 * np.eye(3)[a]
                scenes.append(
                    {
                        "x_hog": x_hog,
                        "x_traj": x_traj,
                        "y": y,
                        "boxes": boxes_of(camera, ground),
                        "camera": camera,
                        "pose": rng.integers(0, 8, 3),
                        "activity": activity,
                        "sequence": f"seq{seed}-{s}",
                        "frame": 10 * t,
                    }
                )
        return scenes

    return make


@pytest.fixture(scope="session")
def model_data(synthetic_scenes):
    """Training and test scenes of :func:`synthetic_scenes` (seeds 0 and 1); do not modify."""
    return synthetic_scenes(0), synthetic_scenes(1)
