"""Synthetic collective-activity videos — the data sets of thesis §2.7, made up.

The Collective Activity data sets (dataset *A*, Choi et al. [25]; dataset *B*, Choi and Savarese
[22]; *A'*, *A* with one dominant activity per frame) cannot be fetched here, so this module
stages their activities with the articulated people of :mod:`hri_workbench.data.humanoid` in
front of a static camera, and annotates them as the real sets are annotated: a box, an activity,
a discrete pose and a group per person, on every 10th frame for *A* and every 3rd for *A'* and
*B*. It also gives what the thesis measures from the images: ground positions (the
"projection-free 3D positions" of Fig. 2.2, exact here) and point trajectories (the dense tracks
of §2.6, Fig. 2.4: points fixed on the bodies' surfaces, projected every frame).

The choreography puts in the cues the thesis names (§2.1: inter-person distance, relative pose,
motion):

=================  =============================================================================
activity           staging (speeds in m/s, distances in m)
=================  =============================================================================
crossing (A)       a loose cluster walking across the view, side to side along a line
                   (x = ∓7.5 → ±7.5, lane y in the ground region, ±1 m of drift), 1.2–1.6 m/s,
                   seen from the side; the group comes back later along another lane
waiting (A)        standing loosely (≥ 0.7 apart) in a disc, all facing one direction
                   (±0.15 rad each, slow ±0.12 rad fidgets), small sways (2–3 cm) and an
                   occasional 0.15 m weight-shift step; idle arm postures
queueing (A, B)    a single-file line, all facing its front, gaps 0.6–1.0; every 4–8 s the queue
                   shuffles forward by 0.3–0.6 as a wave from the front (0.4 s per person)
walking (A)        side-by-side pairs (0.6–0.75 apart, rows 0.9–1.3 behind each other) walking
                   1.0–1.4 m/s along curved paths mostly towards or away from the camera (from
                   under the camera to a far side exit, or back)
talking (A, B)     standing on a circle facing its centre (radius 0.55–0.75 + 0.1 per person
                   over 3; two people face to face 1.0–1.3 apart), one speaker at a time
                   (turns of 2–5 s) gesturing with both arms, the others looking at the speaker
gathering (B)      walking in from 3–5 around a meeting point (0–2 s delays), 1.0–1.4 m/s, to a
                   circle of radius 0.55–0.8 facing its centre
dismissal (B)      standing close together (radius 0.45–0.65) for 1.5–3 s, then walking outward
                   (±0.3 rad), 1.1–1.6 m/s, 0–1 s apart, until out of the scene
walking together   one row (two rows over three people), 0.6–0.75 apart, 1.0–1.3 m/s along a
(B)                smooth path through waypoints 3.5–5 apart (turns ≤ 0.5 rad; back towards
                   the region's centre, ≤ 0.8 rad, at the edges of the view)
chasing (B)        one or two people running 2.5–3.3 m/s after the others (2.2–2.8 m/s) round a
                   loop of 2.5–3.5 × 1.5–2.0 m semi-axes, the same way, at least 0.9 behind
=================  =============================================================================

Dataset *A* sequences hold 1–3 groups of 2–5 people with different activities (drawn without
replacement); the moving groups enter and leave the view and pass in front of the static ones.
Static groups are placed inside the region, their people at least 1.2 m from other static
groups' (a queue's ground includes its 2 m of advance), and the moving groups' paths keep 0.9 m
from the static groups where they can (20 tries). Dataset *B* sequences hold one group doing
one activity; with probability ½ the activity changes once, between 35 % and 65 % of the
sequence, to one that can follow it (gathering → talking or dismissal, talking → dismissal or
walking together, walking together → talking or chasing, chasing → walking together,
queueing → dismissal or walking together): the people walk from where they are into the new
formation.

Movement is simulated by steering: each behaviour gives every person a target point, a top
speed and a facing per frame, and the person steps towards the target by at most the top speed
times the frame time. The body heading follows the velocity when walking (faster than 0.3 m/s)
and the facing when standing, turning at most 4 rad/s. The walking animation
(:meth:`~hri_workbench.data.humanoid.Humanoid.set_pose`'s ``walk_phase``) advances by π per
step length (0.3 H + 0.09 H·v, clipped to 0.3–0.75 H) of ground walked; its ``stride`` is
v / 1.3 up to 1, plus up to 0.4 when running faster than 1.8 m/s, smoothed over two frames and 0
below 0.15 m/s. Arms swing against the legs when walking, take an idle posture (hanging, hands
joined in front, hands on hips, a phone) when standing, and gesture when talking.

Camera and scene
----------------
The ground region of the activities is x ∈ [−4, 4], y ∈ [3.5, 9.5] (8 × 6 m). A static pinhole
camera stands at (0, 0) at a height of 2.6–3.4 m (uniform per sequence), looks along +y within
±5° of yaw, pitched down by 20–30°, with a 45° vertical field of view and square pixels (the
principal point at the image centre). It sees the region's far end whole and its near corners
not (the view is about ±(0.5 y + 0.7) m wide at depth y), so people walk in and out of view;
with the middle camera (3 m, 25°) a person of 1.72 m is 114 px tall at 3.5 m, 73 px at 6.5 m
and 54 px at 9.5 m in a 320 × 240 image. The camera dict follows the contract: ``K``, ``R``
(world → camera, OpenCV axes x right, y down, z forward), ``t`` (a world point X is at
R X + t) and ``size`` (W, H); image coordinates are continuous with (0, 0) the top-left corner
of the image.

:func:`render` draws the frames with pybullet's TinyRenderer (``p.ER_TINY_RENDERER``, in a DIRECT
client): a paved ground with a road and kerbs behind the region and a building facade 15.5 m
away (procedural textures drawn from the sequence's seed), no shadows, and one
:class:`~hri_workbench.data.humanoid.Humanoid` per person posed frame by frame. The scenery is
drawn once per sequence and the people over it (exactly the whole scene's image: tested), which
makes a 320 × 240 frame cost about 6–10 ms instead of 35 ms. The projection matrix moves the
principal point by half a pixel, as :meth:`hri_workbench.gaze.nao.robot.NaoRobot.projection_matrix`
does, because the tiny renderer samples pixels at a corner, so that the images agree with the
projected boxes and tracks.

Annotations
-----------
*Boxes*: the extent of the person's exact image outline — the body is a union of capsules and
a sphere, i.e. of the convex hulls of spheres, and the outline of a sphere has a closed-form
extent (:func:`_sphere_extents`) — widened by half a pixel (rendered silhouettes lie within a
pixel of it); clipped to the image, and NaN when the person is absent, any part is behind the
camera, or less than 30 % of the unclipped box lies in the image (occlusion by other people
does not remove a box: the real annotations keep occluded people). *Tracks*: ``n_points`` points
per person sampled once on the surfaces of the body's capsules and spheres (area-weighted,
points inside another shape of the same link rejected) and fixed in their links' frames, so
that they move with the limbs; ``track_visible`` is true when the point is in the image, its
surface normal faces the camera (self-occlusion, exact for each convex shape, approximate for
one limb hiding another) and the ray to it does not pass through another person's vertical
cylinder (radius 0.12 H·build, from the floor to H: approximate occlusion between people).
Tracks of absent people (and points behind the camera) are NaN; those of people out of view are
their (outside) projections.
*Pose*: :func:`hri_workbench.activity.labels.pose_bin` of the heading, relative to the viewing
ray from the camera to the person. *Activity*, *pose*, *position*, *heading* and *group* are
defined for every person in the scene (−1 / NaN only when absent: before entering and after
leaving), whether in view or not; a finite box marks the persons in view. Dataset *A'*
(:func:`dominant_sequence`) is an *A* sequence relabelled: everyone present gets the activity
of the largest group in view, and every 3rd frame is annotated.

The kinematics are computed in numpy (:func:`body_frames` repeats the humanoid's forward
kinematics, tested against pybullet), so :func:`simulate` needs no pybullet; :func:`render` does.
Everything here — choreography, kinematics, annotation — is written by hand: no library stages
group activities.
"""

from __future__ import annotations

import dataclasses
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..data import humanoid as _hum
from ..data.cache import cached_arrays
from .labels import ACTIVITIES, POSES, dominant_labels, pose_bin, wrap_angle

__all__ = [
    "ANNOTATION_EVERY",
    "FPS",
    "GENERATOR_VERSION",
    "GROUND_REGION",
    "N_TRACK_POINTS",
    "ActivitySequence",
    "benchmark_render",
    "body_frames",
    "body_landmarks",
    "dominant_sequence",
    "make_camera",
    "make_dataset",
    "project",
    "render",
    "reproject",
    "simulate",
]

#: Version of the generator, part of the cache key: bump it when the output changes.
GENERATOR_VERSION = 1
#: Frames per second of the synthetic videos.
FPS = 10.0
#: The ground region of the activities, (x0, x1, y0, y1) metres.
GROUND_REGION = (-4.0, 4.0, 3.5, 9.5)
#: Annotated frames: every 10th in A, every 3rd in A' and B (thesis §2.7).
ANNOTATION_EVERY = {"A": 10, "A'": 3, "B": 3}
#: Points tracked per person by default.
N_TRACK_POINTS = 32
#: A box is kept when at least this fraction of it lies in the image.
MIN_VISIBLE = 0.3

_X0, _X1, _Y0, _Y1 = GROUND_REGION
_CENTRE = np.array([(_X0 + _X1) / 2, (_Y0 + _Y1) / 2])
_NEAR, _FAR = 0.1, 100.0
_SIDE_EXIT = 7.5  # |x| of the lanes' ends (out of view at the region's depths)
_BOTTOM = 0.5  # y of the entries/exits under the camera (out of view)
_SCENE_BOUNDS = (-7.6, 7.6, 0.0, 13.0)  # dispersing people leave the scene beyond these
_ROAD = (10.8, 13.8)  # y range of the road behind the region
_FACADE = 15.5  # y of the building facade
_QUEUE_ADVANCE = 2.0  # a queue shuffles forward by at most this (metres)


# ------------------------------------------------------------------------------------------------
# the data format


