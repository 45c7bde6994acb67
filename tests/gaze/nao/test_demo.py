"""The viewer's demonstration scene (hri_workbench.gaze.nao.demo)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hri_workbench.gaze.nao import demo
from hri_workbench.gaze.nao import robot as nao


def test_demo_frames_turn_the_head_and_move_the_gaze(demo_frames):
    assert [f["time"] for f in demo_frames] == pytest.approx([0.0, 0.4, 0.8, 1.2, 1.6, 2.0])
    first = {s["name"]: s for s in demo_frames[0]["shapes"]}
    last = {s["name"]: s for s in demo_frames[-1]["shapes"]}
    assert {s["kind"] for s in first.values()} == {"box", "sphere", "capsule"}
    eye0, eye1 = first["body0/link1/0"]["pose"], last["body0/link1/0"]["pose"]  # on the head
    assert math.atan2(eye0[1, 3], eye0[0, 3]) > 0.2 > -0.2 > math.atan2(eye1[1, 3], eye1[0, 3])
    for f in demo_frames:  # the gaze ray starts at the camera and runs along its +z axis
        start, end = (np.asarray(v) for v in f["gaze"])
        cam = f["camera"]["pose"]
        np.testing.assert_allclose(start, cam[:3, 3])
        np.testing.assert_allclose((end - start) / np.linalg.norm(end - start), cam[:3, 2])
        assert start[2] == pytest.approx(demo.HEAD_HEIGHT + demo.CAMERA_IN_HEAD[2], abs=1e-3)
    assert demo_frames[0]["speakers"][0][1] > 0 > demo_frames[-1]["speakers"][0][1]


def test_the_demo_robot_has_naos_figures():
    assert demo.HEAD_HEIGHT == nao.HEAD_YAW_HEIGHT == 0.4596
    assert demo.CAMERA_IN_HEAD == nao.CAMERA_TOP_POSITION and demo.CAMERA_PITCH == 0.0209
    with pytest.raises(ValueError, match="n_frames"):
        demo.frames_demo(n_frames=1)
