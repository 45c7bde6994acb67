"""Moving groups: paths parameterised by arc length, formations, and passes through the view.

A moving group follows a :class:`Path` in formation (:func:`follow`): each person keeps a lag
behind the lead point and a lateral offset from the path. Dataset *A*'s moving groups make
repeated passes (:func:`passes`) along fresh paths that enter and leave the view — *crossing*
from side to side (:func:`crossing_path`), *walking* from under the camera to a far side exit or
back (:func:`walking_path`) — keeping clear of the static groups where they can.
"""

from __future__ import annotations

import numpy as np

from .staging import GROUND_REGION, Plan, slow_noise, unit

__all__ = [
    "Path",
    "bezier",
    "catmull_rom",
    "crossing_path",
    "follow",
    "formation_cluster",
    "formation_rows",
    "passes",
    "walking_path",
]

_X0, _X1, _Y0, _Y1 = GROUND_REGION
_SIDE_EXIT = 7.5  # |x| of the lanes' ends (out of view at the region's depths)
_BOTTOM = 0.5  # y of the entries/exits under the camera (out of view)


def bezier(p0, p1, p2, n=200):
    """``n`` points (n, 2) of the quadratic Bézier curve of control points p0, p1, p2."""
    s = np.linspace(0, 1, n)[:, None]
    return (1 - s) ** 2 * p0 + 2 * s * (1 - s) * p1 + s**2 * p2


def catmull_rom(points, n_per=60):
    """The Catmull–Rom spline through ``points`` (k, 2), ``n_per`` points per segment."""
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


class Path:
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
        """Positions (..., 2) and tangent yaws (...) at arc lengths ``s``.

        Clamped to the ends of an open path, wrapped on a closed one.
        """
        s = np.asarray(s, dtype=float)
        a, b = self._xy(s + 0.05), self._xy(s - 0.05)
        tan = np.arctan2(a[..., 1] - b[..., 1], a[..., 0] - b[..., 0])
        return self._xy(s), tan


def follow(plan, t0, t1, path, speed, lag, lateral, start_time, rng, vmax_factor=1.5,
           present_on_path=True):  # fmt: skip
    """People following ``path`` in formation during frames [t0, t1).

    Person j is ``lag[j]`` behind the lead point (arc length speed·(t − start_time)) and
    ``lateral[j]`` to its left. With ``present_on_path`` (on an open path), a person is present
    only while on the path, and teleports to it when they first appear.

    Returns
    -------
    ndarray, shape (T, n)
        Each person's arc length per frame.
    """
    T = t1 - t0
    n = len(lag)
    t = (np.arange(T) * plan.dt)[:, None]
    s = speed * (t - start_time) - lag[None]
    xy, tan = path.at(s)
    normal = tan + np.pi / 2
    pos = xy + lateral[None, :, None] * unit(normal)
    pos += np.stack([slow_noise(rng, T, n, plan.dt, 0.04, (3, 8)) for _ in range(2)], -1)
    plan.target[t0:t1] = pos
    plan.vmax[t0:t1] = vmax_factor * speed
    plan.facing[t0:t1] = tan
    if present_on_path and not path.closed:
        on = (s >= 0) & (s <= path.length)
        plan.present[t0:t1] = on
        first = on & ~np.vstack([np.zeros((1, n), dtype=bool), on[:-1]])
        plan.reset[t0:t1] |= first
    return s


def formation_cluster(rng, n):
    """Lags and lateral offsets (n,) of a loose walking cluster (≥ 0.6 m apart)."""
    pts = []
    while len(pts) < n:
        q = np.array([rng.uniform(0.0, 0.5 + 0.45 * n), rng.uniform(-0.8, 0.8)])
        if all(np.linalg.norm(q - r) >= 0.6 for r in pts):
            pts.append(q)
    pts = np.array(pts)
    return pts[:, 0] - pts[:, 0].min(), pts[:, 1]


def formation_rows(rng, n, per_row=2):
    """Lags and lateral offsets (n,) of side-by-side rows (0.6–0.75 m apart, rows 0.9–1.3 m)."""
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


def _clear_path(make_path, footprints):
    """A fresh path that avoids the static groups (the last of 20 tries otherwise)."""
    for _ in range(20):
        path = make_path()
        if _avoids(path.pts, footprints):
            break
    return path


def passes(plan, n, rng, dt, T, make_path, speed_range, formation, footprints):
    """Repeated passes of a moving group along fresh paths (entering and leaving the view).

    Parameters
    ----------
    plan : Plan
        Filled for all its T frames; the people are absent between passes.
    n : int
        People of the group.
    rng : numpy Generator
    dt : float
    T : int
    make_path : callable
        () -> Path, a fresh path.
    speed_range : (float, float)
        The group's speed is drawn from it for each pass.
    formation : (array, array)
        Lags and lateral offsets (:func:`formation_cluster`, :func:`formation_rows`).
    footprints : list of arrays (k, 2)
        The points the static groups occupy.
    """
    lag, lat = formation
    t_sec = 0.0
    first = True
    plan.present[:] = False
    while t_sec < T * dt:
        path = _clear_path(make_path, footprints)
        v = rng.uniform(*speed_range)
        dur = (path.length + lag.max()) / v
        start = rng.uniform(-0.7 * dur, 2.0) if first else t_sec + rng.uniform(1.0, 4.0)
        end = start + dur
        k0, k1 = max(0, int(np.floor(start / dt))), min(T, int(np.ceil(end / dt)) + 1)
        if k0 < T and k1 > k0:
            sub = Plan.empty(k1 - k0, n, dt)
            follow(sub, 0, k1 - k0, path, v, lag, lat, start - k0 * dt, rng)
            for name in ("target", "vmax", "facing", "reset", "gesture", "look"):
                getattr(plan, name)[k0:k1] = getattr(sub, name)
            plan.present[k0:k1] = sub.present
        t_sec = end
        first = False


def crossing_path(rng):
    """A lane across the view, side to side (x = ∓7.5 → ±7.5), drifting by up to ±1 m in y."""
    side = rng.choice([-1.0, 1.0])
    y0 = rng.uniform(_Y0 + 0.5, _Y1 - 0.5)
    y1 = np.clip(y0 + rng.uniform(-1.0, 1.0), _Y0, _Y1)
    p0, p2 = np.array([side * _SIDE_EXIT, y0]), np.array([-side * _SIDE_EXIT, y1])
    p1 = (p0 + p2) / 2 + rng.normal(0, 0.3, 2)
    return Path(bezier(p0, p1, p2))


def walking_path(rng):
    """A curved path from under the camera to a far side exit, or back."""
    near = np.array([rng.uniform(-2.5, 2.5), _BOTTOM])
    far = np.array([rng.choice([-1.0, 1.0]) * _SIDE_EXIT, rng.uniform(8.5, 10.5)])
    via = np.array([rng.uniform(-2.5, 2.5), rng.uniform(6.5, 9.0)])
    pts = bezier(near, via, far)
    return Path(pts if rng.uniform() < 0.5 else pts[::-1])