@dataclass
class ActivitySequence:
    """One synthetic video and its annotations (the contract's format).

    T frames, P persons (everyone who appears in the sequence, one column each), S tracked points
    per person. The first fields are the contract's; the fields after ``group`` are the
    simulation's state that :func:`render` and :func:`reproject` need (not part of the contract).

    Attributes
    ----------
    name : str
    dataset : {"A", "A'", "B"}
    frames : ndarray of uint8, shape (T, H, W, 3), or None
        Rendered images (None before :func:`render`).
    camera : dict
        ``K`` (3, 3), ``R`` (3, 3) world → camera, ``t`` (3,), ``size`` (W, H) (module docstring).
    boxes : ndarray of float, shape (T, P, 4)
        [x0, y0, x1, y1] pixels; NaN when absent or out of view.
    activity : ndarray of int, shape (T, P)
        Index into ``ACTIVITIES[dataset]``; −1 when absent.
    pose : ndarray of int, shape (T, P)
        Index into :data:`~hri_workbench.activity.labels.POSES`; −1 when absent.
    position : ndarray of float, shape (T, P, 2)
        Ground (x, y), metres; NaN when absent.
    heading : ndarray of float, shape (T, P)
        Body yaw, radians; NaN when absent.
    tracks : ndarray of float, shape (T, P, S, 2)
        Image positions of points on the bodies; NaN when absent.
    track_visible : ndarray of bool, shape (T, P, S)
    annotated : ndarray of bool, shape (T,)
    group : ndarray of int, shape (T, P)
        Group id; −1 when absent.
    fps : float
    seed : int
        The seed it was simulated with (also draws the scene's textures).
    body : ndarray of float, shape (P, 2)
        Height (m) and build of each person.
    colour : ndarray of float, shape (P, 3)
        Shirt colour (RGB in [0, 1]).
    person_seed : ndarray of int, shape (P,)
        Seeds of the humanoids (skin and trouser colours).
    walk_phase, stride, head_yaw : ndarray of float, shape (T, P)
        :meth:`~hri_workbench.data.humanoid.Humanoid.set_pose` arguments (0 when absent).
    arms : ndarray of float, shape (T, P, 6)
        Left and right shoulder flexion, left and right elbow, left and right abduction.
    track_link : ndarray of int, shape (P, S)
        Frame of each tracked point: 0 the pelvis, k the humanoid's link k − 1
        (:data:`~hri_workbench.data.humanoid.LINK_NAMES`).
    track_offset, track_normal : ndarray of float, shape (P, S, 3)
        Point and outward surface normal in that frame.
    """

    name: str
    dataset: str
    frames: np.ndarray | None
    camera: dict
    boxes: np.ndarray
    activity: np.ndarray
    pose: np.ndarray
    position: np.ndarray
    heading: np.ndarray
    tracks: np.ndarray
    track_visible: np.ndarray
    annotated: np.ndarray
    group: np.ndarray
    fps: float = FPS
    seed: int = 0
    body: np.ndarray | None = None
    colour: np.ndarray | None = None
    person_seed: np.ndarray | None = None
    walk_phase: np.ndarray | None = None
    stride: np.ndarray | None = None
    head_yaw: np.ndarray | None = None
    arms: np.ndarray | None = None
    track_link: np.ndarray | None = None
    track_offset: np.ndarray | None = None
    track_normal: np.ndarray | None = None

    @property
    def n_frames(self) -> int:
        return int(np.shape(self.activity)[0])

    @property
    def n_people(self) -> int:
        return int(np.shape(self.activity)[1])

    @property
    def present(self) -> np.ndarray:
        """(T, P) whether each person is in the scene."""
        return np.asarray(self.activity) >= 0

    @property
    def in_view(self) -> np.ndarray:
        """(T, P) whether each person has a box."""
        return np.isfinite(np.asarray(self.boxes)).all(axis=-1)

    @property
    def labels(self) -> tuple[str, ...]:
        """The activity names of the data set."""
        return ACTIVITIES[self.dataset]

    def validate(self) -> ActivitySequence:
        """Check the fields' shapes, dtypes and ranges; raise ``ValueError`` naming the first bad
        field. Returns ``self``."""
        if self.dataset not in ACTIVITIES:
            raise ValueError(f"{self.name}: dataset must be one of {tuple(ACTIVITIES)}, got "
                             f"{self.dataset!r}")  # fmt: skip
        act = np.asarray(self.activity)
        if act.ndim != 2:
            raise ValueError(f"{self.name}: activity must have shape (T, P), got {act.shape}")
        T, P = act.shape
        tracks = np.asarray(self.tracks)
        if tracks.ndim != 4 or tracks.shape[:2] != (T, P) or tracks.shape[3] != 2:
            raise ValueError(f"{self.name}: tracks must have shape (T={T}, P={P}, S, 2), got "
                             f"{tracks.shape}")  # fmt: skip
        S = tracks.shape[2]
        spec = {
            "boxes": ((T, P, 4), "f"),
            "activity": ((T, P), "i"),
            "pose": ((T, P), "i"),
            "position": ((T, P, 2), "f"),
            "heading": ((T, P), "f"),
            "tracks": ((T, P, S, 2), "f"),
            "track_visible": ((T, P, S), "b"),
            "annotated": ((T,), "b"),
            "group": ((T, P), "i"),
        }
        for name, (shape, kind) in spec.items():
            _check_array(self.name, name, getattr(self, name), shape, kind)
        cam = self.camera
        if not isinstance(cam, dict) or not {"K", "R", "t", "size"} <= set(cam):
            got = sorted(cam) if isinstance(cam, dict) else type(cam).__name__
            raise ValueError(f"{self.name}: camera must be a dict with K, R, t, size; got {got}")
        for key, shape in (("K", (3, 3)), ("R", (3, 3)), ("t", (3,)), ("size", (2,))):
            arr = np.asarray(cam[key])
            if arr.shape != shape or not np.isfinite(arr.astype(float)).all():
                raise ValueError(f"{self.name}: camera[{key!r}] must be finite with shape "
                                 f"{shape}, got {arr.shape}")  # fmt: skip
        R = np.asarray(cam["R"], dtype=float)
        if not np.allclose(R @ R.T, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
            raise ValueError(f"{self.name}: camera['R'] is not a rotation")
        W, H = (int(v) for v in cam["size"])
        if self.frames is not None:
            _check_array(self.name, "frames", self.frames, (T, H, W, 3), "u1")
        n_act = len(ACTIVITIES[self.dataset])
        if act.size and (act.min() < -1 or act.max() >= n_act):
            raise ValueError(f"{self.name}: activity must be in −1..{n_act - 1} for dataset "
                             f"{self.dataset}, got {np.unique(act)}")  # fmt: skip
        pose = np.asarray(self.pose)
        if pose.size and (pose.min() < -1 or pose.max() >= len(POSES)):
            raise ValueError(f"{self.name}: pose must be in −1..{len(POSES) - 1}, got "
                             f"{np.unique(pose)}")  # fmt: skip
        present = act >= 0
        checks = {
            "pose": (np.asarray(self.pose) >= 0) == present,
            "group": (np.asarray(self.group) >= 0) == present,
            "position": np.isfinite(self.position).all(-1) == present,
            "heading": np.isfinite(self.heading) == present,
        }
        for name, ok in checks.items():
            if not ok.all():
                t, i = np.argwhere(~ok)[0]
                raise ValueError(f"{self.name}: {name} disagrees with activity about whether "
                                 f"person {i} is present in frame {t}")  # fmt: skip
        boxes = np.asarray(self.boxes, dtype=float)
        finite = np.isfinite(boxes)
        if (finite.any(-1) != finite.all(-1)).any():
            raise ValueError(f"{self.name}: boxes must be all NaN or all finite per person")
        b = boxes[finite.all(-1)]
        if ((b[:, 2] < b[:, 0]) | (b[:, 3] < b[:, 1])).any():
            raise ValueError(f"{self.name}: boxes must have x0 <= x1 and y0 <= y1")
        outside = (b < -1e-6).any(-1) | (b[:, [0, 2]] > W + 1e-6).any(-1)
        if (outside | (b[:, [1, 3]] > H + 1e-6).any(-1)).any():
            raise ValueError(f"{self.name}: boxes must lie in the {W} × {H} image")
        if (finite.all(-1) & ~present).any():
            raise ValueError(f"{self.name}: an absent person (activity −1) has a box")
        return self


def _check_array(seq: str, name: str, value, shape, kind: str) -> None:
    if not isinstance(value, np.ndarray):
        raise ValueError(f"{seq}: {name} must be a numpy array, got {type(value).__name__}")
    if value.shape != tuple(shape):
        raise ValueError(f"{seq}: {name} must have shape {tuple(shape)}, got {value.shape}")
    ok = {
        "f": np.issubdtype(value.dtype, np.floating),
        "i": np.issubdtype(value.dtype, np.integer),
        "b": value.dtype == np.bool_,
        "u1": value.dtype == np.uint8,
    }[kind]
    if not ok:
        want = {"f": "floating", "i": "integer", "b": "bool", "u1": "uint8"}[kind]
        raise ValueError(f"{seq}: {name} must be {want}, got dtype {value.dtype}")


# ------------------------------------------------------------------------------------------------
# camera


def make_camera(
    size=(320, 240),
    height: float = 3.0,
    pitch_deg: float = 25.0,
    yaw_deg: float = 90.0,
    fov_deg: float = 45.0,
    position=(0.0, 0.0),
) -> dict:
    """A static pinhole camera (module docstring, *Camera and scene*).

    Parameters
    ----------
    size : (int, int)
        Image width and height, pixels.
    height : float
        Optical centre above the ground, metres.
    pitch_deg : float
        Downward tilt of the optical axis.
    yaw_deg : float
        World yaw of the optical axis (90: looking along +y).
    fov_deg : float
        Vertical field of view (square pixels; principal point at the image centre).
    position : (float, float)
        Ground position of the camera.

    Returns
    -------
    dict
        ``K``, ``R`` (world → camera), ``t``, ``size``.
    """
    W, H = (int(v) for v in size)
    if W < 8 or H < 8:
        raise ValueError(f"size must be at least 8 × 8 pixels, got {size}")
    if not 0.0 < fov_deg < 170.0:
        raise ValueError(f"fov_deg must be in (0, 170), got {fov_deg}")
    f = (H / 2.0) / np.tan(np.radians(fov_deg) / 2.0)
    K = np.array([[f, 0.0, W / 2.0], [0.0, f, H / 2.0], [0.0, 0.0, 1.0]])
    yaw, pitch = np.radians(yaw_deg), np.radians(pitch_deg)
    forward = np.array([np.cos(pitch) * np.cos(yaw), np.cos(pitch) * np.sin(yaw), -np.sin(pitch)])
    right = np.array([np.sin(yaw), -np.cos(yaw), 0.0])
    down = np.cross(forward, right)
    R = np.stack([right, down, forward])
    C = np.array([position[0], position[1], height], dtype=float)
    return {"K": K, "R": R, "t": -R @ C, "size": (W, H)}


def _camera_centre(camera) -> np.ndarray:
    R = np.asarray(camera["R"], dtype=float)
    return -R.T @ np.asarray(camera["t"], dtype=float)


def project(camera, points) -> tuple[np.ndarray, np.ndarray]:
    """Image coordinates (..., 2) and depths (...) of world points (..., 3)."""
    X = np.asarray(points, dtype=float)
    K, R = np.asarray(camera["K"], dtype=float), np.asarray(camera["R"], dtype=float)
    Xc = X @ R.T + np.asarray(camera["t"], dtype=float)
    z = Xc[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        uv = (Xc[..., :2] / z[..., None]) @ K[:2, :2].T + K[:2, 2]
    return uv, z


def _scaled_camera(camera, size) -> dict:
    W0, H0 = (int(v) for v in camera["size"])
    W, H = (int(v) for v in size)
    S = np.diag([W / W0, H / H0, 1.0])
    return {
        "K": S @ np.asarray(camera["K"], dtype=float),
        "R": np.array(camera["R"], dtype=float),
        "t": np.array(camera["t"], dtype=float),
        "size": (W, H),
    }


# ------------------------------------------------------------------------------------------------
# kinematics (numpy copy of hri_workbench.data.humanoid's skeleton)


def _rot(axis: str, a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    R = np.zeros((*np.shape(a), 3, 3))
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    k = 3 - i - j
    R[..., k, k] = 1.0
    R[..., i, i] = c
    R[..., j, j] = c
    R[..., i, j] = -s
    R[..., j, i] = s
    return R


_LINK = {name: i + 1 for i, name in enumerate(_hum.LINK_NAMES)}  # frame index; 0 = pelvis


def body_frames(height, build, x, y, heading, walk_phase, stride, arms, head_yaw):
    """World frames of a humanoid's pelvis and links, as ``Humanoid.set_pose`` poses them.

    All arguments broadcast to a common shape ``(...)`` (``arms``: ``(..., 6)``, in the order
    of :attr:`ActivitySequence.arms`); angles are clipped to the humanoid's limits.

    Returns
    -------
    pos : ndarray, shape (..., 18, 3)
        Origins of frame 0 (the pelvis, pybullet's base) and of frames 1..17 (the links of
        :data:`~hri_workbench.data.humanoid.LINK_NAMES`).
    rot : ndarray, shape (..., 18, 3, 3)
        Their rotations (columns: the frame's axes in the world).
    """
    arms = np.asarray(arms, dtype=float)
    shape = np.broadcast_shapes(*(np.shape(v) for v in (height, build, x, y, heading,
                                                         walk_phase, stride, head_yaw)),
                                arms.shape[:-1])  # fmt: skip
    H, b, x, y, hd, ph, st, hy = (
        np.broadcast_to(np.asarray(v, dtype=float), shape)
        for v in (height, build, x, y, heading, walk_phase, stride, head_yaw)
    )
    arms = np.broadcast_to(arms, (*shape, 6))
    flex = np.clip(arms[..., 0:2], *_hum.SHOULDER_FLEXION_RANGE)
    elbow = np.clip(arms[..., 2:4], *_hum.ELBOW_RANGE)
    abd = np.clip(arms[..., 4:6], *_hum.SHOULDER_ABDUCTION_RANGE)
    hy = np.clip(hy, -_hum.HEAD_YAW_LIMIT, _hum.HEAD_YAW_LIMIT)
    s = np.sin(ph)
    hips = np.stack([st * _hum.HIP_SWING * s, -st * _hum.HIP_SWING * s], -1)
    knees = st[..., None] * _hum.KNEE_SWING * np.maximum(0.0, np.stack([-s, s], -1))
    lt, ls = _hum._THIGH * H, _hum._SHIN * H
    drop = lt[..., None] * np.cos(hips) + ls[..., None] * np.cos(hips - knees)
    z0 = drop.max(-1) + _hum._ANKLE * H

    pos = np.zeros((*shape, 18, 3))
    rot = np.zeros((*shape, 18, 3, 3))

    def vec(*c):
        return np.stack(np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in c)), -1)

    def child(k, parent, offset, R_joint=None):
        pos[..., k, :] = pos[..., parent, :] + np.einsum("...ab,...b->...a", rot[..., parent, :, :],
                                                         offset)  # fmt: skip
        R = rot[..., parent, :, :]
        rot[..., k, :, :] = R if R_joint is None else R @ R_joint

    pos[..., 0, :] = vec(x, y, z0)
    rot[..., 0, :, :] = _rot("z", hd)
    zero = vec(0.0 * H, 0.0, 0.0)
    sh = (_hum._SHOULDER - _hum._HIP) * H
    child(_LINK["torso"], 0, zero)
    child(_LINK["neck"], _LINK["torso"], vec(0.0 * H, 0.0, sh), _rot("z", hy))
    child(_LINK["head"], _LINK["neck"], vec(0.0 * H, 0.0, (_hum._HEAD_CENTRE - _hum._SHOULDER) * H))
    for side, sg, j in (("left", 1.0, 0), ("right", -1.0, 1)):
        t = _LINK["torso"]
        child(_LINK[f"{side}_shoulder"], t, vec(0.0 * H, sg * _hum._SHOULDER_Y * H * b, sh),
              _rot("y", -flex[..., j]))  # fmt: skip
        child(_LINK[f"{side}_upper_arm"], _LINK[f"{side}_shoulder"], zero,
              _rot("x", sg * abd[..., j]))  # fmt: skip
        child(_LINK[f"{side}_forearm"], _LINK[f"{side}_upper_arm"],
              vec(0.0 * H, 0.0, -_hum._UPPER_ARM * H), _rot("y", -elbow[..., j]))  # fmt: skip
        child(_LINK[f"{side}_hand"], _LINK[f"{side}_forearm"],
              vec(0.0 * H, 0.0, -_hum._FOREARM * H))  # fmt: skip
    for side, sg, j in (("left", 1.0, 0), ("right", -1.0, 1)):
        child(_LINK[f"{side}_thigh"], 0, vec(0.0 * H, sg * _hum._HIP_Y * H * b, 0.0),
              _rot("y", -hips[..., j]))  # fmt: skip
        child(_LINK[f"{side}_shin"], _LINK[f"{side}_thigh"], vec(0.0 * H, 0.0, -lt),
              _rot("y", knees[..., j]))  # fmt: skip
        child(_LINK[f"{side}_foot"], _LINK[f"{side}_shin"], vec(0.0 * H, 0.0, -ls))
    return pos, rot


def _unit_landmark_offsets() -> np.ndarray:
    """(18, 3) landmark offsets in their links' frames for H = 1 (all scale with H)."""
    r = _hum._HEAD_RADIUS
    nose_el = np.arcsin((_hum._NOSE - _hum._HEAD_CENTRE) / _hum._HEAD_RADIUS)
    eye_el = np.arcsin((_hum._EYES - _hum._HEAD_CENTRE) / _hum._HEAD_RADIUS)
    sp = _hum._sphere_point
    table = {
        "nose": sp(r, 0.0, nose_el),
        "right_wrist": np.array([0, 0, -_hum._FOREARM]),
        "left_wrist": np.array([0, 0, -_hum._FOREARM]),
        "right_ankle": np.array([0, 0, -_hum._SHIN]),
        "left_ankle": np.array([0, 0, -_hum._SHIN]),
        "right_eye": sp(r, -_hum._EYE_AZIMUTH, eye_el),
        "left_eye": sp(r, _hum._EYE_AZIMUTH, eye_el),
        "right_ear": sp(r, -np.pi / 2, eye_el),
        "left_ear": sp(r, np.pi / 2, eye_el),
    }
    return np.array([table.get(name, np.zeros(3)) for name in _hum.LANDMARK_ORDER], dtype=float)


_LM_OFFSETS = _unit_landmark_offsets()
_LM_FRAMES = _hum.LANDMARK_LINKS + 1
_FOOT_R, _FOOT_HALF, _FOOT_X = 0.022, 0.05, 0.035  # the foot capsule (fractions of H)
_FOOT_Z = _FOOT_R - _hum._ANKLE


def _points_in_frames(pos, rot, frames, offsets) -> np.ndarray:
    """World points (..., n, 3) of offsets (..., n, 3) in frames ``frames`` (n,) or (..., n)."""
    frames = np.asarray(frames)
    if frames.ndim == 1:
        P, R = pos[..., frames, :], rot[..., frames, :, :]
    else:
        P = np.take_along_axis(pos, frames[..., None], axis=-2)
        R = np.take_along_axis(rot, frames[..., None, None], axis=-3)
    return P + np.einsum("...nab,...nb->...na", R, offsets)


def _frames_of(seq: ActivitySequence, mask=None):
    """Body frames of the present persons: (N, 18, 3), (N, 18, 3, 3) and their (t, i) indices."""
    present = seq.present if mask is None else mask
    t, i = np.nonzero(present)
    body = np.asarray(seq.body, dtype=float)
    pos, rot = body_frames(
        body[i, 0], body[i, 1], seq.position[t, i, 0], seq.position[t, i, 1], seq.heading[t, i],
        seq.walk_phase[t, i], seq.stride[t, i], seq.arms[t, i], seq.head_yaw[t, i],
    )  # fmt: skip
    return pos, rot, t, i


def body_landmarks(seq: ActivitySequence) -> np.ndarray:
    """World positions (T, P, 18, 3) of the 18 landmarks
    (:data:`~hri_workbench.data.humanoid.LANDMARK_ORDER`) of every person; NaN when absent."""
    out = np.full((seq.n_frames, seq.n_people, 18, 3), np.nan)
    pos, rot, t, i = _frames_of(seq)
    H = np.asarray(seq.body, dtype=float)[i, 0]
    out[t, i] = _points_in_frames(pos, rot, _LM_FRAMES, _LM_OFFSETS * H[:, None, None])
    return out


# ------------------------------------------------------------------------------------------------
# body surface (tracked points)


def _body_shapes(H: float, b: float) -> list[tuple[int, np.ndarray, np.ndarray, float, float]]:
    """The humanoid's visual shapes: (frame, centre, axis, radius, cylinder length; 0 = sphere),
    as :class:`~hri_workbench.data.humanoid.Humanoid` builds them."""
    ex, ey, ez = np.eye(3)
    sh = (_hum._SHOULDER - _hum._HIP) * H
    lu, lf, lt, ls = _hum._UPPER_ARM * H, _hum._FOREARM * H, _hum._THIGH * H, _hum._SHIN * H
    out = [
        (0, np.zeros(3), ey, 0.060 * H * b, 0.09 * H * b),
        (_LINK["torso"], np.array([0.0, 0.045 * H * b, 0.13 * H]), ez, 0.060 * H * b, 0.20 * H),
        (_LINK["torso"], np.array([0.0, -0.045 * H * b, 0.13 * H]), ez, 0.060 * H * b, 0.20 * H),
        (_LINK["torso"], np.array([0.0, 0.0, sh]), ey, 0.045 * H * b, 0.20 * H * b),
        (_LINK["neck"], np.array([0.0, 0.0, 0.04 * H]), ez, 0.028 * H * b, 0.05 * H),
        (_LINK["head"], np.zeros(3), ez, _hum._HEAD_RADIUS * H, 0.0),
    ]
    for side in ("left", "right"):
        out += [
            (_LINK[f"{side}_upper_arm"], np.array([0, 0, -lu / 2]), ez, 0.026 * H * b, lu),
            (_LINK[f"{side}_forearm"], np.array([0, 0, -lf / 2]), ez, 0.022 * H * b, lf),
            (_LINK[f"{side}_hand"], np.array([0, 0, -0.045 * H]), ez, 0.020 * H * b, 0.04 * H),
            (_LINK[f"{side}_thigh"], np.array([0, 0, -lt / 2]), ez, 0.042 * H * b, lt),
            (_LINK[f"{side}_shin"], np.array([0, 0, -ls / 2]), ez, 0.030 * H * b, ls),
            (_LINK[f"{side}_foot"], np.array([_FOOT_X * H, 0, _FOOT_Z * H]), ex, _FOOT_R * H,
             2 * _FOOT_HALF * H),
        ]  # fmt: skip
    return out


def _sample_surface(rng: np.random.Generator, H: float, b: float, n: int):
    """``n`` points on the body's surface, area-weighted: frames (n,), offsets and normals (n, 3).

    Points inside another shape of the same frame (the chest's overlapping capsules) are
    rejected."""
    shapes = _body_shapes(H, b)
    area = np.array([2 * np.pi * r * L + 4 * np.pi * r * r for _, _, _, r, L in shapes])
    frames, offsets, normals = [], [], []
    while len(frames) < n:
        k = rng.choice(len(shapes), size=4 * n, p=area / area.sum())
        for s in k:
            f, c, a, r, L = shapes[s]
            e1 = np.cross(a, [0.3, 0.5, 0.8])
            e1 /= np.linalg.norm(e1)
            e2 = np.cross(a, e1)
            if rng.uniform() * (2 * np.pi * r * L + 4 * np.pi * r * r) < 2 * np.pi * r * L:
                phi, z = rng.uniform(0, 2 * np.pi), rng.uniform(-L / 2, L / 2)
                nrm = np.cos(phi) * e1 + np.sin(phi) * e2
                pt = c + z * a + r * nrm
            else:
                nrm = rng.normal(size=3)
                nrm /= np.linalg.norm(nrm)
                pt = c + np.sign(nrm @ a or 1.0) * (L / 2) * a + r * nrm
            inside = False
            for s2, (f2, c2, a2, r2, L2) in enumerate(shapes):
                if s2 == s or f2 != f:
                    continue
                z2 = np.clip((pt - c2) @ a2, -L2 / 2, L2 / 2)
                inside |= np.linalg.norm(pt - c2 - z2 * a2) < r2 - 1e-6
            if not inside:
                frames.append(f)
                offsets.append(pt)
                normals.append(nrm)
            if len(frames) == n:
                break
    return np.array(frames, dtype=np.int64), np.array(offsets), np.array(normals)


# ------------------------------------------------------------------------------------------------
# annotation: boxes, poses, tracks


def _body_spheres(H, b):
    """The body as spheres whose convex hulls are its shapes: the two end spheres of every
    capsule and the head. Returns frames (m,), offsets (N, m, 3) and radii (N, m) for the
    heights and builds (N,)."""
    H, b = np.atleast_1d(H), np.atleast_1d(b)
    offs, rads = [], []
    frames: list[int] = []
    for k in range(len(H)):
        frames, o, r = [], [], []
        for frame, c, a, rad, L in _body_shapes(float(H[k]), float(b[k])):
            for e in (c,) if L == 0 else (c - a * L / 2, c + a * L / 2):
                frames.append(frame)
                o.append(e)
                r.append(rad)
        offs.append(o)
        rads.append(r)
    return np.array(frames, dtype=np.int64), np.array(offs), np.array(rads)


def _sphere_extents(camera, centres, radii):
    """Exact image extents [u0, v0, u1, v1] (..., 4) of spheres (centres (..., 3), radii (...)),
    and whether each lies wholly in front of the camera.

    The outline's leftmost and rightmost points lie on the planes x = k z through the optical
    centre that touch the sphere: (x_c − k z_c)² = r² (1 + k²) gives
    k = (x_c z_c ± r √(x_c² + z_c² − r²)) / (z_c² − r²), and u = f_x k + c_x (the same in y
    for v).
    """
    K = np.asarray(camera["K"], dtype=float)
    R = np.asarray(camera["R"], dtype=float)
    Xc = np.asarray(centres, dtype=float) @ R.T + np.asarray(camera["t"], dtype=float)
    r = np.asarray(radii, dtype=float)
    z = Xc[..., 2]
    ahead = z - r > _NEAR
    den = np.where(ahead, z * z - r * r, np.nan)
    out = []
    for axis in (0, 1):
        c = Xc[..., axis]
        root = r * np.sqrt(np.maximum(c * c + z * z - r * r, 0.0))
        lo, hi = (c * z - root) / den, (c * z + root) / den
        out.append((lo, hi))
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    ext = np.stack([fx * out[0][0] + cx, fy * out[1][0] + cy, fx * out[0][1] + cx,
                    fy * out[1][1] + cy], -1)  # fmt: skip
    return ext, ahead


def _annotate(seq: ActivitySequence, camera: dict) -> dict:
    """Boxes, poses, tracks and their visibility of ``seq``'s people seen by ``camera``."""
    T, P = seq.n_frames, seq.n_people
    S = seq.track_link.shape[1]
    W, Hh = (int(v) for v in camera["size"])
    C = _camera_centre(camera)
    boxes = np.full((T, P, 4), np.nan)
    unclipped = np.full((T, P, 4), np.nan)
    tracks = np.full((T, P, S, 2), np.nan)
    visible = np.zeros((T, P, S), dtype=bool)
    present = seq.present
    pose = np.full((T, P), -1, dtype=np.int64)
    yaw = np.arctan2(seq.position[..., 1] - C[1], seq.position[..., 0] - C[0])
    pose[present] = pose_bin(seq.heading[present], yaw[present])
    if not present.any():
        return dict(boxes=boxes, pose=pose, tracks=tracks, track_visible=visible,
                    unclipped=unclipped)  # fmt: skip
    pos, rot, t, i = _frames_of(seq)
    body = np.asarray(seq.body, dtype=float)
    # the body is a union of capsules and a sphere, i.e. the convex hulls of spheres: the box
    # is the extent of the spheres' exact image outlines
    frames, offsets, radii = _body_spheres(body[:, 0], body[:, 1])  # per person
    offsets, radii = offsets[i], radii[i]
    centres = _points_in_frames(pos, rot, frames, offsets)
    raw, ahead = _sphere_extents(camera, centres, radii)
    raw = np.stack([raw[..., 0].min(1), raw[..., 1].min(1), raw[..., 2].max(1),
                    raw[..., 3].max(1)], -1)  # fmt: skip
    raw += np.array([-0.5, -0.5, 0.5, 0.5])  # rasterisation: a pixel is drawn by its corner
    ahead = ahead.all(1)
    raw[~ahead] = np.nan
    clip = np.stack(
        [np.clip(raw[:, 0], 0, W), np.clip(raw[:, 1], 0, Hh), np.clip(raw[:, 2], 0, W),
         np.clip(raw[:, 3], 0, Hh)], -1
    )  # fmt: skip
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = ((clip[:, 2] - clip[:, 0]) * (clip[:, 3] - clip[:, 1])) / (
            (raw[:, 2] - raw[:, 0]) * (raw[:, 3] - raw[:, 1])
        )
    keep = ahead & (frac >= MIN_VISIBLE)
    unclipped[t, i] = raw
    boxes[t[keep], i[keep]] = clip[keep]

    # tracks
    fr = seq.track_link[i]
    off = seq.track_offset[i]
    nrm = seq.track_normal[i]
    X = _points_in_frames(pos, rot, fr, off)
    Nw = np.einsum("nsab,nsb->nsa", np.take_along_axis(rot, fr[..., None, None], axis=1), nrm)
    tuv, tz = project(camera, X)
    ok = tz > _NEAR
    tuv[~ok] = np.nan
    tracks[t, i] = tuv
    inside = ok & (tuv[..., 0] >= 0) & (tuv[..., 0] < W) & (tuv[..., 1] >= 0) & (tuv[..., 1] < Hh)
    facing = np.einsum("nsa,nsa->ns", Nw, C - X) > 0
    vis = inside & facing
    # occlusion by other people's cylinders, frame by frame
    radius = 0.12 * body[:, 0] * body[:, 1]
    for tt in np.unique(t):
        rows = np.flatnonzero(t == tt)
        if len(rows) < 2:
            continue
        Q = seq.position[tt, i[rows]]  # (m, 2)
        Hq, rq = body[i[rows], 0], radius[i[rows]]
        Xr = X[rows]  # (m, S, 3)
        D = Xr - C  # (m, S, 3)
        D2 = D[..., :2]
        a = (D2 * D2).sum(-1)[..., None]  # (m, S, 1)
        w = C[:2] - Q  # (m', 2)
        bq = np.einsum("msk,qk->msq", D2, w)
        cq = (w * w).sum(-1) - rq**2  # (m',)
        disc = bq**2 - a * cq
        with np.errstate(invalid="ignore", divide="ignore"):
            sq = np.sqrt(np.maximum(disc, 0.0))
            s1, s2 = (-bq - sq) / a, (-bq + sq) / a
            # heights z(s) = C_z + s D_z within [0, H_q]
            dz = D[..., 2][..., None]
            sa, sb = (0.0 - C[2]) / dz, (Hq - C[2]) / dz
            zlo, zhi = np.minimum(sa, sb), np.maximum(sa, sb)
        smax = 1.0 - 0.05 / np.linalg.norm(D, axis=-1)[..., None]
        lo = np.maximum(np.maximum(s1, zlo), 0.0)
        hi = np.minimum(np.minimum(s2, zhi), smax)
        hit = (disc > 0) & (lo < hi)
        m = len(rows)
        hit[np.arange(m), :, np.arange(m)] = False
        vis[rows] &= ~hit.any(-1)
    visible[t, i] = vis
    return dict(boxes=boxes, pose=pose, tracks=tracks, track_visible=visible, unclipped=unclipped)


def reproject(seq: ActivitySequence, size=None, camera: dict | None = None) -> ActivitySequence:
    """The sequence seen at another image size (the same field of view) or by another camera:
    boxes, poses and tracks recomputed; frames dropped unless nothing changed."""
    if camera is None:
        camera = seq.camera if size is None else _scaled_camera(seq.camera, size)
    ann = _annotate(seq, camera)
    ann.pop("unclipped")
    same = tuple(int(v) for v in camera["size"]) == tuple(int(v) for v in seq.camera["size"])
    same &= all(np.array_equal(camera[k], seq.camera[k]) for k in ("K", "R", "t"))
    return dataclasses.replace(seq, camera=camera, frames=seq.frames if same else None, **ann)


# ------------------------------------------------------------------------------------------------
# steering and animation


def _steer(target, vmax, reset, dt):
    """Positions (T, n, 2): each frame, a step towards the target of at most vmax·dt; teleport
    to the target where ``reset``."""
    T = target.shape[0]
    out = np.empty_like(target)
    cur = target[0].copy()
    for t in range(T):
        cur = np.where(reset[t][:, None], target[t], cur)
        d = target[t] - cur
        dist = np.linalg.norm(d, axis=1)
        step = np.minimum(dist, vmax[t] * dt)
        cur = cur + d * (step / np.where(dist > 0, dist, 1.0))[:, None]
        out[t] = cur
    return out


def _headings(pos, facing, reset, dt, max_rate=4.0, moving=0.3):
    """Body headings (T, n): along the velocity when faster than ``moving`` m/s, else the facing
    (kept when NaN); turning at most ``max_rate`` rad/s."""
    T, n, _ = pos.shape
    vel = np.zeros_like(pos)
    vel[1:] = (pos[1:] - pos[:-1]) / dt
    vel[1:][reset[1:]] = 0.0
    vel[0] = vel[1] if T > 1 else 0.0
    vel[1:-1] = 0.5 * (vel[1:-1] + vel[2:])  # centred
    speed = np.linalg.norm(vel, axis=-1)
    desired = np.where(speed > moving, np.arctan2(vel[..., 1], vel[..., 0]), facing)
    out = np.empty((T, n))
    cur = np.where(np.isfinite(desired[0]), desired[0], 0.0)
    for t in range(T):
        want = desired[t]
        jump = reset[t] | (t == 0)
        want = np.where(np.isfinite(want), want, cur)
        turn = np.clip(wrap_angle(want - cur), -max_rate * dt, max_rate * dt)
        cur = np.where(jump, want, wrap_angle(cur + turn))
        out[t] = cur
    return out


def _gait(pos, reset, height, dt):
    """Walk phase and stride (T, n) from the ground speed (module docstring)."""
    T, n, _ = pos.shape
    step = np.zeros((T, n))
    step[1:] = np.linalg.norm(pos[1:] - pos[:-1], axis=-1)
    step[reset] = 0.0
    speed = step / dt
    smooth = speed.copy()
    smooth[1:] = 0.5 * (speed[1:] + speed[:-1])
    step_len = np.clip(height * (0.3 + 0.09 * smooth), 0.3 * height, 0.75 * height)
    phase = np.cumsum(np.pi * step / step_len, axis=0)
    stride = np.clip(smooth / 1.3, 0.0, 1.0) + np.clip((smooth - 1.8) / 1.5, 0.0, 0.4)
    stride[smooth < 0.15] = 0.0
    return phase, stride, smooth


_IDLE = np.array(
    [
        [0.05, 0.05, 0.15, 0.15, 0.08, 0.08],  # hanging
        [0.35, 0.35, 1.45, 1.45, 0.0, 0.0],  # hands joined in front
        [-0.15, -0.15, 1.2, 1.2, 0.55, 0.55],  # hands on hips
        [0.05, 0.55, 0.15, 2.0, 0.08, 0.1],  # a phone in the right hand
    ]
)


def _arms(style, phase, stride, gesture, t_sec, rng):
    """Arm angles (T, n, 6): idle posture, walking swing and talking gestures blended."""
    T, n = phase.shape
    idle = _IDLE[style][None].repeat(T, 0)
    s = np.sin(phase)
    run = np.clip((stride - 1.0) / 0.4, 0.0, 1.0)
    amp = (0.35 + 0.3 * run) * np.minimum(stride, 1.0)
    walk = np.stack(
        [
            0.05 - amp * s, 0.05 + amp * s,
            0.25 + 1.15 * run, 0.25 + 1.15 * run,
            np.full_like(s, 0.1), np.full_like(s, 0.1),
        ],
        -1,
    )  # fmt: skip
    w = np.clip(stride / 0.5, 0.0, 1.0)[..., None]
    arms = (1 - w) * idle + w * walk
    if np.any(gesture > 0):
        f1, f2 = rng.uniform(0.6, 1.2, n), rng.uniform(0.9, 1.6, n)
        ph1, ph2 = rng.uniform(0, 2 * np.pi, n), rng.uniform(0, 2 * np.pi, n)
        tt = t_sec[:, None]
        g1 = np.sin(2 * np.pi * f1 * tt + ph1)
        g2 = np.sin(2 * np.pi * f2 * tt + ph2)
        talk = np.stack(
            [
                0.35 + 0.25 * g2, 0.55 + 0.35 * g1,
                1.2 + 0.3 * g1, 1.35 + 0.45 * g2,
                0.15 + 0.1 * g2, 0.2 + 0.15 * g1,
            ],
            -1,
        )  # fmt: skip
        g = np.clip(gesture, 0.0, 1.0)[..., None] * (1 - w)
        arms = (1 - g) * arms + g * talk
    return arms


# ------------------------------------------------------------------------------------------------
# behaviours: per-frame targets for a group


@dataclass
class _Plan:
    """Per-frame instructions for n people over T frames."""

    target: np.ndarray  # (T, n, 2)
    vmax: np.ndarray  # (T, n)
    facing: np.ndarray  # (T, n) heading when standing (NaN: keep)
    present: np.ndarray  # (T, n) bool
    reset: np.ndarray  # (T, n) bool: teleport to the target
    gesture: np.ndarray  # (T, n) 0..1
    look: np.ndarray  # (T, n) world yaw the head looks at (NaN: ahead)
    dt: float  # seconds per frame

    @classmethod
    def empty(cls, T, n, dt):
        return cls(
            target=np.zeros((T, n, 2)), vmax=np.full((T, n), 1.5), facing=np.full((T, n), np.nan),
            present=np.ones((T, n), dtype=bool), reset=np.zeros((T, n), dtype=bool),
            gesture=np.zeros((T, n)), look=np.full((T, n), np.nan), dt=float(dt),
        )  # fmt: skip


def _slow_noise(rng, T, n, dt, amplitude, periods=(4.0, 10.0)):
    """Smooth noise (T, n): a sum of two sinusoids of random periods and phases."""
    t = np.arange(T)[:, None] * dt
    out = np.zeros((T, n))
    for _ in range(2):
        per = rng.uniform(*periods, n)
        out += np.sin(2 * np.pi * t / per + rng.uniform(0, 2 * np.pi, n))
    return amplitude * out / 2


def _spots_in_disc(rng, n, centre, radius, min_dist=0.7):
    pts = []
    for _ in range(2000):
        q = centre + radius * np.sqrt(rng.uniform()) * _unit(rng.uniform(0, 2 * np.pi))
        if all(np.linalg.norm(q - r) >= min_dist for r in pts):
            pts.append(q)
            if len(pts) == n:
                return np.array(pts)
    radius *= 1.3  # too tight: widen (rare)
    return _spots_in_disc(rng, n, centre, radius, min_dist)


def _unit(a):
    a = np.asarray(a, dtype=float)
    return np.stack([np.cos(a), np.sin(a)], -1)


def _stand(plan, t0, t1, spots, facing, rng, dt, sway=0.025, fidget=0.12, steps=True):
    """People standing at ``spots`` (n, 2) facing ``facing`` (n,) during frames [t0, t1): small
    sways, slow heading fidgets and occasional weight-shift steps."""
    T = t1 - t0
    n = len(spots)
    if T <= 0:
        return
    target = spots[None].repeat(T, 0).astype(float)
    if steps:
        for j in range(n):
            t = rng.uniform(3.0, 10.0)
            while t < T * dt:
                k = int(t / dt)
                target[k:, j] += 0.15 * _unit(rng.uniform(0, 2 * np.pi))
                target[k:, j] = spots[j] + np.clip(target[k:, j] - spots[j], -0.2, 0.2)
                t += rng.uniform(5.0, 12.0)
    target += np.stack([_slow_noise(rng, T, n, dt, sway, (2, 6)) for _ in range(2)], -1)
    plan.target[t0:t1] = target
    plan.vmax[t0:t1] = 0.5
    plan.facing[t0:t1] = facing[None] + _slow_noise(rng, T, n, dt, fidget)


def _circle_slots(rng, n, centre, radius=None, order=None):
    if radius is None:
        if n == 2:
            radius = rng.uniform(1.0, 1.3) / 2
        else:
            radius = rng.uniform(0.55, 0.75) + 0.1 * max(n - 3, 0)
    ang = rng.uniform(0, 2 * np.pi) + 2 * np.pi * np.arange(n) / n + rng.uniform(-0.2, 0.2, n)
    if order is not None:  # keep the people's angular order around the centre
        ang = np.sort(ang)[np.argsort(np.argsort(order))]
    return centre + radius * _unit(ang), radius


def _talk(plan, t0, t1, spots, centre, rng, dt):
    """Standing on a circle facing the centre, one speaker at a time gesturing."""
    n = len(spots)
    face = np.arctan2(centre[1] - spots[:, 1], centre[0] - spots[:, 0])
    face = face + rng.normal(0, 0.08, n)
    _stand(plan, t0, t1, spots, face, rng, dt, sway=0.015, fidget=0.05, steps=False)
    t = t0
    while t < t1:
        k = min(t1, t + int(rng.uniform(2.0, 5.0) / dt))
        who = rng.integers(n)
        plan.gesture[t:k] = 0.12
        plan.gesture[t:k, who] = 1.0
        look = np.arctan2(spots[who, 1] - spots[:, 1], spots[who, 0] - spots[:, 0])
        look[who] = np.nan
        plan.look[t:k] = look
        t = k


def _queue_line(rng, n, centre, direction):
    gaps = rng.uniform(0.6, 1.0, max(n - 1, 0))
    along = np.concatenate([[0.0], -np.cumsum(gaps)])
    along -= along.mean()
    u = _unit(direction)
    v = np.array([-u[1], u[0]])
    return centre + along[:, None] * u + rng.uniform(-0.04, 0.04, n)[:, None] * v


def _queue(plan, t0, t1, spots, direction, rng, dt):
    """A single-file line facing ``direction``, shuffling forward now and then (a wave)."""
    n = len(spots)
    T = t1 - t0
    _stand(plan, t0, t1, spots, np.full(n, direction), rng, dt, sway=0.015, fidget=0.05,
           steps=False)  # fmt: skip
    u = _unit(direction)
    advance = np.zeros((T, n))
    total, t = 0.0, rng.uniform(2.0, 6.0)
    while t < T * dt and total < _QUEUE_ADVANCE - 0.6:
        d = rng.uniform(0.3, 0.6)
        total += d
        for j in range(n):  # spots are ordered front first
            k = int((t + 0.4 * j) / dt)
            advance[k:, j] += d
        t += rng.uniform(4.0, 8.0)
    plan.target[t0:t1] += advance[..., None] * u
    plan.vmax[t0:t1] = 0.8
    plan.facing[t0:t1] = direction + _slow_noise(rng, T, n, dt, 0.05)


def _bezier(p0, p1, p2, n=200):
    s = np.linspace(0, 1, n)[:, None]
    return (1 - s) ** 2 * p0 + 2 * s * (1 - s) * p1 + s**2 * p2


def _catmull_rom(points, n_per=60):
    P = np.asarray(points, dtype=float)
    P = np.vstack([2 * P[0] - P[1], P, 2 * P[-1] - P[-2]])
    out = []
    s = np.linspace(0, 1, n_per, endpoint=False)[:, None]
    for k in range(1, len(P) - 2):
        p0, p1, p2, p3 = P[k - 1], P[k], P[k + 1], P[k + 2]
        out.append(
            0.5 * ((2 * p1) + (-p0 + p2) * s + (2 * p0 - 5 * p1 + 4 * p2 - p3) * s**2
                   + (-p0 + 3 * p1 - 3 * p2 + p3) * s**3)
        )  # fmt: skip
    out.append(P[-2][None])
    return np.vstack(out)


class _Path:
    """A polyline parameterised by arc length (the positions and tangents at any s)."""

    def __init__(self, pts, closed=False):
        pts = np.asarray(pts, dtype=float)
        if closed:
            pts = np.vstack([pts, pts[:1]])
        self.pts = pts
        seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        self.s = np.concatenate([[0.0], np.cumsum(seg)])
        self.length = float(self.s[-1])
        self.closed = closed

    def _xy(self, s):
        if self.closed:
            s = np.mod(s, self.length)
        return np.stack([np.interp(s, self.s, self.pts[:, k]) for k in (0, 1)], -1)

    def at(self, s):
        """Positions (..., 2) and tangent yaws (...) at arc lengths ``s`` (clamped to the ends
        of an open path, wrapped on a closed one)."""
        s = np.asarray(s, dtype=float)
        a, b = self._xy(s + 0.05), self._xy(s - 0.05)
        tan = np.arctan2(a[..., 1] - b[..., 1], a[..., 0] - b[..., 0])
        return self._xy(s), tan


def _follow(plan, t0, t1, path, speed, lag, lateral, start_time, rng, vmax_factor=1.5,
            present_on_path=True, reset_at_start=True):  # fmt: skip
    """People following ``path`` in formation: person j is ``lag[j]`` behind the lead point
    (arc length speed·(t − start_time)) and ``lateral[j]`` to its left."""
    T = t1 - t0
    n = len(lag)
    t = (np.arange(T) * plan.dt)[:, None]
    s = speed * (t - start_time) - lag[None]
    xy, tan = path.at(s)
    normal = tan + np.pi / 2
    pos = xy + lateral[None, :, None] * _unit(normal)
    pos += np.stack([_slow_noise(rng, T, n, plan.dt, 0.04, (3, 8)) for _ in range(2)], -1)
    plan.target[t0:t1] = pos
    plan.vmax[t0:t1] = vmax_factor * speed
    plan.facing[t0:t1] = tan
    if present_on_path and not path.closed:
        on = (s >= 0) & (s <= path.length)
        plan.present[t0:t1] = on
        if reset_at_start:
            first = on & ~np.vstack([np.zeros((1, n), dtype=bool), on[:-1]])
            plan.reset[t0:t1] |= first
    return s


def _formation_cluster(rng, n):
    """Lags and lateral offsets of a loose walking cluster (≥ 0.6 m apart)."""
    pts = []
    while len(pts) < n:
        q = np.array([rng.uniform(0.0, 0.5 + 0.45 * n), rng.uniform(-0.8, 0.8)])
        if all(np.linalg.norm(q - r) >= 0.6 for r in pts):
            pts.append(q)
    pts = np.array(pts)
    return pts[:, 0] - pts[:, 0].min(), pts[:, 1]


def _formation_rows(rng, n, per_row=2):
    """Side-by-side rows: lags and lateral offsets."""
    gap = rng.uniform(0.6, 0.75)
    row_gap = rng.uniform(0.9, 1.3)
    lag, lat = [], []
    for r in range(int(np.ceil(n / per_row))):
        k = min(per_row, n - r * per_row)
        for j in range(k):
            lag.append(r * row_gap)
            lat.append((j - (k - 1) / 2) * gap)
    return np.array(lag) + rng.uniform(-0.05, 0.05, n), np.array(lat)


def _avoids(path_pts, footprints, margin=0.9):
    """Whether a path keeps ``margin`` metres from every point of the static groups."""
    return all(
        np.linalg.norm(path_pts[:, None] - fp[None], axis=-1).min() > margin for fp in footprints
    )


def _passes(plan, n, rng, dt, T, make_path, speed_range, formation, footprints):
    """Repeated passes of a moving group along fresh paths (entering and leaving the view)."""
    lag, lat = formation
    t_sec = 0.0
    first = True
    plan.present[:] = False
    while t_sec < T * dt:
        for _ in range(20):
            path = make_path()
            if _avoids(path.pts, footprints):
                break
        v = rng.uniform(*speed_range)
        dur = (path.length + lag.max()) / v
        start = rng.uniform(-0.7 * dur, 2.0) if first else t_sec + rng.uniform(1.0, 4.0)
        end = start + dur
        k0, k1 = max(0, int(np.floor(start / dt))), min(T, int(np.ceil(end / dt)) + 1)
        if k0 < T and k1 > k0:
            sub = _Plan.empty(k1 - k0, n, dt)
            _follow(sub, 0, k1 - k0, path, v, lag, lat, start - k0 * dt, rng)
            for name in ("target", "vmax", "facing", "reset", "gesture", "look"):
                getattr(plan, name)[k0:k1] = getattr(sub, name)
            plan.present[k0:k1] = sub.present
        t_sec = end
        first = False


def _crossing_path(rng):
    side = rng.choice([-1.0, 1.0])
    y0 = rng.uniform(_Y0 + 0.5, _Y1 - 0.5)
    y1 = np.clip(y0 + rng.uniform(-1.0, 1.0), _Y0, _Y1)
    p0, p2 = np.array([side * _SIDE_EXIT, y0]), np.array([-side * _SIDE_EXIT, y1])
    p1 = (p0 + p2) / 2 + rng.normal(0, 0.3, 2)
    return _Path(_bezier(p0, p1, p2))


def _walking_path(rng):
    near = np.array([rng.uniform(-2.5, 2.5), _BOTTOM])
    far = np.array([rng.choice([-1.0, 1.0]) * _SIDE_EXIT, rng.uniform(8.5, 10.5)])
    via = np.array([rng.uniform(-2.5, 2.5), rng.uniform(6.5, 9.0)])
    pts = _bezier(near, via, far)
    return _Path(pts if rng.uniform() < 0.5 else pts[::-1])


# -- dataset A groups


def _place(rng, spots, footprints, extra=None, margin=1.2):
    """A random offset putting a static group's ``spots`` (n, 2, around the origin) inside the
    ground region, at least ``margin`` metres from the other static groups' footprints (their
    points); ``extra`` are further points the group will occupy (a queue's advance). None when
    there is no room."""
    pts = spots if extra is None else np.vstack([spots, extra])
    lo = np.array([_X0 + 0.3, _Y0 + 0.3]) - pts.min(0)
    hi = np.array([_X1 - 0.3, _Y1 - 0.3]) - pts.max(0)
    if (hi < lo).any():
        return None
    for _ in range(300):
        c = rng.uniform(lo, hi)
        if all(np.linalg.norm((pts + c)[:, None] - fp[None], axis=-1).min() >= margin
               for fp in footprints):  # fmt: skip
            footprints.append(pts + c)
            return c
    return None


def _group_a(activity: str, n: int, rng, dt, T, footprints) -> _Plan | None:
    """The plan of one dataset-A group (None when a static group finds no room)."""
    plan = _Plan.empty(T, n, dt)
    if activity == "waiting":
        spots = _spots_in_disc(rng, n, np.zeros(2), 0.15 + 0.35 * np.sqrt(n))
        c = _place(rng, spots, footprints)
        if c is None:
            return None
        facing = rng.uniform(-np.pi, np.pi) + rng.normal(0, 0.15, n)
        _stand(plan, 0, T, spots + c, facing, rng, dt)
        plan.look[:] = plan.facing + _slow_noise(rng, T, n, dt, 0.6, (5, 12))
    elif activity == "queueing":
        direction = rng.uniform(-np.pi, np.pi)
        spots = _queue_line(rng, n, np.zeros(2), direction)
        c = _place(rng, spots, footprints, extra=spots[:1] + _QUEUE_ADVANCE * _unit(direction))
        if c is None:
            return None
        _queue(plan, 0, T, spots + c, direction, rng, dt)
    elif activity == "talking":
        slots, _ = _circle_slots(rng, n, np.zeros(2))
        c = _place(rng, slots, footprints)
        if c is None:
            return None
        _talk(plan, 0, T, slots + c, c, rng, dt)
    elif activity == "crossing":
        _passes(plan, n, rng, dt, T, lambda: _crossing_path(rng), (1.2, 1.6),
                _formation_cluster(rng, n), footprints)  # fmt: skip
    elif activity == "walking":
        _passes(plan, n, rng, dt, T, lambda: _walking_path(rng), (1.0, 1.4),
                _formation_rows(rng, n), footprints)  # fmt: skip
    else:  # pragma: no cover
        raise ValueError(activity)
    plan.reset[0] = True
    return plan


# -- dataset B segments


_B_NEXT = {
    "gathering": ("talking", "dismissal"),
    "talking": ("dismissal", "walking together"),
    "dismissal": (),
    "walking together": ("talking", "chasing"),
    "chasing": ("walking together",),
    "queueing": ("dismissal", "walking together"),
}


def _well_in_view(q) -> bool:
    """Whether a ground point is in the region and in the default camera's view, with room
    for a row of people (the view is about 0.5 y + 0.7 m wide on each side at depth y)."""
    return bool(_Y0 + 0.5 < q[1] < _Y1 and abs(q[0]) < min(_X1, 0.5 * q[1] - 0.3))


def _b_centre(rng, start_xy=None, spread=1.5):
    if start_xy is not None:
        c = start_xy.mean(0)
        return np.clip(c, [_X0 + 1.5, _Y0 + 1.0], [_X1 - 1.5, _Y1 - 1.0])
    return _CENTRE + rng.uniform(-spread, spread, 2) * [1.0, 0.7]


def _segment_b(activity, plan, t0, t1, rng, dt, start_xy, start_heading):
    """Fill frames [t0, t1) of ``plan`` with a dataset-B activity. Without a start state the
    people are placed (teleported) at frame t0; with one they walk into the new formation."""
    n = plan.target.shape[1]
    T = t1 - t0
    fresh = start_xy is None
    if activity == "talking":
        c = _b_centre(rng, start_xy)
        order = None if fresh else np.arctan2(*(start_xy - c).T[::-1])
        slots, _ = _circle_slots(rng, n, c, order=order)
        _talk(plan, t0, t1, slots, c, rng, dt)
        plan.vmax[t0:t1] = 0.5 if fresh else 1.1
        if not fresh:  # walk to the slots first, then the fidget speed
            plan.vmax[t0 + int(3.0 / dt) : t1] = 0.5
    elif activity == "queueing":
        direction = rng.uniform(-np.pi, np.pi)
        c = _b_centre(rng, start_xy, spread=1.0)
        spots = _queue_line(rng, n, c - 0.5 * _unit(direction), direction)
        if not fresh:  # the person furthest ahead goes first
            ahead = np.argsort(-(start_xy @ _unit(direction)))
            spots = spots[np.argsort(ahead)]
        _queue(plan, t0, t1, spots, direction, rng, dt)
        if not fresh:
            plan.vmax[t0 : t0 + int(4.0 / dt)] = 1.1
    elif activity == "gathering":
        m = _b_centre(rng, None, spread=1.2)
        ang = rng.uniform(0, 2 * np.pi) + 2 * np.pi * np.arange(n) / n + rng.uniform(-0.4, 0.4, n)
        if fresh:
            start_xy = m + rng.uniform(3.0, 5.0, n)[:, None] * _unit(ang)
        else:
            ang = np.arctan2(start_xy[:, 1] - m[1], start_xy[:, 0] - m[0])
        slots, _ = _circle_slots(rng, n, m, radius=rng.uniform(0.55, 0.8), order=ang)
        delay = (rng.uniform(0.0, 2.0, n) / dt).astype(int)
        face = np.arctan2(m[1] - slots[:, 1], m[0] - slots[:, 0])
        _stand(plan, t0, t1, slots, face, rng, dt, sway=0.015, fidget=0.05, steps=False)
        v = rng.uniform(1.0, 1.4, n)
        for j in range(n):
            k = min(t1, t0 + delay[j])
            plan.target[t0:k, j] = start_xy[j]
            plan.facing[t0:k, j] = face[j]
            plan.vmax[t0:t1, j] = v[j]
    elif activity == "dismissal":
        if fresh:
            c = _b_centre(rng, None, spread=1.2)
            slots, _ = _circle_slots(rng, n, c, radius=rng.uniform(0.45, 0.65))
            hold = int(rng.uniform(1.5, 3.0) / dt)
        else:
            c = start_xy.mean(0)
            slots = start_xy.copy()
            hold = int(rng.uniform(0.5, 1.0) / dt)
        face = np.arctan2(c[1] - slots[:, 1], c[0] - slots[:, 0])
        _stand(plan, t0, t1, slots, face, rng, dt, sway=0.015, fidget=0.05, steps=False)
        out = np.arctan2(slots[:, 1] - c[1], slots[:, 0] - c[0]) + rng.normal(0, 0.3, n)
        go = t0 + hold + (rng.uniform(0.0, 1.0, n) / dt).astype(int)
        v = rng.uniform(1.1, 1.6, n)
        for j in range(n):
            k = min(go[j], t1)
            plan.target[k:t1, j] = c + 12.0 * _unit(out[j])
            plan.vmax[k:t1, j] = v[j]
            plan.facing[k:t1, j] = out[j]
    elif activity == "walking together":
        c = _b_centre(rng, start_xy)
        lag, lat = _formation_rows(rng, n, per_row=3 if n <= 3 else 2)
        v = rng.uniform(1.0, 1.3)
        length = v * T * dt + lag.max() + 4.0
        h = rng.uniform(-np.pi, np.pi)
        if not fresh and start_heading is not None:
            h = float(np.angle(np.exp(1j * start_heading).mean()))
        pts = [c - 1.0 * _unit(h)]
        total = 0.0
        while total < length:  # waypoints 3.5-5 m apart, turning ≤ 0.8 rad, kept in the region
            step = rng.uniform(3.5, 5.0)
            q = pts[-1] + step * _unit(h)
            if not _well_in_view(q):
                home = np.arctan2(*(_CENTRE - pts[-1])[::-1])
                h = h + np.clip(wrap_angle(home - h), -0.8, 0.8)
            else:
                h = h + rng.uniform(-0.5, 0.5)
            q = pts[-1] + step * _unit(h)
            total += step
            pts.append(q)
        path = _Path(_catmull_rom(pts))
        _follow(plan, t0, t1, path, v, lag - lag.min(), lat, -lag.max() / v - 1.0 / v, rng,
                vmax_factor=1.6, present_on_path=False)  # fmt: skip
    elif activity == "chasing":
        c = _b_centre(rng, start_xy, spread=0.8)
        a, bb = rng.uniform(2.5, 3.5), rng.uniform(1.5, 2.0)
        c = np.clip(c, [_X0 + a - 0.5, _Y0 + bb], [_X1 - a + 0.5, _Y1 - bb])
        way = rng.choice([-1.0, 1.0])
        th = way * np.linspace(0, 2 * np.pi, 400, endpoint=False)
        loop = c + np.stack([a * np.cos(th), bb * np.sin(th)], -1)
        path = _Path(loop, closed=True)
        n_chasers = 0 if n == 1 else 1 if n == 2 else int(rng.integers(1, 3))
        n_chased = n - n_chasers
        v_run = rng.uniform(2.2, 2.8)
        s_chased = -np.arange(n_chased) * rng.uniform(0.8, 1.2)
        gap = rng.uniform(2.0, 3.5)
        s_chasers = s_chased.min() - gap - np.arange(n_chasers) * 0.9
        v_chasers = v_run + rng.uniform(0.3, 0.5, n_chasers)
        tt = np.arange(T)[:, None] * dt
        s = np.empty((T, n))
        s[:, :n_chased] = s_chased + v_run * tt
        chase = s_chasers + v_chasers * tt
        limit = s[:, :n_chased].min(1, keepdims=True) - 0.9 - np.arange(n_chasers) * 0.9
        s[:, n_chased:] = np.minimum(chase, limit)
        perm = rng.permutation(n)  # who chases is random
        s = s[:, perm]
        xy, tan = path.at(s)
        lat = rng.uniform(-0.4, 0.4, n)
        plan.target[t0:t1] = xy + lat[None, :, None] * _unit(tan + np.pi / 2)
        plan.vmax[t0:t1] = 4.0
        plan.facing[t0:t1] = tan
    else:  # pragma: no cover
        raise ValueError(activity)
    if fresh:
        plan.reset[t0] = True


# ------------------------------------------------------------------------------------------------
# simulation


def _realise(plan: _Plan, heights, dt):
    """Steer a plan into trajectories: position, heading, walk phase, stride, speed."""
    pos = _steer(plan.target, plan.vmax, plan.reset, dt)
    heading = _headings(pos, plan.facing, plan.reset, dt)
    phase, stride, speed = _gait(pos, plan.reset, heights[None], dt)
    return pos, heading, phase, stride, speed


def simulate(
    dataset: str,
    n_frames: int,
    seed: int = 0,
    n_people=None,
    n_groups=(1, 3),
    size=(320, 240),
    fps: float = FPS,
    n_points: int = N_TRACK_POINTS,
    p_change: float = 0.5,
    activities=None,
    name: str | None = None,
) -> ActivitySequence:
    """Stage one synthetic sequence (kinematics and annotations; no images).

    Parameters
    ----------
    dataset : {"A", "A'", "B"}
        "A'" stages an "A" sequence (the same one for the same seed) and relabels it with
        :func:`dominant_sequence`.
    n_frames : int
    seed : int
        Everything is drawn from it: the same arguments give the same sequence.
    n_people : (int, int), optional
        Inclusive range of people per group (A; default (2, 5)) or in the scene (B; default
        (3, 6)).
    n_groups : (int, int)
        Inclusive range of groups per A sequence (default 1–3; at most 5, one per activity).
    size : (int, int)
        Image size (W, H) the boxes and tracks are computed for.
    fps : float
    n_points : int
        Tracked points per person (S).
    p_change : float
        Probability that a B sequence changes activity once.
    activities : sequence of str, optional
        Force the activities: A — one per group (the groups' count then follows); B — one or
        two (a change of activity; the second must be able to follow the first).
    name : str, optional

    Returns
    -------
    ActivitySequence
        With ``frames`` None; :func:`render` draws them.
    """
    if dataset not in ACTIVITIES:
        raise ValueError(f"dataset must be one of {tuple(ACTIVITIES)}, got {dataset!r}")
    if int(n_frames) != n_frames or n_frames < 2:
        raise ValueError(f"n_frames must be an integer of at least 2, got {n_frames!r}")
    if fps <= 0:
        raise ValueError(f"fps must be positive, got {fps}")
    if int(n_points) != n_points or n_points < 1:
        raise ValueError(f"n_points must be a positive integer, got {n_points!r}")
    base = "A" if dataset == "A'" else dataset
    lo, hi = n_people if n_people is not None else ((2, 5) if base == "A" else (3, 6))
    if not 1 <= lo <= hi:
        raise ValueError(f"n_people must be a range (lo, hi) with 1 <= lo <= hi, got {n_people}")
    T, dt = int(n_frames), 1.0 / float(fps)
    rng = np.random.default_rng(seed)
    cam_rng = np.random.default_rng([int(seed), 1])
    camera = make_camera(
        size,
        height=cam_rng.uniform(2.6, 3.4),
        pitch_deg=cam_rng.uniform(20.0, 30.0),
        yaw_deg=90.0 + cam_rng.uniform(-5.0, 5.0),
    )
    labels = ACTIVITIES[base]
    plans, acts, groups = [], [], []
    if base == "A":
        if activities is None:
            g_lo, g_hi = n_groups
            if not 1 <= g_lo <= g_hi <= len(labels):
                raise ValueError(f"n_groups must be a range within 1..{len(labels)}, got "
                                 f"{n_groups}")  # fmt: skip
            k = int(rng.integers(g_lo, g_hi + 1))
            chosen = [labels[j] for j in rng.choice(len(labels), size=k, replace=False)]
        else:
            chosen = list(activities)
            bad = [a for a in chosen if a not in labels]
            if bad or not chosen:
                raise ValueError(f"activities must be names of {labels}, got {activities}")
        # static groups first (they claim their ground), then the moving ones
        order = sorted(range(len(chosen)), key=lambda g: chosen[g] in ("crossing", "walking"))
        footprints: list = []
        for g in order:
            n = int(rng.integers(lo, hi + 1))
            plan = None
            for _ in range(5):
                plan = _group_a(chosen[g], n, rng, dt, T, footprints)
                if plan is not None:
                    break
                n = max(lo, n - 1)
            if plan is None:
                continue  # no room left for a static group (rare): drop it
            plans.append(plan)
            acts.append(np.full((T, n), labels.index(chosen[g])))
            groups.append(np.full((T, n), g))
    else:
        n = int(rng.integers(lo, hi + 1))
        if activities is None:
            first = labels[int(rng.integers(len(labels)))]
            seq_acts = [first]
            if _B_NEXT[first] and rng.uniform() < p_change:
                seq_acts.append(_B_NEXT[first][int(rng.integers(len(_B_NEXT[first])))])
        else:
            seq_acts = list(activities)
            if not 1 <= len(seq_acts) <= 2 or any(a not in labels for a in seq_acts):
                raise ValueError(f"activities must be one or two names of {labels}, got "
                                 f"{activities}")  # fmt: skip
            if len(seq_acts) == 2 and seq_acts[1] not in _B_NEXT[seq_acts[0]]:
                raise ValueError(f"{seq_acts[1]!r} cannot follow {seq_acts[0]!r}; it may follow "
                                 f"with {_B_NEXT[seq_acts[0]]}")  # fmt: skip
        cut = T if len(seq_acts) == 1 else min(max(int(rng.uniform(0.35, 0.65) * T), 1), T - 1)
        plan = _Plan.empty(T, n, dt)
        heights0 = np.full(n, 1.7)
        _segment_b(seq_acts[0], plan, 0, cut, rng, dt, None, None)
        act = np.full((T, n), labels.index(seq_acts[0]))
        if cut < T:
            pos, head, *_ = _realise(_truncate(plan, cut), heights0, dt)
            _segment_b(seq_acts[1], plan, cut, T, rng, dt, pos[-1], head[-1])
            act[cut:] = labels.index(seq_acts[1])
        plans.append(plan)
        acts.append(act)
        groups.append(np.zeros((T, n), dtype=np.int64))

    # people
    P = sum(pl.target.shape[1] for pl in plans)
    people_rng = np.random.default_rng([int(seed), 2])
    shapes = list(_hum.BODY_SHAPES.values())
    weights = np.array([0.3 if s.height < 1.5 else 1.0 for s in shapes])
    pick = people_rng.choice(len(shapes), size=P, p=weights / weights.sum())
    heights = np.array([shapes[k].height for k in pick]) * people_rng.uniform(0.97, 1.03, P)
    builds = np.array([shapes[k].build for k in pick]) * people_rng.uniform(0.95, 1.05, P)
    colour = people_rng.uniform(0.1, 0.9, (P, 3))
    person_seed = people_rng.integers(0, 2**31 - 1, P)
    style = people_rng.choice(len(_IDLE), size=P, p=[0.5, 0.2, 0.15, 0.15])
    track_link = np.zeros((P, n_points), dtype=np.int64)
    track_offset = np.zeros((P, n_points, 3))
    track_normal = np.zeros((P, n_points, 3))
    for j in range(P):
        tr = np.random.default_rng([int(seed), 3, j])
        track_link[j], track_offset[j], track_normal[j] = _sample_surface(
            tr, heights[j], builds[j], int(n_points)
        )

    # trajectories
    position = np.full((T, P, 2), np.nan)
    heading = np.full((T, P), np.nan)
    walk_phase = np.zeros((T, P))
    stride = np.zeros((T, P))
    head_yaw = np.zeros((T, P))
    arms = np.zeros((T, P, 6))
    activity = np.full((T, P), -1, dtype=np.int64)
    group = np.full((T, P), -1, dtype=np.int64)
    t_sec = np.arange(T) * dt
    col = 0
    for plan, act, grp in zip(plans, acts, groups, strict=True):
        n = plan.target.shape[1]
        cols = slice(col, col + n)
        pos, head, phase, st, _ = _realise(plan, heights[cols], dt)
        pres = plan.present
        if base == "B":  # dispersing people leave the scene
            x0, x1, y0, y1 = _SCENE_BOUNDS
            out = (pos[..., 0] < x0) | (pos[..., 0] > x1) | (pos[..., 1] < y0) | (pos[..., 1] > y1)
            pres = pres & ~(np.cumsum(out, axis=0) > 0)
        position[:, cols] = np.where(pres[..., None], pos, np.nan)
        heading[:, cols] = np.where(pres, head, np.nan)
        walk_phase[:, cols] = np.where(pres, phase, 0.0)
        stride[:, cols] = np.where(pres, st, 0.0)
        look = np.where(np.isfinite(plan.look), plan.look, head)
        head_yaw[:, cols] = np.where(pres, np.clip(wrap_angle(look - head), -1.2, 1.2), 0.0)
        arms[:, cols] = _arms(style[cols], phase, st, plan.gesture, t_sec,
                              np.random.default_rng([int(seed), 4, col]))  # fmt: skip
        arms[:, cols][~pres] = 0.0
        activity[:, cols] = np.where(pres, act, -1)
        group[:, cols] = np.where(pres, grp, -1)
        col += n
    annotated = np.zeros(T, dtype=bool)
    annotated[:: ANNOTATION_EVERY[base]] = True
    seq = ActivitySequence(
        name=name or f"{base}-{seed}",
        dataset=base,
        frames=None,
        camera=camera,
        boxes=np.zeros((T, P, 4)),
        activity=activity,
        pose=np.zeros((T, P), dtype=np.int64),
        position=position,
        heading=heading,
        tracks=np.zeros((T, P, n_points, 2)),
        track_visible=np.zeros((T, P, n_points), dtype=bool),
        annotated=annotated,
        group=group,
        fps=float(fps),
        seed=int(seed),
        body=np.stack([heights, builds], -1),
        colour=colour,
        person_seed=person_seed,
        walk_phase=walk_phase,
        stride=stride,
        head_yaw=head_yaw,
        arms=arms,
        track_link=track_link,
        track_offset=track_offset,
        track_normal=track_normal,
    )
    ann = _annotate(seq, camera)
    ann.pop("unclipped")
    seq = dataclasses.replace(seq, **ann)
    if dataset == "A'":
        seq = dominant_sequence(seq)
        if name:
            seq.name = name
    return seq.validate()


def _truncate(plan: _Plan, k: int) -> _Plan:
    names = [f.name for f in dataclasses.fields(_Plan) if f.name != "dt"]
    arrays = {name: getattr(plan, name)[:k] for name in names}
    return _Plan(**arrays, dt=plan.dt)


def dominant_sequence(seq: ActivitySequence, every: int | None = None) -> ActivitySequence:
    """Dataset *A'* from a dataset *A* sequence (thesis §2.7).

    The same frames, boxes, poses and tracks; in each frame every present person is labelled
    with the activity of the largest group *in view* (persons with a box;
    :func:`~hri_workbench.activity.labels.dominant_labels`), or of the largest group present
    when nobody is in view; annotated every ``every`` frames (default 3).
    """
    if seq.dataset != "A":
        raise ValueError(f"dominant_sequence needs a dataset 'A' sequence, got {seq.dataset!r}")
    every = ANNOTATION_EVERY["A'"] if every is None else int(every)
    if every < 1:
        raise ValueError(f"every must be a positive integer, got {every}")
    present, view = seq.present, seq.in_view
    in_view = dominant_labels(np.where(view, seq.activity, -1), seq.group).max(axis=1)
    anyone = dominant_labels(seq.activity, seq.group).max(axis=1)
    label = np.where(in_view >= 0, in_view, anyone)
    activity = np.where(present, label[:, None], -1)
    annotated = np.zeros(seq.n_frames, dtype=bool)
    annotated[::every] = True
    name = "A'" + seq.name[1:] if seq.name.startswith("A") else seq.name
    return dataclasses.replace(seq, dataset="A'", activity=activity, annotated=annotated,
                               name=name)  # fmt: skip


# ------------------------------------------------------------------------------------------------
# rendering


def _textures(rng: np.random.Generator, folder: Path) -> tuple[Path, Path]:
    """Procedural ground (40 × 40 m: paving slabs, a road with kerbs and a lane marking behind
    the region) and facade (one 4 × 4 m module, tiled) textures, written as PNG files."""
    from PIL import Image

    n = 1024
    m_per_px = np.float32(40.0 / n)
    # the ground texture covers x ∈ [−20, 20], y ∈ [−12, 28]; its row 0 is y = 28 (v = 1)
    ys = (28.0 - (np.arange(n, dtype=np.float32) + 0.5) * m_per_px)[:, None]
    xs = (-20.0 + (np.arange(n, dtype=np.float32) + 0.5) * m_per_px)[None, :]
    slab = np.float32(rng.uniform(0.5, 0.7))
    tone = rng.uniform(-0.06, 0.06, (256, 256)).astype(np.float32)
    ix, iy = np.floor(xs / slab).astype(int) % 256, np.floor(ys / slab).astype(int) % 256
    grey = tone[iy, ix]
    grout = (np.abs(xs / slab - np.round(xs / slab)) < 0.04) | (
        np.abs(ys / slab - np.round(ys / slab)) < 0.04
    )
    grey = np.where(grout, grey - 0.12, grey)
    road = ((ys > _ROAD[0]) & (ys < _ROAD[1])) & np.ones_like(xs, dtype=bool)
    kerb = ((ys > _ROAD[0] - 0.2) & (ys <= _ROAD[0])) | ((ys >= _ROAD[1]) & (ys < _ROAD[1] + 0.2))
    kerb = kerb & np.ones_like(xs, dtype=bool)
    stripe = road & (np.abs(ys - sum(_ROAD) / 2) < 0.06) & (np.mod(xs, 3.0) < 1.5)
    noise = rng.standard_normal((n, n)).astype(np.float32)
    paving = rng.uniform(0.55, 0.72) * np.array(
        [1.0, rng.uniform(0.95, 1.0), rng.uniform(0.88, 1.0)], dtype=np.float32
    )
    img = paving + (grey + 0.025 * noise)[..., None]
    asphalt = np.float32(rng.uniform(0.22, 0.32))
    img[road] = (asphalt + 0.03 * noise[road])[:, None]
    img[kerb] = 0.8
    img[stripe] = 0.9
    ground = folder / "ground.png"
    Image.fromarray((np.clip(img, 0, 1) * 255).astype(np.uint8)).save(ground, compress_level=1)
    k = 256
    wall = rng.uniform(0.45, 0.8) * np.array([1.0, rng.uniform(0.8, 1.0), rng.uniform(0.65, 0.95)])
    f = np.ones((k, k, 3)) * wall
    u = (np.arange(k) + 0.5) / k
    U, V = np.meshgrid(u, u)
    win = (np.abs(U - 0.5) < 0.22) & (np.abs(V - 0.45) < 0.25)
    f[(np.abs(U - 0.5) < 0.24) & (np.abs(V - 0.45) < 0.27)] = 0.9  # frames
    f[win] = np.array([0.18, 0.22, 0.3]) + rng.uniform(0, 0.1)
    f[V > 0.96] *= 0.7
    facade = folder / "facade.png"
    Image.fromarray((np.clip(f, 0, 1) * 255).astype(np.uint8)).save(facade, compress_level=1)
    return ground, facade


def _quad(p, cid, corners, uvs, normal, texture):
    vs = p.createVisualShape(
        p.GEOM_MESH, vertices=[list(map(float, c)) for c in corners], indices=[0, 1, 2, 0, 2, 3],
        uvs=uvs, normals=[list(map(float, normal))] * 4, physicsClientId=cid,
    )  # fmt: skip
    body = p.createMultiBody(0, -1, vs, physicsClientId=cid)
    p.changeVisualShape(body, -1, textureUniqueId=texture, rgbaColor=[1, 1, 1, 1],
                        physicsClientId=cid)  # fmt: skip
    return body


def _build_scene(p, cid, rng, folder: Path) -> list[int]:
    """The ground and the facade; returns their body ids."""
    ground, facade = _textures(rng, folder)
    tg = p.loadTexture(str(ground), physicsClientId=cid)
    tf = p.loadTexture(str(facade), physicsClientId=cid)
    y = _FACADE
    return [
        _quad(p, cid, [(-20, -12, 0), (20, -12, 0), (20, 28, 0), (-20, 28, 0)],
              [[0, 0], [1, 0], [1, 1], [0, 1]], (0, 0, 1), tg),
        _quad(p, cid, [(-30, y, 0), (30, y, 0), (30, y, 12), (-30, y, 12)],
              [[0, 1], [15, 1], [15, -2], [0, -2]], (0, -1, 0), tf),
    ]  # fmt: skip


def _gl_matrices(camera) -> tuple[list[float], list[float]]:
    """OpenGL view and projection matrices (column-major) of the camera, the principal point
    shifted half a pixel for the tiny renderer (module docstring)."""
    K = np.asarray(camera["K"], dtype=float)
    R = np.asarray(camera["R"], dtype=float)
    W, H = (int(v) for v in camera["size"])
    C = _camera_centre(camera)
    gl = np.column_stack([R[0], -R[1], -R[2]])  # right, up, backwards
    view = np.eye(4)
    view[:3, :3] = gl.T
    view[:3, 3] = -gl.T @ C
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2] - 0.5, K[1, 2] + 0.5
    n, f = _NEAR, _FAR
    proj = np.array(
        [
            [2 * fx / W, 0.0, 1 - 2 * cx / W, 0.0],
            [0.0, 2 * fy / H, 2 * cy / H - 1, 0.0],
            [0.0, 0.0, -(f + n) / (f - n), -2 * f * n / (f - n)],
            [0.0, 0.0, -1.0, 0.0],
        ]
    )
    return view.flatten(order="F").tolist(), proj.flatten(order="F").tolist()


