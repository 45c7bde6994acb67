"""Activity and pose labels of the collective-activity data sets (hri_workbench.activity.labels)."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.activity import labels as lab
from hri_workbench.activity import pairwise
from hri_workbench.activity.labels import POSES, dominant_labels, pose_bin
from hri_workbench.activity.video.camera import camera_centre, make_camera


def test_pose_bin_sectors_and_wrapping():
    c = np.pi / 2  # camera looking along +y: image right is +x
    assert pose_bin(-np.pi / 2, c) == POSES.index("front")  # facing the camera
    assert pose_bin(np.pi / 2, c) == POSES.index("back")
    assert pose_bin(0.0, c) == POSES.index("right")  # facing the image's right
    assert pose_bin(np.pi, c) == POSES.index("left")
    assert pose_bin(-np.pi / 4, c) == POSES.index("front-right")
    assert pose_bin(-3 * np.pi / 4, c) == POSES.index("front-left")
    assert pose_bin(3 * np.pi / 4, c) == POSES.index("back-left")
    assert pose_bin(np.pi / 4, c) == POSES.index("back-right")
    # 'front' wraps across ±π when the camera looks along +x
    for h in (np.pi - 0.01, -np.pi + 0.01, np.pi, -np.pi, 3 * np.pi):
        assert pose_bin(h, 0.0) == POSES.index("front"), h
    # sectors are ±22.5° wide about their centres
    centres = lab.pose_heading(np.arange(8), c)
    assert (pose_bin(centres + np.radians(22.0), c) == np.arange(8)).all()
    assert (pose_bin(centres - np.radians(22.0), c) == np.arange(8)).all()
    assert (pose_bin(centres + np.radians(23.0), c) == (np.arange(8) - 1) % 8).all()
    assert (pose_bin(centres - np.radians(23.0), c) == (np.arange(8) + 1) % 8).all()
    # vectorised, with broadcasting and NaN -> -1
    out = pose_bin(np.array([[0.0, np.nan]]), np.array([np.pi / 2, np.pi / 2]))
    assert out.shape == (1, 2) and out.tolist() == [[0, -1]]


def test_pairwise_pose_heading_is_inverted_by_pose_bin_from_the_camera():
    # the convention of the pairwise descriptors: pose_heading inverts pose_bin from the camera
    cam = make_camera(yaw_deg=80.0)
    pos = np.array([[1.5, 6.0], [-2.0, 4.0], [0.3, 9.0]])
    q = np.array([1, 4, 6])
    heading = pairwise.pose_heading(q, cam, pos)
    C = camera_centre(cam)
    yaw = np.arctan2(pos[:, 1] - C[1], pos[:, 0] - C[0])
    assert (pose_bin(heading, yaw) == q).all()


def test_dominant_labels_gives_everyone_the_largest_groups_activity():
    # frame 0: group 0 (3 people, walking) and group 1 (2 people, crossing)
    # frame 1: a tie of two groups of 2 (talking 4 and waiting 1): the lower index wins
    # frame 2: person 4 absent; person 3 alone in group 7 against a singleton (group -1)
    activity = np.array(
        [
            [3, 3, 3, 0, 0],
            [4, 4, 1, 1, -1],
            [2, -1, -1, 4, -1],
            [-1, -1, -1, -1, -1],
        ]
    )
    group = np.array(
        [
            [0, 0, 0, 1, 1],
            [0, 0, 1, 1, 5],
            [-1, 0, 0, 7, 0],
            [0, 0, 0, 0, 0],
        ]
    )
    out = dominant_labels(activity, group)
    assert out.tolist() == [
        [3, 3, 3, 3, 3],
        [1, 1, 1, 1, -1],
        [2, -1, -1, 2, -1],
        [-1, -1, -1, -1, -1],
    ]
    with pytest.raises(ValueError, match="group"):
        dominant_labels(activity, group[:, :3])
