"""Forward kinematics of the articulated humanoid in numpy, for whole sequences at once.

:func:`body_frames` repeats what :meth:`hri_workbench.data.humanoid.Humanoid.set_pose` does in
pybullet (the same skeleton, proportions and joint limits, read from that module; a test checks
the two agree), vectorised over any number of poses, so that staging and annotating a sequence
needs no pybullet client. Frame 0 is the pelvis (pybullet's base), frame k the humanoid's link
k − 1 (:data:`~hri_workbench.data.humanoid.LINK_NAMES`).
"""

from __future__ import annotations

import numpy as np

from ...data import humanoid as _hum

__all__ = ["FRAME", "body_frames", "body_landmarks", "frames_of", "points_in_frames"]

#: Frame index of each link of the humanoid (0 is the pelvis).
FRAME = {name: i + 1 for i, name in enumerate(_hum.LINK_NAMES)}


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


def _vec(*c):
    return np.stack(np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in c)), -1)


def _leg_angles(stride, walk_phase):
    """Hip and knee angles (..., 2) of the left and right legs (``Humanoid.set_pose``)."""
    s = np.sin(walk_phase)
    hips = np.stack([stride * _hum.HIP_SWING * s, -stride * _hum.HIP_SWING * s], -1)
    knees = stride[..., None] * _hum.KNEE_SWING * np.maximum(0.0, np.stack([-s, s], -1))
    return hips, knees


def body_frames(height, build, x, y, heading, walk_phase, stride, arms, head_yaw):
    """World frames of a humanoid's pelvis and links, as ``Humanoid.set_pose`` poses them.

    All arguments broadcast to a common shape ``(...)`` (``arms``: ``(..., 6)``, in the order
    of :attr:`~.sequence.ActivitySequence.arms`); angles are clipped to the humanoid's limits.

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
    hips, knees = _leg_angles(st, ph)
    lt, ls = _hum._THIGH * H, _hum._SHIN * H
    drop = lt[..., None] * np.cos(hips) + ls[..., None] * np.cos(hips - knees)
    z0 = drop.max(-1) + _hum._ANKLE * H

    pos = np.zeros((*shape, 18, 3))
    rot = np.zeros((*shape, 18, 3, 3))

    def child(k, parent, offset, R_joint=None):
        pos[..., k, :] = pos[..., parent, :] + np.einsum("...ab,...b->...a", rot[..., parent, :, :],
                                                         offset)  # fmt: skip
        R = rot[..., parent, :, :]
        rot[..., k, :, :] = R if R_joint is None else R @ R_joint

    pos[..., 0, :] = _vec(x, y, z0)
    rot[..., 0, :, :] = _rot("z", hd)
    zero = _vec(0.0 * H, 0.0, 0.0)
    sh = (_hum._SHOULDER - _hum._HIP) * H
    child(FRAME["torso"], 0, zero)
    child(FRAME["neck"], FRAME["torso"], _vec(0.0 * H, 0.0, sh), _rot("z", hy))
    child(
        FRAME["head"], FRAME["neck"], _vec(0.0 * H, 0.0, (_hum._HEAD_CENTRE - _hum._SHOULDER) * H)
    )
    for side, sg, j in (("left", 1.0, 0), ("right", -1.0, 1)):
        t = FRAME["torso"]
        child(FRAME[f"{side}_shoulder"], t, _vec(0.0 * H, sg * _hum._SHOULDER_Y * H * b, sh),
              _rot("y", -flex[..., j]))  # fmt: skip
        child(FRAME[f"{side}_upper_arm"], FRAME[f"{side}_shoulder"], zero,
              _rot("x", sg * abd[..., j]))  # fmt: skip
        child(FRAME[f"{side}_forearm"], FRAME[f"{side}_upper_arm"],
              _vec(0.0 * H, 0.0, -_hum._UPPER_ARM * H), _rot("y", -elbow[..., j]))  # fmt: skip
        child(FRAME[f"{side}_hand"], FRAME[f"{side}_forearm"],
              _vec(0.0 * H, 0.0, -_hum._FOREARM * H))  # fmt: skip
    for side, sg, j in (("left", 1.0, 0), ("right", -1.0, 1)):
        child(FRAME[f"{side}_thigh"], 0, _vec(0.0 * H, sg * _hum._HIP_Y * H * b, 0.0),
              _rot("y", -hips[..., j]))  # fmt: skip
        child(FRAME[f"{side}_shin"], FRAME[f"{side}_thigh"], _vec(0.0 * H, 0.0, -lt),
              _rot("y", knees[..., j]))  # fmt: skip
        child(FRAME[f"{side}_foot"], FRAME[f"{side}_shin"], _vec(0.0 * H, 0.0, -ls))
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


def points_in_frames(pos, rot, frames, offsets) -> np.ndarray:
    """World points (..., n, 3) of offsets (..., n, 3) in frames ``frames`` (n,) or (..., n)."""
    frames = np.asarray(frames)
    if frames.ndim == 1:
        P, R = pos[..., frames, :], rot[..., frames, :, :]
    else:
        P = np.take_along_axis(pos, frames[..., None], axis=-2)
        R = np.take_along_axis(rot, frames[..., None, None], axis=-3)
    return P + np.einsum("...nab,...nb->...na", R, offsets)


def frames_of(seq, mask=None):
    """Body frames of a sequence's present persons (or of ``mask`` (T, P)).

    Returns
    -------
    pos, rot : ndarray, shapes (N, 18, 3) and (N, 18, 3, 3)
    t, i : ndarray of int, shape (N,)
        The frame and the person of each.
    """
    present = seq.present if mask is None else mask
    t, i = np.nonzero(present)
    body = np.asarray(seq.body, dtype=float)
    pos, rot = body_frames(
        body[i, 0], body[i, 1], seq.position[t, i, 0], seq.position[t, i, 1], seq.heading[t, i],
        seq.walk_phase[t, i], seq.stride[t, i], seq.arms[t, i], seq.head_yaw[t, i],
    )  # fmt: skip
    return pos, rot, t, i


def body_landmarks(seq) -> np.ndarray:
    """World positions (T, P, 18, 3) of every person's 18 landmarks; NaN when absent.

    The landmarks are :data:`~hri_workbench.data.humanoid.LANDMARK_ORDER`'s, where
    :meth:`~hri_workbench.data.humanoid.Humanoid.landmarks` puts them.
    """
    out = np.full((seq.n_frames, seq.n_people, 18, 3), np.nan)
    pos, rot, t, i = frames_of(seq)
    H = np.asarray(seq.body, dtype=float)[i, 0]
    out[t, i] = points_in_frames(pos, rot, _LM_FRAMES, _LM_OFFSETS * H[:, None, None])
    return out