_AWAY = (0.0, -200.0)  # where absent people wait (behind the camera, out of the frustum)
_LIGHT = dict(lightDirection=[0.4, -0.6, 1.0], lightAmbientCoeff=0.6, lightDiffuseCoeff=0.45,
              lightSpecularCoeff=0.05)  # fmt: skip


def _snapshot(p, cid, W, H, view, proj):
    img = p.getCameraImage(
        W, H, viewMatrix=view, projectionMatrix=proj, renderer=p.ER_TINY_RENDERER,
        flags=p.ER_NO_SEGMENTATION_MASK, shadow=0, physicsClientId=cid, **_LIGHT,
    )  # fmt: skip
    rgb = np.asarray(img[2], dtype=np.uint8).reshape(H, W, 4)[..., :3]
    depth = np.asarray(img[3], dtype=np.float32).reshape(H, W)
    return rgb, depth


def render(
    seq: ActivitySequence,
    size=None,
    frames=None,
    people: bool = True,
    progress: bool = False,
) -> ActivitySequence:
    """Draw the frames of a sequence with pybullet's TinyRenderer (module docstring).

    The camera and the scenery are static, so the scenery is drawn once and each frame draws
    the people alone (the tiny renderer's cost grows with the pixels covered: a full-frame
    ground costs 30 ms at 320 × 240, the people a few) and lays them over it where its depth
    buffer holds something. Nothing of the scenery can hide a person (the ground is under them,
    the facade behind) and there are no shadows, so this is the image of the whole scene.

    Parameters
    ----------
    seq : ActivitySequence
    size : (int, int), optional
        Image size (W, H); a size other than the sequence's re-projects its annotations
        (:func:`reproject`). Default: the sequence's.
    frames : sequence of int, optional
        Render only these frames (the returned sequence keeps only them, annotations included).
    people : bool
        False draws the empty scene (for background comparisons).
    progress : bool
        A ``tqdm`` progress bar.

    Returns
    -------
    ActivitySequence
        A copy with ``frames`` (T, H, W, 3) uint8.
    """
    import pybullet as p

    if size is not None and tuple(int(v) for v in size) != tuple(seq.camera["size"]):
        seq = reproject(seq, size)
    if frames is not None:
        seq = _select_frames(seq, np.asarray(frames, dtype=int))
    W, H = (int(v) for v in seq.camera["size"])
    view, proj = _gl_matrices(seq.camera)
    cid = p.connect(p.DIRECT)
    try:
        with tempfile.TemporaryDirectory(prefix="hri-activity-") as tmp:
            scenery = _build_scene(p, cid, np.random.default_rng([int(seq.seed), 5]), Path(tmp))
            background, _ = _snapshot(p, cid, W, H, view, proj)
            for body in scenery:
                p.removeBody(body, physicsClientId=cid)
        _, empty = _snapshot(p, cid, W, H, view, proj)
        cleared = float(empty.min())  # the depth buffer's value where nothing is drawn
        out = np.broadcast_to(background, (seq.n_frames, H, W, 3)).copy()
        if people:
            humans = []
            for j in range(seq.n_people):
                h, b = seq.body[j]
                hu = _hum.Humanoid(
                    cid,
                    height=float(h),
                    build=float(b),
                    colour=tuple(seq.colour[j]),
                    seed=int(seq.person_seed[j]),
                )
                hu.set_pose(*_AWAY, 0.0)  # fmt: skip
                humans.append(hu)
            away = np.ones(seq.n_people, dtype=bool)
            iterator = range(seq.n_frames)
            if progress:
                from tqdm.auto import tqdm

                iterator = tqdm(iterator, desc=f"rendering {seq.name}", unit="frame", leave=False)
            for t in iterator:
                for j, hu in enumerate(humans):
                    if seq.present[t, j]:
                        x, y = seq.position[t, j]
                        hu.set_pose(x, y, seq.heading[t, j], walk_phase=seq.walk_phase[t, j],
                                    arms=seq.arms[t, j], head_yaw=seq.head_yaw[t, j],
                                    stride=seq.stride[t, j])  # fmt: skip
                        away[j] = False
                    elif not away[j]:
                        hu.set_pose(*_AWAY, 0.0)
                        away[j] = True
                if away.all():
                    continue
                rgb, depth = _snapshot(p, cid, W, H, view, proj)
                body = depth < cleared
                out[t][body] = rgb[body]
    finally:
        p.disconnect(cid)
    return dataclasses.replace(seq, frames=out)


