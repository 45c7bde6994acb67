"""The humanoid's visual shapes as numbers: its capsules and sphere, their surface and hulls.

The body of a :class:`~hri_workbench.data.humanoid.Humanoid` is a union of capsules and one
sphere (the head), each fixed in a frame of :mod:`.kinematics`. Two things are drawn from
them here: the points a sequence tracks (:func:`sample_surface`: sampled once per person on
the shapes' surfaces, area-weighted, and fixed in their frames so that they move with the
limbs) and the spheres whose convex hulls the shapes are (:func:`body_spheres`: the exact
extent of their image outlines gives the boxes, :mod:`.annotation`).
"""

from __future__ import annotations

import numpy as np

from ...data import humanoid as _hum
from .kinematics import FRAME

__all__ = ["body_shapes", "body_spheres", "sample_surface"]

_FOOT_R, _FOOT_HALF, _FOOT_X = 0.022, 0.05, 0.035  # the foot capsule (fractions of H)
_FOOT_Z = _FOOT_R - _hum._ANKLE


def body_shapes(H: float, b: float) -> list[tuple[int, np.ndarray, np.ndarray, float, float]]:
    """The humanoid's visual shapes for height ``H`` and build ``b``.

    Returns
    -------
    list of (frame, centre, axis, radius, cylinder length)
        As :class:`~hri_workbench.data.humanoid.Humanoid` builds them; length 0 is a sphere.
    """
    ex, ey, ez = np.eye(3)
    sh = (_hum._SHOULDER - _hum._HIP) * H
    lu, lf, lt, ls = _hum._UPPER_ARM * H, _hum._FOREARM * H, _hum._THIGH * H, _hum._SHIN * H
    out = [
        (0, np.zeros(3), ey, 0.060 * H * b, 0.09 * H * b),
        (FRAME["torso"], np.array([0.0, 0.045 * H * b, 0.13 * H]), ez, 0.060 * H * b, 0.20 * H),
        (FRAME["torso"], np.array([0.0, -0.045 * H * b, 0.13 * H]), ez, 0.060 * H * b, 0.20 * H),
        (FRAME["torso"], np.array([0.0, 0.0, sh]), ey, 0.045 * H * b, 0.20 * H * b),
        (FRAME["neck"], np.array([0.0, 0.0, 0.04 * H]), ez, 0.028 * H * b, 0.05 * H),
        (FRAME["head"], np.zeros(3), ez, _hum._HEAD_RADIUS * H, 0.0),
    ]
    for side in ("left", "right"):
        out += [
            (FRAME[f"{side}_upper_arm"], np.array([0, 0, -lu / 2]), ez, 0.026 * H * b, lu),
            (FRAME[f"{side}_forearm"], np.array([0, 0, -lf / 2]), ez, 0.022 * H * b, lf),
            (FRAME[f"{side}_hand"], np.array([0, 0, -0.045 * H]), ez, 0.020 * H * b, 0.04 * H),
            (FRAME[f"{side}_thigh"], np.array([0, 0, -lt / 2]), ez, 0.042 * H * b, lt),
            (FRAME[f"{side}_shin"], np.array([0, 0, -ls / 2]), ez, 0.030 * H * b, ls),
            (FRAME[f"{side}_foot"], np.array([_FOOT_X * H, 0, _FOOT_Z * H]), ex, _FOOT_R * H,
             2 * _FOOT_HALF * H),
        ]  # fmt: skip
    return out


def _surface_point(rng: np.random.Generator, centre, axis, r: float, L: float):
    """A uniform point on a capsule's surface (a sphere when L = 0) and its outward normal."""
    e1 = np.cross(axis, [0.3, 0.5, 0.8])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    if rng.uniform() * (2 * np.pi * r * L + 4 * np.pi * r * r) < 2 * np.pi * r * L:
        phi, z = rng.uniform(0, 2 * np.pi), rng.uniform(-L / 2, L / 2)
        nrm = np.cos(phi) * e1 + np.sin(phi) * e2
        return centre + z * axis + r * nrm, nrm
    nrm = rng.normal(size=3)
    nrm /= np.linalg.norm(nrm)
    return centre + np.sign(nrm @ axis or 1.0) * (L / 2) * axis + r * nrm, nrm


def _inside_another(pt, s: int, shapes) -> bool:
    """Whether ``pt`` lies inside a shape of the same frame as shape ``s`` (but ``s``)."""
    f = shapes[s][0]
    inside = False
    for s2, (f2, c2, a2, r2, L2) in enumerate(shapes):
        if s2 == s or f2 != f:
            continue
        z2 = np.clip((pt - c2) @ a2, -L2 / 2, L2 / 2)
        inside |= np.linalg.norm(pt - c2 - z2 * a2) < r2 - 1e-6
    return bool(inside)


def sample_surface(rng: np.random.Generator, H: float, b: float, n: int):
    """``n`` points on the body's surface, area-weighted.

    Points inside another shape of the same frame (the chest's overlapping capsules) are
    rejected.

    Returns
    -------
    frames : ndarray of int, shape (n,)
    offsets, normals : ndarray, shape (n, 3)
        The points and their outward normals in their frames.
    """
    shapes = body_shapes(H, b)
    area = np.array([2 * np.pi * r * L + 4 * np.pi * r * r for _, _, _, r, L in shapes])
    frames, offsets, normals = [], [], []
    while len(frames) < n:
        k = rng.choice(len(shapes), size=4 * n, p=area / area.sum())
        for s in k:
            f, c, a, r, L = shapes[s]
            pt, nrm = _surface_point(rng, c, a, r, L)
            if not _inside_another(pt, s, shapes):
                frames.append(f)
                offsets.append(pt)
                normals.append(nrm)
            if len(frames) == n:
                break
    return np.array(frames, dtype=np.int64), np.array(offsets), np.array(normals)


def body_spheres(H, b):
    """The body as spheres whose convex hulls are its shapes.

    The two end spheres of every capsule and the head, for the heights and builds (N,).

    Returns
    -------
    frames : ndarray of int, shape (m,)
    offsets : ndarray, shape (N, m, 3)
    radii : ndarray, shape (N, m)
    """
    H, b = np.atleast_1d(H), np.atleast_1d(b)
    offs, rads = [], []
    frames: list[int] = []
    for k in range(len(H)):
        frames, o, r = [], [], []
        for frame, c, a, rad, L in body_shapes(float(H[k]), float(b[k])):
            for e in (c,) if L == 0 else (c - a * L / 2, c + a * L / 2):
                frames.append(frame)
                o.append(e)
                r.append(rad)
        offs.append(o)
        rads.append(r)
    return np.array(frames, dtype=np.int64), np.array(offs), np.array(rads)
