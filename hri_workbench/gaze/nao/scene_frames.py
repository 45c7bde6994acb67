"""Scene frames: the plain data that the meshcat viewer draws (:mod:`.viewer`).

Read off a pybullet client (:func:`shapes_from_pybullet`) and checked (:func:`check_frame`).

The viewer knows nothing of the robot or the people: any simulation can produce frames::

    frame = {
        "shapes": [{"name": "body0/link-1/0", "kind": "box", "size": [0.2, 0.3, 0.4],
                    "rgba": [0.8, 0.8, 0.8, 1.0], "pose": <4x4 world matrix>}, ...],
        "camera": {"pose": <4x4>, "fov_deg": (60.9, 47.6), "range": 3.5},   # or None
        "gaze": ((x0, y0, z0), (x1, y1, z1)),                                # or None
        "speakers": [(x, y, z), ...],          # heads of the people who speak
        "time": 0.3,                           # seconds (needed to record an animation)
    }

Conventions
-----------
World frame of the NAO contract: metres, z up, the robot at the origin facing +x. A shape's
``pose`` maps its *geometry frame* to the world: a box is centred on it with its extents along
the local axes, a capsule or cylinder is centred on it with its axis along the local **z** axis
(pybullet's convention, which the viewer turns into meshcat's y-axis cylinders). The camera
``pose`` maps the *optical frame* to the world, with OpenCV's axes: **+z forward** along the
optical axis, +x to the image's right, +y to the image's bottom. ``fov_deg`` is the (horizontal,
vertical) field of view, 60.9° × 47.6° for NAO's camera (Aldebaran, NAO documentation: video
camera); the frustum is drawn as a line pyramid ``range`` metres deep
(:func:`frustum_matrix`), the gaze ray as a unit segment stretched from start to end
(:func:`gaze_matrix`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from ..._pybullet import pybullet as p
from .robot import CAMERA_FOV_DEG

__all__ = [
    "CAMERA_FOV_DEG",
    "CAMERA_RANGE",
    "KINDS",
    "check_frame",
    "check_point",
    "frustum_matrix",
    "gaze_matrix",
    "pose_matrix",
    "shapes_from_pybullet",
    "split_scale",
]

CAMERA_RANGE = 3.5  # metres of frustum drawn (people stand 1–3 m from NAO, §3.6.3)
KINDS = ("box", "sphere", "capsule", "cylinder", "mesh-skip")
# pybullet's geometry types that the viewer draws; any other is a "mesh-skip"
_GEOM_KIND = {
    p.GEOM_SPHERE: "sphere",
    p.GEOM_BOX: "box",
    p.GEOM_CYLINDER: "cylinder",
    p.GEOM_CAPSULE: "capsule",
}
_SIZES = {"box": 3, "sphere": 1, "capsule": 2, "cylinder": 2}  # numbers in a shape's "size"


# --------------------------------------------------------------------------------------------
# Scene frames from pybullet
# --------------------------------------------------------------------------------------------


def pose_matrix(position, orientation) -> np.ndarray:
    """The 4 × 4 matrix of a pybullet position and quaternion."""
    t = np.eye(4)
    t[:3, :3] = np.asarray(p.getMatrixFromQuaternion(orientation), dtype=np.float64).reshape(3, 3)
    t[:3, 3] = position
    return t


def shapes_from_pybullet(client_id: int, body_ids: Iterable[int]) -> list[dict]:
    """The visual shapes of pybullet bodies, as the ``"shapes"`` of a scene frame.

    Parameters
    ----------
    client_id : int
        A connected pybullet client (``p.connect(p.DIRECT)``).
    body_ids : iterable of int
        The bodies to read.

    Returns
    -------
    list of dict
        One dict per visual shape, in ``p.getVisualShapeData`` order: ``name``
        ``f"body{b}/link{l}/{i}"`` (``l = -1`` for the base, ``i`` the shape's rank within its
        link), ``kind`` one of :data:`KINDS` (``"mesh-skip"`` for meshes, planes and any other
        geometry the viewer does not draw), ``size`` (box: full extents ``[x, y, z]``; sphere:
        ``[radius]``; capsule and cylinder: ``[radius, length]``, the length between the centres
        of a capsule's end spheres; mesh: the mesh scale), ``rgba`` and ``pose``, the 4 × 4
        world matrix of the geometry frame.

    Notes
    -----
    pybullet reports a visual frame relative to the URDF *link* frame (pybullet quickstart
    guide, ``getVisualShapeData``). A link's frame is ``getLinkState``'s
    ``worldLinkFramePosition/Orientation``; the base's is ``getBasePositionAndOrientation``,
    which gives the base's inertial frame, times the inverse of its local inertial frame
    (``getDynamicsInfo``). Box dimensions come as full extents and capsule or cylinder ones as
    ``(length, radius)``; both were checked against ``getAABB`` of collision shapes placed at
    the same frames.
    """
    if not isinstance(client_id, (int, np.integer)) or not p.isConnected(
        physicsClientId=int(client_id)
    ):
        raise ValueError(f"client_id {client_id!r} is not a connected pybullet client")
    client_id = int(client_id)
    try:
        bodies = [int(b) for b in body_ids]
    except TypeError as exc:
        raise TypeError(f"body_ids must be an iterable of ints, got {body_ids!r}") from exc
    known = {
        p.getBodyUniqueId(i, physicsClientId=client_id)
        for i in range(p.getNumBodies(physicsClientId=client_id))
    }
    shapes = []
    for b in bodies:
        if b not in known:
            raise ValueError(f"body_ids: no body {b} in pybullet client {client_id}")
        link_frames: dict[int, np.ndarray] = {}
        rank: dict[int, int] = {}
        for data in p.getVisualShapeData(b, physicsClientId=client_id):
            link, geom, dims = int(data[1]), int(data[2]), [float(d) for d in data[3]]
            if link not in link_frames:
                if link == -1:
                    pos, orn = p.getBasePositionAndOrientation(b, physicsClientId=client_id)
                    info = p.getDynamicsInfo(b, -1, physicsClientId=client_id)
                    inertial = pose_matrix(info[3], info[4])
                    link_frames[link] = pose_matrix(pos, orn) @ np.linalg.inv(inertial)
                else:
                    state = p.getLinkState(
                        b, link, computeForwardKinematics=True, physicsClientId=client_id
                    )
                    link_frames[link] = pose_matrix(state[4], state[5])
            i = rank.get(link, 0)
            rank[link] = i + 1
            kind = _GEOM_KIND.get(geom, "mesh-skip")
            if kind == "box":
                size = dims[:3]
            elif kind == "sphere":
                size = dims[:1]
            elif kind in ("capsule", "cylinder"):
                size = [dims[1], dims[0]]
            else:
                size = dims[:3]
            shapes.append(
                {
                    "name": f"body{b}/link{link}/{i}",
                    "kind": kind,
                    "size": size,
                    "rgba": [float(c) for c in data[7]],
                    "pose": link_frames[link] @ pose_matrix(data[5], data[6]),
                }
            )
    return shapes


# --------------------------------------------------------------------------------------------
# Checking scene frames
# --------------------------------------------------------------------------------------------


def check_point(value, where: str) -> np.ndarray:
    """``value`` as 3 finite coordinates; the error names ``where``."""
    v = np.asarray(value, dtype=np.float64)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{where} must be 3 finite coordinates, got {value!r}")
    return v


def _rigid(value, where: str) -> np.ndarray:
    m = np.asarray(value, dtype=np.float64)
    if m.shape != (4, 4) or not np.all(np.isfinite(m)):
        raise ValueError(f"{where} must be a finite 4x4 matrix, got shape {m.shape}")
    r = m[:3, :3]
    if not np.allclose(r @ r.T, np.eye(3), atol=1e-5) or np.linalg.det(r) < 0:
        raise ValueError(f"{where}: the rotation block is not a rotation matrix")
    if not np.allclose(m[3], [0, 0, 0, 1]):
        raise ValueError(f"{where}: the last row must be [0, 0, 0, 1]")
    return m


def _check_shape(shape, where: str) -> dict:
    if not isinstance(shape, dict):
        raise TypeError(f"{where} must be a dict, got {type(shape).__name__}")
    for key in ("name", "kind", "size", "rgba", "pose"):
        if key not in shape:
            raise ValueError(f"{where} has no {key!r}")
    name, kind = shape["name"], shape["kind"]
    if not isinstance(name, str) or not name.strip("/"):
        raise ValueError(f"{where}['name'] must be a non-empty string, got {name!r}")
    if kind not in KINDS:
        raise ValueError(f"{where}['kind'] must be one of {KINDS}, got {kind!r}")
    size = [float(s) for s in np.atleast_1d(np.asarray(shape["size"], dtype=np.float64))]
    need = _SIZES.get(kind, 0)
    if kind != "mesh-skip" and (len(size) != need or min(size) <= 0):
        raise ValueError(f"{where}['size'] must be {need} positive numbers for a {kind}: {size}")
    rgba = [float(c) for c in np.asarray(shape["rgba"], dtype=np.float64).ravel()]
    if len(rgba) != 4 or not all(0.0 <= c <= 1.0 for c in rgba):
        raise ValueError(f"{where}['rgba'] must be 4 numbers in [0, 1], got {shape['rgba']!r}")
    return {
        "name": name.strip("/"),
        "kind": kind,
        "size": size,
        "rgba": rgba,
        "pose": _rigid(shape["pose"], f"{where}['pose']"),
    }


def check_frame(frame, where: str = "frame", need_time: bool = False) -> dict:
    """A validated copy of a scene frame (module docstring), with its defaults filled in.

    Parameters
    ----------
    frame : dict
    where : str
        How errors name the frame (``"frames[3]"``).
    need_time : bool
        Refuse a frame without ``"time"``.

    Returns
    -------
    dict
        ``shapes`` (checked, names stripped of slashes), ``camera`` (None or pose, fov_deg,
        range), ``gaze`` (None or two points), ``speakers`` (points) and ``time`` (None or a
        float).

    Raises
    ------
    TypeError, ValueError
        Naming the bad entry, e.g. ``frame['shapes'][0]['pose']``.
    """
    if not isinstance(frame, dict):
        raise TypeError(f"{where} must be a dict, got {type(frame).__name__}")
    shapes = [
        _check_shape(s, f"{where}['shapes'][{i}]") for i, s in enumerate(frame.get("shapes", []))
    ]
    names = [s["name"] for s in shapes]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise ValueError(f"{where}['shapes']: repeated names {dup}")
    camera = frame.get("camera")
    if camera is not None:
        if not isinstance(camera, dict) or "pose" not in camera:
            raise ValueError(f"{where}['camera'] must be None or a dict with a 'pose'")
        fov = np.asarray(camera.get("fov_deg", CAMERA_FOV_DEG), dtype=np.float64)
        if fov.shape != (2,) or not np.all((fov > 0) & (fov < 180)):
            raise ValueError(f"{where}['camera']['fov_deg'] must be 2 angles in (0, 180) degrees")
        rng = float(camera.get("range", CAMERA_RANGE))
        if not rng > 0:
            raise ValueError(f"{where}['camera']['range'] must be positive, got {rng}")
        camera = {
            "pose": _rigid(camera["pose"], f"{where}['camera']['pose']"),
            "fov_deg": (float(fov[0]), float(fov[1])),
            "range": rng,
        }
    gaze = frame.get("gaze")
    if gaze is not None:
        if len(gaze) != 2:
            raise ValueError(f"{where}['gaze'] must be None or (start xyz, end xyz)")
        gaze = (
            check_point(gaze[0], f"{where}['gaze'][0]"),
            check_point(gaze[1], f"{where}['gaze'][1]"),
        )
    speakers = [
        check_point(s, f"{where}['speakers'][{i}]")
        for i, s in enumerate(frame.get("speakers", []) or [])
    ]
    t = frame.get("time")
    if t is None:
        if need_time:
            raise ValueError(f"{where} has no 'time'")
    else:
        t = float(t)
        if not math.isfinite(t):
            raise ValueError(f"{where}['time'] must be finite, got {t}")
    return {"shapes": shapes, "camera": camera, "gaze": gaze, "speakers": speakers, "time": t}


def frustum_matrix(camera: dict) -> np.ndarray:
    """The camera pose times the scale that turns the unit pyramid into the frustum."""
    h, v = (math.tan(math.radians(a) / 2.0) for a in camera["fov_deg"])
    r = camera["range"]
    return camera["pose"] @ np.diag([r * h, r * v, r, 1.0])


def gaze_matrix(start: np.ndarray, end: np.ndarray) -> np.ndarray | None:
    """Maps the unit segment (0,0,0)–(1,0,0) onto start–end (None for a zero-length ray)."""
    d = end - start
    length = float(np.linalg.norm(d))
    if length < 1e-9:
        return None
    x = d / length
    helper = np.array([0.0, 0.0, 1.0]) if abs(x[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    y = np.cross(helper, x)
    y /= np.linalg.norm(y)
    z = np.cross(x, y)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x * length, y, z, start
    return m


def split_scale(m: np.ndarray) -> tuple[np.ndarray, list[float]]:
    """(rigid transform, scale) of a matrix R·diag(s) + t, R a rotation, s > 0."""
    s = np.linalg.norm(m[:3, :3], axis=0)
    rigid = m.copy()
    rigid[:3, :3] = m[:3, :3] / s
    return rigid, [float(v) for v in s]