_render = render  # make_dataset's argument ``render`` hides the function

_PER_FRAME = ("boxes", "activity", "pose", "position", "heading", "tracks", "track_visible",
              "annotated", "group", "walk_phase", "stride", "head_yaw", "arms")  # fmt: skip


def _select_frames(seq: ActivitySequence, idx: np.ndarray) -> ActivitySequence:
    if idx.ndim != 1 or len(idx) == 0 or idx.min() < 0 or idx.max() >= seq.n_frames:
        raise ValueError(f"frames must be indices in 0..{seq.n_frames - 1}, got {idx}")
    changes = {name: getattr(seq, name)[idx] for name in _PER_FRAME}
    if seq.frames is not None:
        changes["frames"] = seq.frames[idx]
    return dataclasses.replace(seq, **changes)


def benchmark_render(n: int = 10, size=(320, 240), dataset: str = "A", seed: int = 0) -> dict:
    """Rates of :func:`simulate` (frames per second of kinematics and annotation, 100 frames) and
    :func:`render` (frames per second, ``n`` frames, the scene's set-up included and reported
    apart) on this machine."""
    t0 = time.perf_counter()
    seq = simulate(dataset, 100, seed=seed, size=size)
    t_sim = time.perf_counter() - t0
    t0 = time.perf_counter()
    render(seq, frames=[0])
    t_setup = time.perf_counter() - t0
    t0 = time.perf_counter()
    render(seq, frames=list(range(n)))
    t_n = time.perf_counter() - t0
    per_frame = max((t_n - t_setup) / max(n - 1, 1), 1e-9)
    return {
        "simulate_fps": 100 / t_sim,
        "render_fps": 1.0 / per_frame,
        "render_setup_s": t_setup,
        "n_people": seq.n_people,
    }


