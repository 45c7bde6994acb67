"""NAO, built from primitive shapes, for a PyBullet scene (the robot of §3.6.2–3.6.3).

The thesis runs its gaze controller on NAO (§3.6.2): a 640 × 480 image from the head's top
camera and the directions of sound sources from the four head microphones, while the policy
turns the head (HeadYaw, HeadPitch). This module generates a URDF of boxes, cylinders and
spheres in NAO's proportions (no meshes: the robot's meshes are not freely licensed) and wraps
it in :class:`NaoRobot`, which sets the head, gives the camera's and microphones' poses in the
world, projects points through the camera and renders its image.

Figures (module constants, metres, radians) are Aldebaran's:

* *Aldebaran, NAO documentation: joints* — HeadYaw ±2.0857 rad at most 8.27 rad/s, HeadPitch
  −0.6720 … 0.5149 rad at most 7.19 rad/s; HeadPitch > 0 tilts the head **down**.
* *Aldebaran, NAO documentation: links* (NAO H25) — NeckOffsetZ 0.1265 above the torso frame,
  HipOffsetZ 0.085, HipOffsetY 0.050, ThighLength 0.100, TibiaLength 0.1029, FootHeight
  0.04519, ShoulderOffsetY 0.098, ShoulderOffsetZ 0.100, UpperArmLength 0.105,
  LowerArmLength 0.05595, HandOffsetX 0.05775; standing height 0.574. The HeadYaw axis is
  0.4596 above the soles when standing (the leg figures add up to 0.33309 below the torso
  frame; we put the torso frame at 0.4596 − 0.1265 = 0.3331).
* *Aldebaran, NAO documentation: video camera* — the top camera at (0.05871, 0, 0.06364) in
  the Head frame, pitched down by 0.0209 rad; 640 × 480 pixels, field of view 60.9° × 47.6°.
* *Aldebaran, NAO documentation: microphones* — in the Head frame: front (0.0489, 0, 0.076),
  rear (−0.046, 0, 0.0814), left (−0.0195, 0.0606, 0.0331), right (−0.0195, −0.0606, 0.0331).

World frame (the scene's contract): robot at the origin, soles on the floor z = 0, the body
facing +x, y to the robot's left, z up. HeadYaw > 0 turns the head to the left (axis +z),
HeadPitch > 0 tilts it down (axis +y: a positive rotation about +y takes +x towards −z).

Camera conventions
------------------
:meth:`NaoRobot.camera_pose` returns the optical frame: the rotation's columns are the
camera's **right, down, forward** axes in the world (the usual computer-vision frame). Image
coordinates are continuous, (0, 0) is the image's top-left *corner*, u grows to the right, v
downwards; the pixel in row i, column j covers [j, j + 1) × [i, i + 1), its centre is
(j + 0.5, i + 0.5), and the optical axis meets the image at its centre (320, 240).

Field of view. 60.9° × 47.6° is not exactly a 4:3 pinhole with square pixels: 320/tan(30.45°)
= 544.34 px but 240/tan(23.8°) = 544.15 px. We keep the vertical figure and square pixels,
which is what ``p.computeProjectionMatrixFOV(47.6, 640/480, …)`` renders: f = 544.15 px on
both axes, so the rendered (and projected) horizontal field is 2·atan(320/f) = 60.917°,
0.017° wider than the documentation's; the difference is at most 0.11 px at the image's side
edges. :meth:`NaoRobot.project` uses the same f, so it agrees with
:meth:`NaoRobot.camera_image`: the projection matrix also moves the principal point by half a
pixel, because PyBullet's tiny renderer samples pixels at their corners, not their centres
(:meth:`NaoRobot.projection_matrix`). Rendered spheres then sit within 0.2 px of their
projected centres (tests/test_nao_robot.py checks 0.35 px).
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path

import numpy as np

from ..._pybullet import pybullet as p

__all__ = [
    "CAMERA_FOV_DEG",
    "CAMERA_TOP_PITCH",
    "CAMERA_TOP_POSITION",
    "HEAD_PITCH_LIMITS",
    "HEAD_PITCH_VELOCITY",
    "HEAD_YAW_HEIGHT",
    "HEAD_YAW_LIMITS",
    "HEAD_YAW_VELOCITY",
    "IMAGE_SIZE",
    "MICROPHONES",
    "MICROPHONE_NAMES",
    "NaoRobot",
    "camera_intrinsics",
    "urdf_text",
    "write_urdf",
]

# --- Aldebaran, NAO documentation: joints -----------------------------------------------------
HEAD_YAW_LIMITS = (-2.0857, 2.0857)  # rad
HEAD_YAW_VELOCITY = 8.27  # rad/s
HEAD_PITCH_LIMITS = (-0.6720, 0.5149)  # rad, > 0 looks down
HEAD_PITCH_VELOCITY = 7.19  # rad/s

# --- Aldebaran, NAO documentation: links (H25) ------------------------------------------------
STANDING_HEIGHT = 0.574
HEAD_YAW_HEIGHT = 0.4596  # HeadYaw axis above the soles, standing
NECK_OFFSET_Z = 0.1265  # HeadYaw above the torso frame
TORSO_HEIGHT = HEAD_YAW_HEIGHT - NECK_OFFSET_Z  # torso frame above the soles, 0.3331
HIP_OFFSET_Y = 0.050
HIP_OFFSET_Z = 0.085
THIGH_LENGTH = 0.100
TIBIA_LENGTH = 0.1029
FOOT_HEIGHT = 0.04519
SHOULDER_OFFSET_Y = 0.098
SHOULDER_OFFSET_Z = 0.100
UPPER_ARM_LENGTH = 0.105
LOWER_ARM_LENGTH = 0.05595
HAND_OFFSET_X = 0.05775

# --- Aldebaran, NAO documentation: video camera -----------------------------------------------
CAMERA_TOP_POSITION = (0.05871, 0.0, 0.06364)  # in the Head frame
CAMERA_TOP_PITCH = 0.0209  # rad, downwards
CAMERA_FOV_DEG = (60.9, 47.6)  # horizontal × vertical
IMAGE_SIZE = (640, 480)  # width × height

# --- Aldebaran, NAO documentation: microphones ------------------------------------------------
MICROPHONE_NAMES = ("front", "rear", "left", "right")
MICROPHONES = {
    "front": (0.0489, 0.0, 0.076),
    "rear": (-0.046, 0.0, 0.0814),
    "left": (-0.0195, 0.0606, 0.0331),
    "right": (-0.0195, -0.0606, 0.0331),
}  # in the Head frame

# --- our choices (no figure in the documentation) ---------------------------------------------
HEAD_RADIUS = 0.055  # the head is a sphere whose top is at the standing height
HEAD_CENTRE_Z = STANDING_HEIGHT - HEAD_YAW_HEIGHT - HEAD_RADIUS  # 0.0594 above HeadYaw
NEAR, FAR = 0.01, 30.0  # clipping planes of the rendered camera, m
# optical frame (right, down, forward) in the camera link's frame (forward x, left y, up z)
_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
_LINK_CAMERA = "CameraTop"
_LINK_MICS = {name: f"Mic{name.capitalize()}" for name in MICROPHONE_NAMES}
_RENDERERS = {"tiny": p.ER_TINY_RENDERER}

_MATERIALS = {
    "nao_white": (0.92, 0.92, 0.90, 1.0),
    "nao_grey": (0.45, 0.45, 0.48, 1.0),
    "nao_orange": (0.95, 0.55, 0.15, 1.0),
    "nao_eye": (0.20, 0.45, 0.95, 1.0),
}


# ------------------------------------------------------------------------------------------------
# URDF
# ------------------------------------------------------------------------------------------------
def _f(x: float) -> str:
    return f"{x:.6g}"


def _v(xs) -> str:
    return " ".join(_f(x) for x in xs)


def _geometry(kind: str, size) -> str:
    if kind == "box":
        return f'<box size="{_v(size)}"/>'
    if kind == "cylinder":
        return f'<cylinder radius="{_f(size[0])}" length="{_f(size[1])}"/>'
    if kind == "sphere":
        return f'<sphere radius="{_f(size)}"/>'
    raise ValueError(f"kind must be box, cylinder or sphere, got {kind!r}")


def _part(kind, size, xyz, material, rpy=(0.0, 0.0, 0.0)) -> str:
    """A visual and the same collision shape (cylinders along the local z)."""
    origin = f'<origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/>'
    geom = _geometry(kind, size)
    return (
        f'    <visual>{origin}<geometry>{geom}</geometry><material name="{material}"/></visual>\n'
        f"    <collision>{origin}<geometry>{geom}</geometry></collision>\n"
    )


def _inertial(mass: float, xyz=(0.0, 0.0, 0.0), i=1e-4) -> str:
    return (
        f'    <inertial><origin xyz="{_v(xyz)}" rpy="0 0 0"/><mass value="{_f(mass)}"/>'
        f'<inertia ixx="{_f(i)}" ixy="0" ixz="0" iyy="{_f(i)}" iyz="0" izz="{_f(i)}"/></inertial>\n'
    )


def _link(name: str, body: str = "", mass: float = 1e-3) -> str:
    return f'  <link name="{name}">\n{_inertial(mass)}{body}  </link>\n'


def _fixed(name, parent, child, xyz, rpy=(0.0, 0.0, 0.0)) -> str:
    return (
        f'  <joint name="{name}" type="fixed"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/></joint>\n'
    )


def _revolute(name, parent, child, xyz, axis, limits, velocity) -> str:
    # the effort is a placeholder: the head is set kinematically (resetJointState)
    return (
        f'  <joint name="{name}" type="revolute"><parent link="{parent}"/>'
        f'<child link="{child}"/><origin xyz="{_v(xyz)}" rpy="0 0 0"/>'
        f'<axis xyz="{_v(axis)}"/><limit lower="{_f(limits[0])}" upper="{_f(limits[1])}" '
        f'effort="1.5" velocity="{_f(velocity)}"/></joint>\n'
    )


def urdf_text() -> str:
    """The URDF of NAO standing, in primitive shapes (see the module's docstring for figures).

    Links: ``base_link`` (the soles' frame, z = 0, with the legs), ``torso`` (the torso frame,
    ``TORSO_HEIGHT`` above the soles, with the trunk and the hanging arms), ``Neck`` on the
    revolute ``HeadYaw`` (axis +z, ``NECK_OFFSET_Z`` above the torso frame), ``Head`` on the
    revolute ``HeadPitch`` (axis +y, at the same point: > 0 looks down), and fixed frames on
    the head: ``CameraTop`` (forward x, left y, up z; pitched down by ``CAMERA_TOP_PITCH``)
    and ``MicFront``, ``MicRear``, ``MicLeft``, ``MicRight``.

    Returns
    -------
    str
        The URDF document.
    """
    legs = ""
    z_hip = TORSO_HEIGHT - HIP_OFFSET_Z
    z_knee = z_hip - THIGH_LENGTH
    for side in (1.0, -1.0):
        y = side * HIP_OFFSET_Y
        legs += _part("box", (0.16, 0.088, FOOT_HEIGHT), (0.02, y, FOOT_HEIGHT / 2), "nao_white")
        legs += _part("cylinder", (0.03, TIBIA_LENGTH), (0.0, y, (FOOT_HEIGHT + z_knee) / 2),
                      "nao_white")  # fmt: skip
        legs += _part("sphere", 0.034, (0.0, y, z_knee), "nao_grey")
        legs += _part("cylinder", (0.036, THIGH_LENGTH), (0.0, y, (z_knee + z_hip) / 2),
                      "nao_white")  # fmt: skip
    legs += _part("box", (0.09, 0.15, 0.06), (0.0, 0.0, z_hip + 0.02), "nao_grey")  # pelvis

    trunk = _part("box", (0.10, 0.15, 0.19), (0.0, 0.0, 0.015), "nao_white")
    trunk += _part("box", (0.01, 0.08, 0.08), (0.053, 0.0, 0.03), "nao_orange")  # chest plate
    z_elbow = SHOULDER_OFFSET_Z - UPPER_ARM_LENGTH
    forearm = LOWER_ARM_LENGTH + HAND_OFFSET_X
    for side in (1.0, -1.0):
        y = side * (SHOULDER_OFFSET_Y + 0.01)
        trunk += _part("sphere", 0.036, (0.0, y, SHOULDER_OFFSET_Z), "nao_grey")
        trunk += _part("cylinder", (0.026, UPPER_ARM_LENGTH),
                       (0.0, y, SHOULDER_OFFSET_Z - UPPER_ARM_LENGTH / 2), "nao_white")  # fmt: skip
        trunk += _part("cylinder", (0.022, forearm), (0.0, y, z_elbow - forearm / 2), "nao_white")

    neck = _part("cylinder", (0.02, 0.04), (0.0, 0.0, 0.0), "nao_grey")
    head = _part("sphere", HEAD_RADIUS, (0.0, 0.0, HEAD_CENTRE_Z), "nao_white")
    for side in (1.0, -1.0):  # ears (the side microphones sit on them), eyes
        head += _part("cylinder", (0.032, 0.024), (-0.0195, side * 0.0485, 0.0331), "nao_grey",
                      rpy=(math.pi / 2, 0.0, 0.0))  # fmt: skip
        head += _part("sphere", 0.011, (0.044, side * 0.031, 0.042), "nao_eye")

    doc = '<?xml version="1.0"?>\n<robot name="nao_primitives">\n'
    doc += "".join(
        f'  <material name="{k}"><color rgba="{_v(c)}"/></material>\n'
        for k, c in _MATERIALS.items()
    )
    doc += _link("base_link", legs, mass=2.0)
    doc += _fixed("TorsoFrame", "base_link", "torso", (0.0, 0.0, TORSO_HEIGHT))
    doc += _link("torso", trunk, mass=1.05)
    doc += _revolute("HeadYaw", "torso", "Neck", (0.0, 0.0, NECK_OFFSET_Z), (0, 0, 1),
                     HEAD_YAW_LIMITS, HEAD_YAW_VELOCITY)  # fmt: skip
    doc += _link("Neck", neck, mass=0.078)
    doc += _revolute("HeadPitch", "Neck", "Head", (0.0, 0.0, 0.0), (0, 1, 0),
                     HEAD_PITCH_LIMITS, HEAD_PITCH_VELOCITY)  # fmt: skip
    doc += _link("Head", head, mass=0.605)
    doc += _fixed("CameraTop_joint", "Head", _LINK_CAMERA, CAMERA_TOP_POSITION,
                  rpy=(0.0, CAMERA_TOP_PITCH, 0.0))  # fmt: skip
    doc += _link(_LINK_CAMERA)
    for name in MICROPHONE_NAMES:
        doc += _fixed(f"{_LINK_MICS[name]}_joint", "Head", _LINK_MICS[name], MICROPHONES[name])
        doc += _link(_LINK_MICS[name])
    return doc + "</robot>\n"


def write_urdf(path) -> Path:
    """Write :func:`urdf_text` to ``path``; returns the path.

    Through a temporary file and ``os.replace``, so a reader never sees half a file.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(urdf_text())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


# ------------------------------------------------------------------------------------------------
# Camera model
# ------------------------------------------------------------------------------------------------
def _check_size(width, height) -> tuple[int, int]:
    w, h = int(width), int(height)
    if w != width or h != height or w <= 0 or h <= 0:
        raise ValueError(f"width and height must be positive integers, got {width!r}, {height!r}")
    return w, h


def camera_intrinsics(width: int = IMAGE_SIZE[0], height: int = IMAGE_SIZE[1]) -> np.ndarray:
    """The pinhole matrix K (3, 3) of the top camera for a ``width`` × ``height`` image.

    Square pixels with the vertical field of view 47.6° (documentation: video camera):
    f = (height / 2) / tan(23.8°) (544.15 px at 640 × 480; the horizontal field is then
    60.917° at 4:3, see the module's docstring), principal point at the image's centre
    (width / 2, height / 2) with (0, 0) the top-left corner of the image.
    """
    w, h = _check_size(width, height)
    f = (h / 2.0) / math.tan(math.radians(CAMERA_FOV_DEG[1]) / 2.0)
    return np.array([[f, 0.0, w / 2.0], [0.0, f, h / 2.0], [0.0, 0.0, 1.0]])


class NaoRobot:
    """NAO (:func:`urdf_text`) loaded with a fixed base into an existing PyBullet client.

    Parameters
    ----------
    client_id : int
        A connected PyBullet client (``p.connect(p.DIRECT)``); the caller disconnects it.
    base_position : sequence of 3 floats
        Where the soles' frame goes in the world (the robot faces +x).

    Attributes
    ----------
    body_id : int
        The robot's body in the client.
    joint_index, link_index : dict
        PyBullet indices by joint and link name (cached at load time).
    """

    def __init__(self, client_id: int, base_position=(0.0, 0.0, 0.0)):
        base = np.asarray(base_position, dtype=np.float64)
        if base.shape != (3,) or not np.all(np.isfinite(base)):
            raise ValueError(f"base_position must be 3 finite numbers, got {base_position!r}")
        if not p.isConnected(physicsClientId=client_id):
            raise ValueError(f"client_id {client_id!r} is not a connected pybullet client")
        self.client_id = int(client_id)
        with tempfile.TemporaryDirectory(prefix="hri_nao_") as d:
            urdf = write_urdf(Path(d) / "nao.urdf")
            self.body_id = p.loadURDF(
                str(urdf), basePosition=base.tolist(), useFixedBase=True,
                physicsClientId=self.client_id,
            )  # fmt: skip
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {"base_link": -1}
        for j in range(p.getNumJoints(self.body_id, physicsClientId=self.client_id)):
            info = p.getJointInfo(self.body_id, j, physicsClientId=self.client_id)
            self.joint_index[info[1].decode()] = j
            self.link_index[info[12].decode()] = j
        self._head = (self.joint_index["HeadYaw"], self.joint_index["HeadPitch"])
        self._camera = self.link_index[_LINK_CAMERA]
        self._mics = [self.link_index[_LINK_MICS[n]] for n in MICROPHONE_NAMES]
        self._limits = np.array([HEAD_YAW_LIMITS, HEAD_PITCH_LIMITS])
        self._projection: dict[tuple[int, int], list[float]] = {}
        self.set_head(0.0, 0.0)

    # --- head -------------------------------------------------------------------------------
    def set_head(self, yaw: float, pitch: float) -> tuple[float, float]:
        """Put the head at (``yaw``, ``pitch``) rad at once, clipped to the joint limits.

        The joints' position motors also target these angles, so that a scene that steps
        the simulation keeps the head there. Returns the angles set (after clipping).
        """
        angles = []
        for name, value, (lo, hi) in zip(("yaw", "pitch"), (yaw, pitch), self._limits, strict=True):
            v = float(value)
            if not math.isfinite(v):
                raise ValueError(f"{name} must be finite, got {value!r}")
            angles.append(float(min(max(v, lo), hi)))
        for j, a in zip(self._head, angles, strict=True):
            p.resetJointState(self.body_id, j, a, 0.0, physicsClientId=self.client_id)
        p.setJointMotorControlArray(
            self.body_id, list(self._head), p.POSITION_CONTROL, targetPositions=angles,
            physicsClientId=self.client_id,
        )  # fmt: skip
        return angles[0], angles[1]

    def head_angles(self) -> tuple[float, float]:
        """The current (HeadYaw, HeadPitch), rad."""
        states = p.getJointStates(self.body_id, list(self._head), physicsClientId=self.client_id)
        return float(states[0][0]), float(states[1][0])

    # --- sensors ----------------------------------------------------------------------------
    def _link_pose(self, link: int) -> tuple[np.ndarray, np.ndarray]:
        state = p.getLinkState(
            self.body_id, link, computeForwardKinematics=True, physicsClientId=self.client_id
        )
        rot = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        return np.array(state[4]), rot

    def camera_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The top camera's optical frame in the world.

        Returns
        -------
        position : ndarray (3,)
            The optical centre.
        rotation : ndarray (3, 3)
            Columns: the camera's right, down and forward (optical axis) unit vectors in the
            world; a world point x is at ``rotation.T @ (x - position)`` in the camera.
        """
        pos, rot = self._link_pose(self._camera)
        return pos, rot @ _OPTICAL

    def microphone_positions(self) -> np.ndarray:
        """World positions (4, 3) of the front, rear, left and right microphones.

        In the order of ``MICROPHONE_NAMES``.
        """
        states = p.getLinkStates(
            self.body_id, self._mics, computeForwardKinematics=True,
            physicsClientId=self.client_id,
        )  # fmt: skip
        return np.array([s[4] for s in states])

    # --- camera model -----------------------------------------------------------------------
    def project(
        self, points, width: int = IMAGE_SIZE[0], height: int = IMAGE_SIZE[1]
    ) -> tuple[np.ndarray, np.ndarray]:
        """Pinhole projection of world ``points`` (N, 3) (or (..., 3)) through the top camera.

        Returns
        -------
        pixels : ndarray (N, 2) float
            Image coordinates (u right, v down, (0, 0) the image's top-left corner; the
            centre of the pixel in row i, column j is (j + 0.5, i + 0.5)), with
            :func:`camera_intrinsics`. Points with depth ≤ 0 get their (mirrored, or
            infinite) projection: mask them with :meth:`in_image`.
        depth : ndarray (N,) float
            Distance along the optical axis, > 0 in front of the camera.
        """
        pts = np.asarray(points, dtype=np.float64)
        if pts.ndim < 1 or pts.shape[-1] != 3:
            raise ValueError(f"points must have shape (N, 3), got {pts.shape}")
        k = camera_intrinsics(width, height)
        pos, rot = self.camera_pose()
        cam = (pts - pos) @ rot  # (..., 3) in (right, down, forward)
        depth = cam[..., 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            u = k[0, 2] + k[0, 0] * cam[..., 0] / depth
            v = k[1, 2] + k[1, 1] * cam[..., 1] / depth
        return np.stack([u, v], axis=-1), depth

    @staticmethod
    def in_image(
        pixels, depth, width: int = IMAGE_SIZE[0], height: int = IMAGE_SIZE[1]
    ) -> np.ndarray:
        """Mask of the projected points that the camera sees.

        Depth > 0 and 0 ≤ u < ``width``, 0 ≤ v < ``height``.
        """
        px = np.asarray(pixels, dtype=np.float64)
        d = np.asarray(depth, dtype=np.float64)
        if px.shape[-1:] != (2,) or px.shape[:-1] != d.shape:
            raise ValueError(
                f"pixels must have shape (N, 2) and depth (N,), got {px.shape} and {d.shape}"
            )
        w, h = _check_size(width, height)
        with np.errstate(invalid="ignore"):
            return (
                (d > 0)
                & (px[..., 0] >= 0) & (px[..., 0] < w)
                & (px[..., 1] >= 0) & (px[..., 1] < h)
            )  # fmt: skip

    def view_matrix(self) -> list[float]:
        """The OpenGL view matrix of the top camera.

        16 floats, column-major, as ``p.getCameraImage`` takes it: eye at the optical centre,
        looking along the optical axis, the image's up = −down.
        """
        pos, rot = self.camera_pose()
        gl = np.column_stack([rot[:, 0], -rot[:, 1], -rot[:, 2]])  # right, up, backwards
        view = np.eye(4)
        view[:3, :3] = gl.T
        view[:3, 3] = -gl.T @ pos
        return view.flatten(order="F").tolist()

    def projection_matrix(
        self, width: int = IMAGE_SIZE[0], height: int = IMAGE_SIZE[1]
    ) -> list[float]:
        """The OpenGL projection matrix of the top camera (16 floats, column-major; cached).

        ``p.computeProjectionMatrixFOV(47.6, width / height, NEAR, FAR)`` — the vertical field
        of the documentation with square pixels (:func:`camera_intrinsics`) — with the
        principal point moved by half a pixel, left and down: the tiny renderer samples the
        pixel in row i, column j at the image point (j, i + 1) instead of its centre
        (j + 0.5, i + 0.5) (measured: without the shift, rendered spheres sit 0.5 px right of
        and 0.5 px above :meth:`project`'s points).
        """
        key = _check_size(width, height)
        if key not in self._projection:
            proj = list(
                p.computeProjectionMatrixFOV(
                    CAMERA_FOV_DEG[1], key[0] / key[1], NEAR, FAR,
                    physicsClientId=self.client_id,
                )
            )  # fmt: skip
            # column-major: [8] is row 0, column 2 and [9] row 1, column 2; the NDC point
            # moves by (−[8], −[9]), i.e. by (−0.5, +0.5) pixel in (u, v)
            proj[8] += 1.0 / key[0]
            proj[9] += 1.0 / key[1]
            self._projection[key] = proj
        return self._projection[key]

    def camera_image(
        self, width: int = IMAGE_SIZE[0], height: int = IMAGE_SIZE[1], renderer: str = "tiny"
    ) -> np.ndarray:
        """The top camera's image, uint8 (``height``, ``width``, 3) RGB, row 0 at the top.

        Rendered by ``p.getCameraImage`` with :meth:`view_matrix` and
        :meth:`projection_matrix`, so that a world point appears where :meth:`project` puts
        it. ``renderer``: only ``"tiny"`` (``p.ER_TINY_RENDERER``, on the CPU; the half-pixel
        shift of :meth:`projection_matrix` is the tiny renderer's). Its background is white.
        """
        if renderer not in _RENDERERS:
            raise ValueError(f"renderer must be one of {sorted(_RENDERERS)}, got {renderer!r}")
        w, h = _check_size(width, height)
        out = p.getCameraImage(
            w, h, viewMatrix=self.view_matrix(), projectionMatrix=self.projection_matrix(w, h),
            renderer=_RENDERERS[renderer], flags=p.ER_NO_SEGMENTATION_MASK,
            physicsClientId=self.client_id,
        )  # fmt: skip
        rgba = np.asarray(out[2], dtype=np.uint8).reshape(h, w, 4)
        return np.ascontiguousarray(rgba[..., :3])
