r"""Activity and pose labels of the collective-activity data sets — thesis §2.7.

Dataset *A* (Choi et al. [25]) has five activities and eight body poses; dataset *B* (Choi and
Savarese [22]) six activities; dataset *A'* relabels *A* with one dominant activity per frame,
that of the largest group (:func:`dominant_labels`).

Pose convention
---------------
A pose is the body heading *relative to the line of sight*, binned into eight sectors of 45°.
Headings are world yaws on the ground plane: counter-clockwise seen from above (z up), 0 along
the world's +x. Let ``camera_yaw`` be the yaw of the viewing ray from the camera centre to the
person (for a person on the optical axis, the camera's own yaw) and

.. math:: \rho = \operatorname{wrap}(\text{heading} - \text{camera\_yaw}) \in [-\pi, \pi)

the heading relative to it: :math:`\rho = 0` walks away from the camera (``back``),
:math:`\rho = \pm\pi` faces it (``front``). For an upright camera (image x to the right of the
viewing direction, seen from above: a clockwise quarter turn), :math:`\rho = -\pi/2` faces the
image's right (``right``: the person would walk rightwards across the image, seen from their
left side) and :math:`\rho = +\pi/2` the image's left. Pose :math:`q` of :data:`POSES` is the
sector centred on

.. math:: \rho_q = -\frac{\pi}{2} - q\,\frac{\pi}{4}\qquad(q = 0, \dots, 7),

that is right (−90°), front-right (−135°), front (±180°), front-left (135°), left (90°),
back-left (45°), back (0°), back-right (−45°): "front-right" faces the camera and the image's
right. Sectors span ±22.5° about their centres, ``front`` wraps across ±π, and a heading exactly
on a boundary goes to the sector with the larger ``q`` (the centre angle decreases with ``q``;
boundaries are rare in floating point and the choice is only for determinism).

This is the convention of :func:`hri_workbench.activity.pairwise.pose_heading` (sector centre
:math:`\beta_q = (2 - q)\,\pi/4` counter-clockwise from the direction *towards* the camera,
i.e. :math:`\rho_q = \beta_q + \pi`); :func:`pose_heading` here is the inverse of
:func:`pose_bin` in terms of ``camera_yaw``.

Written by hand (two lines of modular arithmetic; no library defines these data sets' labels).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "ACTIVITIES",
    "POSES",
    "POSE_CENTRES",
    "dominant_labels",
    "pose_bin",
    "pose_heading",
    "wrap_angle",
]

#: Activity names per data set (thesis §2.7); labels are indices into these tuples.
ACTIVITIES: dict[str, tuple[str, ...]] = {
    "A": ("crossing", "waiting", "queueing", "walking", "talking"),
    "A'": ("crossing", "waiting", "queueing", "walking", "talking"),
    "B": ("gathering", "talking", "dismissal", "walking together", "chasing", "queueing"),
}

#: The eight discrete body poses (thesis §2.7), in the order of the sector index ``q``.
POSES: tuple[str, ...] = (
    "right", "front-right", "front", "front-left", "left", "back-left", "back", "back-right",
)  # fmt: skip

_SECTOR = np.pi / 4.0

#: (8,) the sector centres :math:`\\rho_q = -\\pi/2 - q\\pi/4`, wrapped into [−π, π), radians.
POSE_CENTRES = (np.arange(8) * -_SECTOR - np.pi / 2 + np.pi) % (2 * np.pi) - np.pi
POSE_CENTRES.setflags(write=False)


def wrap_angle(angle):
    """Angles wrapped into [−π, π)."""
    return (np.asarray(angle, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi


def pose_bin(heading, camera_yaw=np.pi / 2):
    """Discrete pose index (module docstring, *Pose convention*) of body headings.

    Parameters
    ----------
    heading : array_like of float
        World body yaw(s), radians (NaN: no pose).
    camera_yaw : array_like of float, default π/2
        Yaw of the viewing ray from the camera to each person (broadcast with ``heading``);
        the default is a camera looking along the world's +y.

    Returns
    -------
    ndarray of int64
        Indices into :data:`POSES`, ``heading``'s broadcast shape; −1 where the heading or the
        camera yaw is not finite.
    """
    h = np.asarray(heading, dtype=float)
    c = np.asarray(camera_yaw, dtype=float)
    rho = h - c
    ok = np.isfinite(rho)
    # q = (−π/2 − ρ) / (π/4), rounded to the nearest sector (half-way goes up: floor(x + ½))
    x = (-np.pi / 2 - np.where(ok, rho, 0.0)) / _SECTOR
    q = np.floor(x + 0.5).astype(np.int64) % 8
    return np.where(ok, q, -1)


def pose_heading(pose, camera_yaw=np.pi / 2):
    """World heading (radians, in [−π, π)) at the centre of pose sector(s) ``pose``.

    The inverse of :func:`pose_bin`: ``pose_bin(pose_heading(q, c), c) == q``.

    Parameters
    ----------
    pose : array_like of int
        Indices into :data:`POSES`.
    camera_yaw : array_like of float, default π/2
    """
    q = np.asarray(pose)
    if q.size and (not np.issubdtype(q.dtype, np.integer) or q.min() < 0 or q.max() > 7):
        raise ValueError(f"pose must be integers in 0..7, got {np.unique(q)}")
    return wrap_angle(np.asarray(camera_yaw, dtype=float) - np.pi / 2 - q * _SECTOR)


def dominant_labels(activity, group):
    """Dataset *A'* labels from dataset *A* labels (thesis §2.7).

    In each frame every present person gets the activity of the largest group present — the
    group with the most persons in that frame; ties go to the group whose activity has the
    lowest index (then, for equal activities, it makes no difference). A group's activity is
    its members' (the lowest index, should they differ).

    Parameters
    ----------
    activity : array_like of int, shape (T, P)
        Activity indices, −1 for an absent person (who does not count and stays −1).
    group : array_like of int, shape (T, P)
        Group ids of the persons (any integers; those of absent persons are ignored). A present
        person with a negative group id counts as a group of their own.

    Returns
    -------
    ndarray of int64, shape (T, P)
    """
    a = np.asarray(activity)
    g = np.asarray(group)
    if a.ndim != 2:
        raise ValueError(f"activity must have shape (T, P), got {a.shape}")
    if g.shape != a.shape:
        raise ValueError(f"group must have activity's shape {a.shape}, got {g.shape}")
    if not (np.issubdtype(a.dtype, np.integer) and np.issubdtype(g.dtype, np.integer)):
        raise ValueError(f"activity and group must be integers, got {a.dtype} and {g.dtype}")
    out = np.full(a.shape, -1, dtype=np.int64)
    for t in range(a.shape[0]):
        present = a[t] >= 0
        if not present.any():
            continue
        idx = np.flatnonzero(present)
        # a negative group id is a singleton: make it unique
        gid = np.where(g[t, idx] >= 0, g[t, idx], -1 - idx)
        groups, inverse, counts = np.unique(gid, return_inverse=True, return_counts=True)
        group_activity = np.array([a[t, idx[inverse == k]].min() for k in range(len(groups))])
        # largest count first, then the lowest activity index
        best = np.lexsort((group_activity, -counts))[0]
        out[t, idx] = group_activity[best]
    return out