# ------------------------------------------------------------------------------------------------
# data sets


_SEQ_FIELDS = tuple(
    f.name for f in dataclasses.fields(ActivitySequence)
    if f.name not in ("name", "dataset", "camera", "frames", "fps", "seed")
)  # fmt: skip


def _to_arrays(seqs: list[ActivitySequence]) -> dict[str, np.ndarray]:
    out = {"n": np.array(len(seqs))}
    for k, s in enumerate(seqs):
        pre = f"s{k:04d}_"
        out[pre + "name"] = np.array(s.name)
        out[pre + "dataset"] = np.array(s.dataset)
        out[pre + "fps"] = np.array(s.fps)
        out[pre + "seed"] = np.array(s.seed)
        for key in ("K", "R", "t", "size"):
            out[pre + "camera_" + key] = np.asarray(s.camera[key])
        if s.frames is not None:
            out[pre + "frames"] = s.frames
        for name in _SEQ_FIELDS:
            out[pre + name] = np.asarray(getattr(s, name))
    return out


def _from_arrays(arrays) -> list[ActivitySequence]:
    seqs = []
    for k in range(int(arrays["n"])):
        pre = f"s{k:04d}_"
        cam = {key: np.asarray(arrays[pre + "camera_" + key]) for key in ("K", "R", "t")}
        cam["size"] = tuple(int(v) for v in arrays[pre + "camera_size"])
        seqs.append(
            ActivitySequence(
                name=str(arrays[pre + "name"]),
                dataset=str(arrays[pre + "dataset"]),
                frames=arrays.get(pre + "frames"),
                camera=cam,
                fps=float(arrays[pre + "fps"]),
                seed=int(arrays[pre + "seed"]),
                **{name: arrays[pre + name] for name in _SEQ_FIELDS},
            )
        )
    return seqs


