"""The static pinhole camera of the synthetic videos (hri_workbench.activity.video.camera)."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.activity.video.camera import (
    camera_centre,
    make_camera,
    project,
    scaled_camera,
)


def test_the_optical_axis_meets_the_image_centre_and_the_rotation_is_upright():
    cam = make_camera(size=(320, 240), height=3.0, pitch_deg=25.0, yaw_deg=70.0, position=(1, 2))
    C = camera_centre(cam)
    np.testing.assert_allclose(C, [1.0, 2.0, 3.0], atol=1e-12)
    R = cam["R"]
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    yaw, pitch = np.radians(70.0), np.radians(25.0)
    axis = np.array([np.cos(pitch) * np.cos(yaw), np.cos(pitch) * np.sin(yaw), -np.sin(pitch)])
    uv, z = project(cam, C + 4.0 * axis)
    np.testing.assert_allclose(uv, [160.0, 120.0], atol=1e-9)
    assert z == pytest.approx(4.0)
    # image y points down: a point above the axis is higher in the image; x right of the axis
    up, _ = project(cam, C + 4.0 * axis + [0.0, 0.0, 0.5])
    assert up[1] < 120.0
    right = np.array([np.sin(yaw), -np.cos(yaw), 0.0])
    side, _ = project(cam, C + 4.0 * axis + 0.5 * right)
    assert side[0] > 160.0 and side[1] == pytest.approx(120.0)
    # behind the camera: negative depth
    assert project(cam, C - axis)[1] < 0


def test_the_vertical_field_of_view_spans_the_image_height():
    cam = make_camera(size=(200, 100), pitch_deg=0.0, fov_deg=60.0, height=0.0)
    top = np.array([0.0, 1.0, np.tan(np.radians(30.0))])  # 30° above the axis, 1 m ahead
    uv, _ = project(cam, top)
    np.testing.assert_allclose(uv, [100.0, 0.0], atol=1e-9)


def test_a_scaled_camera_sees_the_same_image_at_another_size():
    cam = make_camera()
    half = scaled_camera(cam, (160, 120))
    X = np.array([[0.5, 5.0, 0.0], [-1.0, 8.0, 1.7]])
    np.testing.assert_allclose(project(half, X)[0], project(cam, X)[0] / 2, atol=1e-9)
    assert half["size"] == (160, 120)


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match=r"size\[1\] must be an integer in \[8, inf\)"):
        make_camera(size=(320, 4))
    with pytest.raises(ValueError, match=r"fov_deg must be a real number in \(0, 170\)"):
        make_camera(fov_deg=180.0)
