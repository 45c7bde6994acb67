"""A small demonstration scene for the viewer (:func:`frames_demo`).

A box robot whose head turns from one person to the other, and two capsule people, who speak one
after the other.

The robot's figures are NAO's (:mod:`.robot`): the HeadYaw axis 0.4596 m above the soles and the
top camera in the head frame (Aldebaran, NAO documentation: joints, video camera).
"""

from __future__ import annotations

import math

import numpy as np

from ..._pybullet import pybullet as p
from ...validation import check_int, check_real
from .robot import CAMERA_TOP_PITCH, CAMERA_TOP_POSITION, HEAD_YAW_HEIGHT
from .scene_frames import CAMERA_FOV_DEG, CAMERA_RANGE, pose_matrix, shapes_from_pybullet

__all__ = ["CAMERA_IN_HEAD", "CAMERA_PITCH", "HEAD_HEIGHT", "camera_pose_from_head", "frames_demo"]

HEAD_HEIGHT = HEAD_YAW_HEIGHT  # HeadYaw axis above the soles
CAMERA_IN_HEAD = CAMERA_TOP_POSITION  # the top camera in the head frame
CAMERA_PITCH = CAMERA_TOP_PITCH  # rad, the top camera looks down by this much

# from the head frame (x forward, y left, z up) to the optical frame (z forward, x right, y down)
_HEAD_TO_OPTICAL = np.array([[0, 0, 1], [-1, 0, 0], [0, -1, 0]], dtype=np.float64)


def camera_pose_from_head(head_pose: np.ndarray) -> np.ndarray:
    """World pose of NAO's top camera's optical frame (+z forward) from the head link's pose."""
    pitch = np.array(
        [
            [math.cos(CAMERA_PITCH), 0, math.sin(CAMERA_PITCH)],
            [0, 1, 0],
            [-math.sin(CAMERA_PITCH), 0, math.cos(CAMERA_PITCH)],
        ]
    )
    local = np.eye(4)
    local[:3, :3] = pitch @ _HEAD_TO_OPTICAL
    local[:3, 3] = CAMERA_IN_HEAD
    return np.asarray(head_pose, dtype=np.float64) @ local


def frames_demo(n_frames: int = 24, dt: float = 0.25) -> list[dict]:
    """A short scene of a box robot and two people, built in a DIRECT pybullet client.

    The robot's head sphere turns from one person to the other; the two capsule people speak one
    after the other.

    Parameters
    ----------
    n_frames : int
        Number of frames (at least 2).
    dt : float
        Seconds between frames.

    Returns
    -------
    list of dict
        Scene frames (module notes).
    """
    n_frames = check_int(n_frames, "n_frames", low=2)
    dt = check_real(dt, "dt", low=0.0, low_open=True)
    c = p.connect(p.DIRECT)
    try:
        grey = [0.75, 0.75, 0.78, 1.0]
        torso = p.createVisualShape(
            p.GEOM_BOX,
            halfExtents=[0.05, 0.08, 0.2],
            rgbaColor=grey,
            visualFramePosition=[0, 0, 0.2],
            physicsClientId=c,
        )
        head = p.createVisualShape(
            p.GEOM_SPHERE,
            radius=0.065,
            rgbaColor=grey,
            visualFramePosition=[0, 0, 0.05],
            physicsClientId=c,
        )
        eye = p.createVisualShape(
            p.GEOM_BOX,
            halfExtents=[0.01, 0.04, 0.012],
            rgbaColor=[0.1, 0.3, 0.9, 1],
            physicsClientId=c,
        )
        robot = p.createMultiBody(
            baseMass=0,
            baseVisualShapeIndex=torso,
            basePosition=[0, 0, 0],
            linkMasses=[0.1, 0.01],
            linkCollisionShapeIndices=[-1, -1],
            linkVisualShapeIndices=[head, eye],
            linkPositions=[[0, 0, HEAD_HEIGHT], [0.06, 0, 0.06]],
            linkOrientations=[[0, 0, 0, 1]] * 2,
            linkInertialFramePositions=[[0, 0, 0]] * 2,
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * 2,
            linkParentIndices=[0, 1],
            linkJointTypes=[p.JOINT_REVOLUTE, p.JOINT_FIXED],
            linkJointAxis=[[0, 0, 1]] * 2,
            physicsClientId=c,
        )
        people, heads = [], []
        for (x, y), colour in (
            ((1.6, 0.7), [0.85, 0.35, 0.25, 1]),
            ((2.0, -0.8), [0.3, 0.7, 0.35, 1]),
        ):
            body = p.createVisualShape(
                p.GEOM_CAPSULE, radius=0.18, length=1.1, rgbaColor=colour, physicsClientId=c
            )
            skull = p.createVisualShape(
                p.GEOM_SPHERE,
                radius=0.11,
                rgbaColor=[0.95, 0.8, 0.65, 1],
                visualFramePosition=[0, 0, 0.87],
                physicsClientId=c,
            )
            people.append(
                p.createMultiBody(
                    baseMass=0,
                    baseVisualShapeIndex=body,
                    basePosition=[x, y, 0.73],
                    linkMasses=[0],
                    linkCollisionShapeIndices=[-1],
                    linkVisualShapeIndices=[skull],
                    linkPositions=[[0, 0, 0]],
                    linkOrientations=[[0, 0, 0, 1]],
                    linkInertialFramePositions=[[0, 0, 0]],
                    linkInertialFrameOrientations=[[0, 0, 0, 1]],
                    linkParentIndices=[0],
                    linkJointTypes=[p.JOINT_FIXED],
                    linkJointAxis=[[0, 0, 1]],
                    physicsClientId=c,
                )
            )
            heads.append(np.array([x, y, 0.73 + 0.87]))
        yaws = [math.atan2(h[1], h[0]) for h in heads]
        frames = []
        for k in range(n_frames):
            s = k / (n_frames - 1)
            yaw = yaws[0] + (yaws[1] - yaws[0]) * (0.5 - 0.5 * math.cos(math.pi * s))
            p.resetJointState(robot, 0, yaw, physicsClientId=c)
            state = p.getLinkState(robot, 0, computeForwardKinematics=True, physicsClientId=c)
            cam = camera_pose_from_head(pose_matrix(state[4], state[5]))
            start = cam[:3, 3]
            frames.append(
                {
                    "shapes": shapes_from_pybullet(c, [robot, *people]),
                    "camera": {"pose": cam, "fov_deg": CAMERA_FOV_DEG, "range": CAMERA_RANGE},
                    "gaze": (start, start + CAMERA_RANGE * cam[:3, 2]),
                    "speakers": [heads[0] if s < 0.5 else heads[1]],
                    "time": k * dt,
                }
            )
        return frames
    finally:
        p.disconnect(physicsClientId=c)
