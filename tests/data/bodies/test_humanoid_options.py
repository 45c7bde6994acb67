"""The humanoid's ``legs`` and ``tilt`` options (added for the body-pose data): defaults unchanged.

The humanoid's own tests (tests/data/test_humanoid.py) cover its default behaviour; these check
that the options, left at their defaults or set to what the defaults do, give bit-identical
poses, and that set otherwise they move the legs and the body as documented.
"""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from hri_workbench.data.humanoid import HIP_SWING, KNEE_SWING, LANDMARK_ORDER, Humanoid

J = {name: i for i, name in enumerate(LANDMARK_ORDER)}


@pytest.fixture
def person():
    cid = p.connect(p.DIRECT)
    yield Humanoid(cid, height=1.7, build=1.05, seed=4)
    p.disconnect(cid)


def _pose(person, **kwargs):
    person.set_pose(0.3, -0.2, 0.7, arms=(0.4, 1.0, 0.5, 0.2, 0.3, 0.9), head_yaw=0.2, **kwargs)
    base = p.getBasePositionAndOrientation(person.body_id, physicsClientId=person.client_id)
    return person.landmarks(), base


@pytest.mark.parametrize("phase", [0.0, 1.1, 4.0])
def test_default_options_and_the_gaits_own_angles_are_bit_identical(person, phase):
    plain, plain_base = _pose(person, walk_phase=phase, stride=0.8)
    explicit, explicit_base = _pose(person, walk_phase=phase, stride=0.8, legs=None, tilt=(0, 0))
    np.testing.assert_array_equal(plain, explicit)
    assert plain_base == explicit_base
    s = np.sin(phase)
    legs = [0.8 * HIP_SWING * s, -0.8 * HIP_SWING * s,
            0.8 * KNEE_SWING * max(0.0, -s), 0.8 * KNEE_SWING * max(0.0, s)]  # fmt: skip
    given, given_base = _pose(person, legs=legs, walk_phase=99.0)  # the phase is then ignored
    np.testing.assert_array_equal(plain, given)
    assert plain_base == given_base


def test_legs_bend_the_knee_and_keep_the_lower_ankle_on_its_height(person):
    straight, _ = _pose(person, stride=0.0)
    lifted, _ = _pose(person, legs=(1.2, 0.0, 1.5, 0.0))  # left knee lifted, bent
    ankle_z = straight[J["left_ankle"], 2]
    assert lifted[J["right_ankle"], 2] == pytest.approx(ankle_z)  # the stance foot stays put
    assert lifted[J["left_knee"], 2] > straight[J["left_knee"], 2] + 0.2
    assert lifted[J["left_ankle"], 2] > ankle_z + 0.2


def test_tilt_leans_forwards_and_to_the_left(person):
    upright, _ = _pose(person)
    forwards, _ = _pose(person, tilt=(0.2, 0.0))
    left, _ = _pose(person, tilt=(0.0, 0.2))
    heading = np.array([np.cos(0.7), np.sin(0.7)])
    leftward = np.array([-np.sin(0.7), np.cos(0.7)])
    for leaned, direction in ((forwards, heading), (left, leftward)):
        moved = leaned[J["nose"], :2] - upright[J["nose"], :2]
        assert moved @ direction > 0.1
        assert abs(moved @ np.array([-direction[1], direction[0]])) < 0.05


def test_bad_options_are_named(person):
    with pytest.raises(ValueError, match="legs must have 4 angles"):
        person.set_pose(0, 0, 0, legs=(0.1, 0.2))
    with pytest.raises(ValueError, match="tilt must have 2 angles"):
        person.set_pose(0, 0, 0, tilt=0.1)
    with pytest.raises(ValueError, match="finite"):
        person.set_pose(0, 0, 0, legs=(0, 0, np.nan, 0))
