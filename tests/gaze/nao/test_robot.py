"""NAO in primitive shapes for PyBullet (hri_workbench.gaze.nao.robot): the documented figures,
the head's sign conventions, the camera model and its agreement with the rendered image."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from hri_workbench.gaze.nao import robot as nao
from hri_workbench.gaze.nao.robot import NaoRobot

HEAD_POSES = [(0.0, 0.0), (0.7, 0.3), (-1.2, -0.5), (2.0, 0.5149), (-0.4, -0.672)]


@pytest.fixture
def robot(client):
    return NaoRobot(client)


def _joint(robot, name):
    return p.getJointInfo(robot.body_id, robot.joint_index[name], physicsClientId=robot.client_id)


def _link_frame(robot, name):
    s = p.getLinkState(
        robot.body_id, robot.link_index[name], computeForwardKinematics=True,
        physicsClientId=robot.client_id,
    )  # fmt: skip
    return np.array(s[4]), np.array(p.getMatrixFromQuaternion(s[5])).reshape(3, 3)


def _add_sphere(client, position, radius, rgba):
    shape = p.createVisualShape(
        p.GEOM_SPHERE, radius=radius, rgbaColor=rgba, physicsClientId=client
    )
    return p.createMultiBody(0, -1, shape, basePosition=list(position), physicsClientId=client)


# --- the URDF and the documented figures --------------------------------------------------------
def test_head_joints_have_the_documented_limits_velocities_and_axes(robot):
    # getJointInfo: [2] type, [8] lower, [9] upper, [11] max velocity, [13] axis
    yaw, pitch = _joint(robot, "HeadYaw"), _joint(robot, "HeadPitch")
    assert yaw[2] == pitch[2] == p.JOINT_REVOLUTE
    np.testing.assert_allclose([yaw[8], yaw[9], yaw[11]], [-2.0857, 2.0857, 8.27], atol=1e-9)
    np.testing.assert_allclose([pitch[8], pitch[9], pitch[11]], [-0.6720, 0.5149, 7.19], atol=1e-9)
    np.testing.assert_allclose(yaw[13], [0, 0, 1])
    np.testing.assert_allclose(pitch[13], [0, 1, 0])
    assert nao.HEAD_YAW_LIMITS == (-2.0857, 2.0857) and nao.HEAD_PITCH_LIMITS == (-0.6720, 0.5149)


def test_head_yaw_axis_is_0_4596_m_above_the_soles_and_nao_is_0_574_m_tall(client):
    robot = NaoRobot(client, base_position=(1.0, -2.0, 0.0))
    neck, _ = _link_frame(robot, "Neck")  # the HeadYaw joint frame
    np.testing.assert_allclose(neck, [1.0, -2.0, 0.4596], atol=1e-6)
    boxes = [p.getAABB(robot.body_id, link, physicsClientId=client) for link in range(-1, 8)]
    lo, hi = np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)
    assert abs(lo[2]) < 3e-3 and abs(hi[2] - 0.574) < 3e-3  # soles on the floor, head's top


def test_camera_and_microphones_sit_at_their_documented_places(robot):
    for yaw, pitch in HEAD_POSES:
        robot.set_head(yaw, pitch)
        head_pos, head_rot = _link_frame(robot, "Head")
        pos, rot = robot.camera_pose()
        np.testing.assert_allclose(pos, head_pos + head_rot @ [0.05871, 0.0, 0.06364], atol=1e-6)
        mics = robot.microphone_positions()
        assert mics.shape == (4, 3)
        for mic, name in zip(mics, ("front", "rear", "left", "right"), strict=True):
            np.testing.assert_allclose(mic, head_pos + head_rot @ nao.MICROPHONES[name], atol=1e-6)
        # the optical frame is orthonormal and right-handed: right × down = forward
        np.testing.assert_allclose(rot.T @ rot, np.eye(3), atol=1e-6)
        np.testing.assert_allclose(np.cross(rot[:, 0], rot[:, 1]), rot[:, 2], atol=1e-6)
    robot.set_head(0.0, 0.0)
    pos, rot = robot.camera_pose()
    np.testing.assert_allclose(pos, [0.05871, 0.0, 0.4596 + 0.06364], atol=1e-6)
    pitch = 0.0209  # the camera looks slightly down, its right is the robot's right (−y)
    np.testing.assert_allclose(rot[:, 2], [math.cos(pitch), 0.0, -math.sin(pitch)], atol=1e-6)
    np.testing.assert_allclose(rot[:, 0], [0.0, -1.0, 0.0], atol=1e-6)
    mics = robot.microphone_positions()
    assert mics[2, 1] > 0.05 and mics[3, 1] < -0.05 and mics[0, 0] > mics[1, 0]


# --- head conventions ---------------------------------------------------------------------------
def test_positive_yaw_turns_the_camera_left_and_positive_pitch_tilts_it_down(robot):
    robot.set_head(0.0, 0.0)
    forward0 = robot.camera_pose()[1][:, 2]
    robot.set_head(0.5, 0.0)
    forward = robot.camera_pose()[1][:, 2]
    assert forward[1] > 0.4 and math.isclose(math.atan2(forward[1], forward[0]), 0.5, abs_tol=1e-6)
    robot.set_head(0.0, 0.4)
    forward = robot.camera_pose()[1][:, 2]
    assert forward[2] < forward0[2] - 0.3 and abs(forward[1]) < 1e-9
    # elevation of the optical axis: −(HeadPitch + the camera's own 0.0209 rad)
    assert math.isclose(math.asin(forward[2]), -(0.4 + 0.0209), abs_tol=1e-6)
    robot.set_head(0.0, -0.4)
    assert robot.camera_pose()[1][2, 2] > forward0[2] + 0.3


def test_set_head_clips_to_the_joint_limits(robot):
    assert robot.set_head(3.0, 1.0) == pytest.approx((2.0857, 0.5149))
    assert robot.head_angles() == pytest.approx((2.0857, 0.5149))
    assert robot.set_head(-9.0, -2.0) == pytest.approx((-2.0857, -0.6720))
    assert robot.head_angles() == pytest.approx((-2.0857, -0.6720))
    assert robot.set_head(0.3, -0.2) == pytest.approx((0.3, -0.2))
    assert robot.head_angles() == pytest.approx((0.3, -0.2))
    with pytest.raises(ValueError, match="pitch"):
        robot.set_head(0.0, float("nan"))


# --- camera model -------------------------------------------------------------------------------
@pytest.mark.parametrize("head", HEAD_POSES)
def test_a_point_on_the_optical_axis_projects_to_the_image_centre(robot, head):
    robot.set_head(*head)
    pos, rot = robot.camera_pose()
    pixels, depth = robot.project((pos + 2.0 * rot[:, 2])[None])
    np.testing.assert_allclose(pixels[0], [320.0, 240.0], atol=0.5)
    np.testing.assert_allclose(depth, [2.0], atol=1e-6)
    assert robot.in_image(pixels, depth).tolist() == [True]


def test_project_follows_the_field_of_view_and_image_axes(robot):
    robot.set_head(0.3, 0.1)
    pos, rot = robot.camera_pose()
    f = 240.0 / math.tan(math.radians(47.6 / 2))
    cam = np.array([[0.5, 0.0, 2.0], [0.0, 0.25, 1.0], [-1.0, -0.5, 4.0]])  # right, down, fwd
    pixels, depth = robot.project(pos + cam @ rot.T)
    np.testing.assert_allclose(depth, cam[:, 2], atol=1e-9)
    np.testing.assert_allclose(pixels, [320.0, 240.0] + f * cam[:, :2] / cam[:, 2:], atol=1e-6)
    # the vertical field is 47.6°; the horizontal one 60.9° up to 0.02°
    half_h, half_w = math.radians(47.6 / 2), math.radians(60.9 / 2)
    edges = np.array([
        [0, math.tan(half_h - 1e-3), 1], [0, math.tan(half_h + 1e-3), 1],
        [math.tan(half_w - 1e-3), 0, 1], [math.tan(half_w + 1e-3), 0, 1],
        [-math.tan(half_w - 1e-3), 0, 1], [-math.tan(half_w + 1e-3), 0, 1],
    ])  # fmt: skip
    pixels, depth = robot.project(pos + edges @ rot.T)
    assert robot.in_image(pixels, depth).tolist() == [True, False, True, False, True, False]


def test_points_behind_the_camera_have_negative_depth_and_are_not_in_the_image(robot):
    for head in HEAD_POSES:
        robot.set_head(*head)
        pos, rot = robot.camera_pose()
        behind = pos - np.outer([0.5, 1.0, 3.0], rot[:, 2]) + [0.0, 0.0, 0.01]
        pixels, depth = robot.project(behind)
        assert np.all(depth < 0)
        assert not robot.in_image(pixels, depth).any()
        assert robot.in_image(*robot.project(pos + np.outer([0.5, 1.0, 3.0], rot[:, 2]))).all()


def test_rendered_sphere_appears_where_project_puts_it(client, robot):
    wall = p.createVisualShape(p.GEOM_BOX, halfExtents=[0.05, 40, 40],
                               rgbaColor=[0.05, 0.05, 0.05, 1], physicsClientId=client)  # fmt: skip
    p.createMultiBody(0, -1, wall, basePosition=[6.0, 0.0, 0.0], physicsClientId=client)
    for (yaw, pitch), target in (((0.0, 0.0), (2.0, 0.4, 0.8)), ((-0.6, 0.3), (1.6, -1.5, 0.2))):
        robot.set_head(yaw, pitch)
        sphere = _add_sphere(client, target, 0.04, [1, 1, 1, 1])
        image = robot.camera_image()
        assert image.shape == (480, 640, 3) and image.dtype == np.uint8
        pixels, depth = robot.project(np.array([target]))
        assert robot.in_image(pixels, depth)[0]
        u, v = pixels[0]
        assert abs(u - 320) > 60 and abs(v - 240) > 40  # off centre: both axes are tested
        brightness = image.astype(int).sum(axis=2)
        rows, cols = np.nonzero(brightness > 0.5 * brightness.max())
        assert 20 < rows.size < 2000  # one small blob, not the background
        assert np.ptp(cols) < 40 and np.ptp(rows) < 40
        # pixel (row i, column j) has its centre at (j + 0.5, i + 0.5); measured within 0.2 px
        assert abs(cols.mean() + 0.5 - u) < 1.0 and abs(rows.mean() + 0.5 - v) < 1.0
        everything = np.nonzero(brightness > 3 * 40)  # the whole sphere, shaded side included
        assert abs(everything[1].mean() + 0.5 - u) < 0.35
        assert abs(everything[0].mean() + 0.5 - v) < 0.35
        p.removeBody(sphere, physicsClientId=client)
    image = robot.camera_image(width=320, height=240)
    assert image.shape == (240, 320, 3) and image.dtype == np.uint8


def test_camera_image_shows_the_scene_in_front_not_the_robots_own_head(client, robot):
    wall = p.createVisualShape(p.GEOM_BOX, halfExtents=[0.05, 40, 40],
                               rgbaColor=[0.0, 0.0, 0.0, 1], physicsClientId=client)  # fmt: skip
    p.createMultiBody(0, -1, wall, basePosition=[6.0, 0.0, 0.0], physicsClientId=client)
    robot.set_head(0.0, 0.0)
    assert robot.camera_image(160, 120).max() < 60  # only the dark wall: no head, eyes or ears


def test_bad_arguments_are_named(robot):
    with pytest.raises(ValueError, match="points"):
        robot.project(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="pixels"):
        robot.in_image(np.zeros((4, 2)), np.zeros(3))
    with pytest.raises(ValueError, match="renderer"):
        robot.camera_image(renderer="vulkan")
    with pytest.raises(ValueError, match="width"):
        robot.camera_image(width=0)
    with pytest.raises(ValueError, match="base_position"):
        NaoRobot(robot.client_id, base_position=(0.0, 0.0))


# --- files ------------------------------------------------------------------------
def test_write_urdf_writes_a_file_that_loads(tmp_path):
    path = nao.write_urdf(tmp_path / "sub" / "nao.urdf")
    assert path == tmp_path / "sub" / "nao.urdf"
    assert path.read_text(encoding="utf-8") == nao.urdf_text()
    assert [q.name for q in path.parent.iterdir()] == ["nao.urdf"]  # no temporary file left
    cid = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(path), useFixedBase=True, physicsClientId=cid)
        names = {p.getJointInfo(body, j, physicsClientId=cid)[1].decode()
                 for j in range(p.getNumJoints(body, physicsClientId=cid))}  # fmt: skip
        assert {"HeadYaw", "HeadPitch", "CameraTop_joint", "MicLeft_joint"} <= names
    finally:
        p.disconnect(cid)


def test_the_camera_image_follows_the_head(client, robot):
    # a red ball 2 m ahead: seen where it projects, gone when the head turns 90° away
    ball = (2.0, 0.0, 0.4596 + 0.06364)
    _add_sphere(client, ball, 0.1, [1, 0, 0, 1])
    robot.set_head(0.0, 0.0)
    ahead = robot.camera_image(160, 120).astype(int)
    red = (ahead[..., 0] > 150) & (ahead[..., 1] < 80) & (ahead[..., 2] < 80)
    rows, cols = np.nonzero(red)
    pixels, _ = robot.project(np.array([ball]), 160, 120)
    u, v = pixels[0]
    assert red.sum() > 20 and abs(cols.mean() + 0.5 - u) < 2 and abs(rows.mean() + 0.5 - v) < 2
    robot.set_head(1.5708, 0.0)
    away = robot.camera_image(160, 120).astype(int)
    assert not ((away[..., 0] > 150) & (away[..., 1] < 80) & (away[..., 2] < 80)).any()
