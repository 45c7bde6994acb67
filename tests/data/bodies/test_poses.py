"""The pose and camera draws stay within their documented ranges and the humanoid's limits."""

from __future__ import annotations

import numpy as np

from hri_workbench.data import humanoid
from hri_workbench.data.bodies import poses


def test_draws_are_deterministic_and_within_their_ranges():
    a = poses.sample_draws(400, 7, seed=3)
    b = poses.sample_draws(400, 7, seed=3)
    np.testing.assert_array_equal(a.arms, b.arms)
    assert np.bincount(a.identity).tolist() == [58] * 1 + [57] * 6
    flex, elbow, abd = a.arms[:, 0:2], a.arms[:, 2:4], a.arms[:, 4:6]
    assert flex.min() >= humanoid.SHOULDER_FLEXION_RANGE[0]
    assert flex.max() <= humanoid.SHOULDER_FLEXION_RANGE[1]
    assert abd.min() >= humanoid.SHOULDER_ABDUCTION_RANGE[0]
    assert abd.max() <= humanoid.SHOULDER_ABDUCTION_RANGE[1]
    assert elbow.min() >= humanoid.ELBOW_RANGE[0] and elbow.max() <= humanoid.ELBOW_RANGE[1]
    assert np.degrees(np.abs(a.heading)).max() <= 100
    knees = np.degrees(a.legs[:, 2:])
    assert knees.min() >= 0 and knees.max() <= 100
    # the gestures show up: some arms raised above the horizontal, some legs stepping or bent
    assert (np.degrees(flex) > 120).mean() > 0.05
    assert (knees > 30).any(axis=1).mean() > 0.1
    assert (np.abs(np.diff(a.legs[:, :2], axis=1)) > np.radians(20)).mean() > 0.2


def test_people_vary_around_the_presets():
    people = poses.sample_people(50, seed=0)
    assert len(people) == 50
    heights = [s.height for s in humanoid.BODY_SHAPES.values()]
    assert min(heights) * 0.94 <= people.height.min() and people.height.max() <= max(heights) * 1.06
    assert len(np.unique(np.round(people.height, 3))) > 40  # continuous, not six presets
