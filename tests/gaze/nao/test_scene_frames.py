"""Scene frames read off pybullet and checked (hri_workbench.gaze.nao.scene_frames)."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from hri_workbench.gaze.nao import scene_frames as sf


def _rot(axis: str, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    m = np.eye(4)
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def _trans(x, y, z) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def test_shapes_from_pybullet_reports_kinds_sizes_and_world_poses(tmp_path):
    obj = tmp_path / "tetra.obj"
    obj.write_text("v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n")
    c = p.connect(p.DIRECT)
    try:
        box_v = p.createVisualShape(
            p.GEOM_BOX, halfExtents=[0.1, 0.2, 0.3], rgbaColor=[1, 0, 0, 1],
            visualFramePosition=[0.01, 0.02, 0.03], physicsClientId=c,
        )  # fmt: skip
        box_c = p.createCollisionShape(
            p.GEOM_BOX, halfExtents=[0.1, 0.2, 0.3], collisionFramePosition=[0.01, 0.02, 0.03],
            physicsClientId=c,
        )  # fmt: skip
        sphere = p.createVisualShape(
            p.GEOM_SPHERE, radius=0.15, rgbaColor=[0, 1, 0, 0.5],
            visualFramePosition=[0, 0, 0.05], physicsClientId=c,
        )  # fmt: skip
        capsule = p.createVisualShape(
            p.GEOM_CAPSULE, radius=0.05, length=0.4, rgbaColor=[0, 0, 1, 1], physicsClientId=c
        )
        cylinder = p.createVisualShape(p.GEOM_CYLINDER, radius=0.07, length=0.3, physicsClientId=c)
        mesh = p.createVisualShape(p.GEOM_MESH, fileName=str(obj), physicsClientId=c)
        yaw = 0.5
        body = p.createMultiBody(
            baseMass=1.0, baseCollisionShapeIndex=box_c, baseVisualShapeIndex=box_v,
            basePosition=[1, 2, 0.5], baseOrientation=[0, 0, math.sin(yaw / 2), math.cos(yaw / 2)],
            baseInertialFramePosition=[0.05, -0.02, 0.0],  # the base's COM is not its frame
            linkMasses=[1, 1, 1, 1], linkCollisionShapeIndices=[-1] * 4,
            linkVisualShapeIndices=[sphere, capsule, cylinder, mesh],
            linkPositions=[[0, 0, 0.8], [0.3, 0, 0], [0, 0.4, 0], [0, 0, -0.2]],
            linkOrientations=[[0, 0, 0, 1], [math.sin(math.pi / 4), 0, 0, math.cos(math.pi / 4)],
                              [0, 0, 0, 1], [0, 0, 0, 1]],
            linkInertialFramePositions=[[0, 0, 0]] * 4,
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * 4, linkParentIndices=[0, 0, 0, 0],
            linkJointTypes=[p.JOINT_REVOLUTE, p.JOINT_FIXED, p.JOINT_FIXED, p.JOINT_FIXED],
            linkJointAxis=[[0, 0, 1]] * 4, physicsClientId=c,
        )  # fmt: skip
        p.resetJointState(body, 0, 0.3, physicsClientId=c)
        shapes = sf.shapes_from_pybullet(c, [body])
        aabb = p.getAABB(body, -1, physicsClientId=c)
    finally:
        p.disconnect(c)
    by_name = {s["name"]: s for s in shapes}
    assert set(by_name) == {f"body{body}/link{l}/0" for l in (-1, 0, 1, 2, 3)}  # noqa: E741
    base = _trans(1, 2, 0.5) @ _rot("z", yaw)

    box = by_name[f"body{body}/link-1/0"]
    assert box["kind"] == "box"
    np.testing.assert_allclose(box["size"], [0.2, 0.4, 0.6])  # full extents
    np.testing.assert_allclose(box["rgba"], [1, 0, 0, 1])
    np.testing.assert_allclose(box["pose"], base @ _trans(0.01, 0.02, 0.03), atol=1e-6)
    # the collision box placed at the same frame: pybullet's own AABB is centred on our pose
    np.testing.assert_allclose(box["pose"][:3, 3], np.mean(aabb, axis=0), atol=1e-6)

    ball = by_name[f"body{body}/link0/0"]
    assert ball["kind"] == "sphere"
    np.testing.assert_allclose(ball["size"], [0.15])
    np.testing.assert_allclose(ball["rgba"], [0, 1, 0, 0.5])
    expected = base @ _trans(0, 0, 0.8) @ _rot("z", 0.3) @ _trans(0, 0, 0.05)
    np.testing.assert_allclose(ball["pose"], expected, atol=1e-6)

    cap = by_name[f"body{body}/link1/0"]
    assert cap["kind"] == "capsule"
    np.testing.assert_allclose(cap["size"], [0.05, 0.4])  # radius, length
    np.testing.assert_allclose(cap["pose"], base @ _trans(0.3, 0, 0) @ _rot("x", math.pi / 2),
                               atol=1e-6)  # fmt: skip

    cyl = by_name[f"body{body}/link2/0"]
    assert cyl["kind"] == "cylinder"
    np.testing.assert_allclose(cyl["size"], [0.07, 0.3])
    np.testing.assert_allclose(cyl["pose"], base @ _trans(0, 0.4, 0), atol=1e-6)

    assert by_name[f"body{body}/link3/0"]["kind"] == "mesh-skip"


def test_shapes_from_pybullet_names_the_bad_argument():
    c = p.connect(p.DIRECT)
    try:
        with pytest.raises(ValueError, match="body_ids: no body 7"):
            sf.shapes_from_pybullet(c, [7])
    finally:
        p.disconnect(c)
    with pytest.raises(ValueError, match="client_id"):
        sf.shapes_from_pybullet(c, [])  # disconnected


def test_frames_are_checked_and_errors_name_the_bad_entry():
    box = {"name": "a", "kind": "box", "size": [1, 1, 1], "rgba": [1, 1, 1, 1], "pose": np.eye(3)}
    with pytest.raises(ValueError, match=r"frame\['shapes'\]\[0\]\['pose'\]"):
        sf.check_frame({"shapes": [box]})
    with pytest.raises(ValueError, match=r"frame\['shapes'\]\[0\]\['kind'\]"):
        sf.check_frame({"shapes": [{**box, "kind": "torus", "pose": np.eye(4)}]})
    with pytest.raises(ValueError, match=r"frame\['shapes'\]\[0\]\['size'\]"):
        sf.check_frame({"shapes": [{**box, "size": [1, 1], "pose": np.eye(4)}]})
    with pytest.raises(ValueError, match=r"frame\['gaze'\]\[1\]"):
        sf.check_frame({"gaze": ((0, 0, 0), (1, 2))})
    with pytest.raises(ValueError, match=r"frames\[2\] has no 'time'"):
        sf.check_frame({}, "frames[2]", need_time=True)
    checked = sf.check_frame({"shapes": [{**box, "name": "/a/b/", "pose": np.eye(4)}]})
    assert checked["shapes"][0]["name"] == "a/b" and checked["camera"] is None


def test_the_frustum_and_the_gaze_ray_are_scaled_unit_shapes():
    camera = {"pose": _trans(1, 2, 3), "fov_deg": (90.0, 60.0), "range": 2.0}
    m = sf.frustum_matrix(camera)
    np.testing.assert_allclose(
        m @ [1, 1, 1, 1], [1 + 2.0, 2 + 2 * math.tan(math.radians(30)), 5, 1]
    )
    ray = sf.gaze_matrix(np.array([0.0, 0.0, 1.0]), np.array([0.0, 3.0, 1.0]))
    np.testing.assert_allclose(ray @ [1, 0, 0, 1], [0, 3, 1, 1], atol=1e-12)
    rigid, scale = sf.split_scale(ray)
    assert scale[0] == pytest.approx(3.0)
    np.testing.assert_allclose(rigid[:3, :3] @ rigid[:3, :3].T, np.eye(3), atol=1e-12)
    assert sf.gaze_matrix(np.ones(3), np.ones(3)) is None  # a zero-length ray is not drawn