def make_dataset(
    dataset: str,
    n_sequences: int,
    n_frames: int,
    seed: int = 0,
    render: bool = True,
    size=(320, 240),
    n_people=None,
    fps: float = FPS,
    n_points: int = N_TRACK_POINTS,
    progress: bool = False,
    use_cache: bool = True,
) -> list[ActivitySequence]:
    """``n_sequences`` synthetic sequences of a data set, cached on disk.

    Sequence ``k`` is :func:`simulate` of ``dataset`` and ``n_frames`` with the seed drawn from
    ``SeedSequence([seed, k])``, named ``A000``, ``Ap000`` (A') or ``B000`` and so on, rendered
    when ``render``. The arrays are cached under ``<cache>/activity/``
    (:func:`hri_workbench.data.cache.cached_arrays`: keyed by every argument but ``progress``
    and by :data:`GENERATOR_VERSION`, written under a temporary name and renamed; frames are
    stored uncompressed, 230 kB a 320 × 240 frame).

    Parameters
    ----------
    dataset : {"A", "A'", "B"}
    n_sequences, n_frames : int
    seed : int
    render : bool
        Draw the frames (on one core about 10 ms a 320 × 240 frame and 0.3–0.6 s a sequence to
        set up; see :func:`benchmark_render`).
    size : (int, int)
    n_people : (int, int), optional
        See :func:`simulate`.
    fps : float
    n_points : int
    progress : bool
    use_cache : bool

    Returns
    -------
    list of ActivitySequence
    """
    if int(n_sequences) != n_sequences or n_sequences < 1:
        raise ValueError(f"n_sequences must be a positive integer, got {n_sequences!r}")
    if dataset not in ACTIVITIES:
        raise ValueError(f"dataset must be one of {tuple(ACTIVITIES)}, got {dataset!r}")
    params = dict(
        version=GENERATOR_VERSION,
        dataset=dataset,
        n_sequences=int(n_sequences),
        n_frames=int(n_frames),
        seed=int(seed),
        render=bool(render),
        size=[int(v) for v in size],
        n_people=None if n_people is None else [int(v) for v in n_people],
        fps=float(fps),
        n_points=int(n_points),
    )

    def build():
        seqs = []
        for k in range(int(n_sequences)):
            s = int(np.random.SeedSequence([int(seed), k]).generate_state(1)[0])
            letter = dataset.replace("'", "p")
            seq = simulate(dataset, n_frames, seed=s, n_people=n_people, size=size, fps=fps,
                           n_points=n_points, name=f"{letter}{k:03d}")  # fmt: skip
            if render:
                seq = _render(seq, progress=progress)
            seqs.append(seq)
        return _to_arrays(seqs)

    arrays = cached_arrays("activity", params, build, use_cache=use_cache)
    return [s.validate() for s in _from_arrays(arrays)]
