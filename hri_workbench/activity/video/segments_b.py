"""Dataset *B*'s activities: frames of one group's plan, staged fresh or continuing a formation.

A *B* sequence holds one group doing one activity, which may change once
(:data:`NEXT_ACTIVITIES`: gathering → talking or dismissal, talking → dismissal or walking
together, walking together → talking or chasing, chasing → walking together, queueing →
dismissal or walking together). :func:`fill_segment` stages one activity over frames
[t0, t1): without a start state the people are placed (teleported) at frame t0; with one
(where they stand and which way they face when the previous activity ends) they walk from
there into the new formation.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..labels import wrap_angle
from .paths import Path, catmull_rom, follow, formation_rows
from .staging import (
    GROUND_REGION,
    REGION_CENTRE,
    circle_slots,
    queue,
    queue_line,
    stand,
    talk,
    unit,
)

__all__ = ["NEXT_ACTIVITIES", "fill_segment"]

#: The activities that can follow each of dataset B's (a change of activity in a sequence).
NEXT_ACTIVITIES = {
    "gathering": ("talking", "dismissal"),
    "talking": ("dismissal", "walking together"),
    "dismissal": (),
    "walking together": ("talking", "chasing"),
    "chasing": ("walking together",),
    "queueing": ("dismissal", "walking together"),
}

_X0, _X1, _Y0, _Y1 = GROUND_REGION


class _Start(NamedTuple):
    """Where the people stand (n, 2) and which way they face (n,) when an activity starts."""

    xy: np.ndarray
    heading: np.ndarray | None


def _well_in_view(q) -> bool:
    """Whether a ground point is in the region and in the default camera's view.

    With room for a row of people (the view is about 0.5 y + 0.7 m wide on each side at
    depth y).
    """
    return bool(_Y0 + 0.5 < q[1] < _Y1 and abs(q[0]) < min(_X1, 0.5 * q[1] - 0.3))


def _centre(rng, start_xy=None, spread=1.5):
    """Where the group gathers: around its start positions, or a random point near the middle."""
    if start_xy is not None:
        c = start_xy.mean(0)
        return np.clip(c, [_X0 + 1.5, _Y0 + 1.0], [_X1 - 1.5, _Y1 - 1.0])
    return REGION_CENTRE + rng.uniform(-spread, spread, 2) * [1.0, 0.7]


def _talking(plan, t0, t1, rng, dt, start: _Start | None):
    """On a circle facing its centre; a group arriving walks to its places first (3 s)."""
    start_xy = None if start is None else start.xy
    n = plan.target.shape[1]
    fresh = start_xy is None
    c = _centre(rng, start_xy)
    order = None if fresh else np.arctan2(*(start_xy - c).T[::-1])
    slots = circle_slots(rng, n, c, order=order)
    talk(plan, t0, t1, slots, c, rng, dt)
    plan.vmax[t0:t1] = 0.5 if fresh else 1.1
    if not fresh:  # walk to the slots first, then the fidget speed
        plan.vmax[t0 + int(3.0 / dt) : t1] = 0.5


def _queueing(plan, t0, t1, rng, dt, start: _Start | None):
    """A single-file line; a group arriving takes its places in the order it stands (4 s)."""
    start_xy = None if start is None else start.xy
    n = plan.target.shape[1]
    fresh = start_xy is None
    direction = rng.uniform(-np.pi, np.pi)
    c = _centre(rng, start_xy, spread=1.0)
    spots = queue_line(rng, n, c - 0.5 * unit(direction), direction)
    if not fresh:  # the person furthest ahead goes first
        ahead = np.argsort(-(start_xy @ unit(direction)))
        spots = spots[np.argsort(ahead)]
    queue(plan, t0, t1, spots, direction, rng, dt)
    if not fresh:
        plan.vmax[t0 : t0 + int(4.0 / dt)] = 1.1


def _gathering(plan, t0, t1, rng, dt, start: _Start | None):
    """Walking in to a circle of radius 0.55–0.8 m around a meeting point, facing its centre.

    From 3–5 m away (a group arriving: from where it is), 1.0–1.4 m/s, 0–2 s apart.
    """
    start_xy = None if start is None else start.xy
    n = plan.target.shape[1]
    m = _centre(rng, None, spread=1.2)
    ang = rng.uniform(0, 2 * np.pi) + 2 * np.pi * np.arange(n) / n + rng.uniform(-0.4, 0.4, n)
    if start_xy is None:
        start_xy = m + rng.uniform(3.0, 5.0, n)[:, None] * unit(ang)
    else:
        ang = np.arctan2(start_xy[:, 1] - m[1], start_xy[:, 0] - m[0])
    slots = circle_slots(rng, n, m, radius=rng.uniform(0.55, 0.8), order=ang)
    delay = (rng.uniform(0.0, 2.0, n) / dt).astype(int)
    face = np.arctan2(m[1] - slots[:, 1], m[0] - slots[:, 0])
    stand(plan, t0, t1, slots, face, rng, dt, sway=0.015, fidget=0.05, steps=False)
    v = rng.uniform(1.0, 1.4, n)
    for j in range(n):
        k = min(t1, t0 + delay[j])
        plan.target[t0:k, j] = start_xy[j]
        plan.facing[t0:k, j] = face[j]
        plan.vmax[t0:t1, j] = v[j]


def _dismissal(plan, t0, t1, rng, dt, start: _Start | None):
    """Standing close together, then walking outward until out of the scene.

    On a circle of radius 0.45–0.65 m for 1.5–3 s (a group arriving: where it is, 0.5–1 s),
    then outward (±0.3 rad), 1.1–1.6 m/s, 0–1 s apart.
    """
    start_xy = None if start is None else start.xy
    n = plan.target.shape[1]
    if start_xy is None:
        c = _centre(rng, None, spread=1.2)
        slots = circle_slots(rng, n, c, radius=rng.uniform(0.45, 0.65))
        hold = int(rng.uniform(1.5, 3.0) / dt)
    else:
        c = start_xy.mean(0)
        slots = start_xy.copy()
        hold = int(rng.uniform(0.5, 1.0) / dt)
    face = np.arctan2(c[1] - slots[:, 1], c[0] - slots[:, 0])
    stand(plan, t0, t1, slots, face, rng, dt, sway=0.015, fidget=0.05, steps=False)
    out = np.arctan2(slots[:, 1] - c[1], slots[:, 0] - c[0]) + rng.normal(0, 0.3, n)
    go = t0 + hold + (rng.uniform(0.0, 1.0, n) / dt).astype(int)
    v = rng.uniform(1.1, 1.6, n)
    for j in range(n):
        k = min(go[j], t1)
        plan.target[k:t1, j] = c + 12.0 * unit(out[j])
        plan.vmax[k:t1, j] = v[j]
        plan.facing[k:t1, j] = out[j]


def _waypoints(rng, start, heading, length):
    """Waypoints 3.5–5 m apart, until ``length`` metres are covered.

    Each turns by up to 0.5 rad, or back towards the region's centre by up to 0.8 rad where the
    next one would leave the view.
    """
    h = heading
    pts = [start]
    total = 0.0
    while total < length:
        step = rng.uniform(3.5, 5.0)
        q = pts[-1] + step * unit(h)
        if not _well_in_view(q):
            home = np.arctan2(*(REGION_CENTRE - pts[-1])[::-1])
            h = h + np.clip(wrap_angle(home - h), -0.8, 0.8)
        else:
            h = h + rng.uniform(-0.5, 0.5)
        q = pts[-1] + step * unit(h)
        total += step
        pts.append(q)
    return pts


def _walking_together(plan, t0, t1, rng, dt, start: _Start | None):
    """Side by side along a smooth path through the view.

    One row (two rows over three people), 0.6–0.75 m apart, 1.0–1.3 m/s; a group arriving
    keeps its mean heading.
    """
    start_xy = None if start is None else start.xy
    n = plan.target.shape[1]
    T = t1 - t0
    c = _centre(rng, start_xy)
    lag, lat = formation_rows(rng, n, per_row=3 if n <= 3 else 2)
    v = rng.uniform(1.0, 1.3)
    length = v * T * dt + lag.max() + 4.0
    h = rng.uniform(-np.pi, np.pi)
    if start is not None and start.heading is not None:
        h = float(np.angle(np.exp(1j * start.heading).mean()))
    path = Path(catmull_rom(_waypoints(rng, c - 1.0 * unit(h), h, length)))
    follow(plan, t0, t1, path, v, lag - lag.min(), lat, -lag.max() / v - 1.0 / v, rng,
           vmax_factor=1.6, present_on_path=False)  # fmt: skip


def _chase_positions(rng, n, T, dt):
    """Arc lengths (T, n) on a loop of the chased and their chasers.

    One or two chasers run 2.5–3.3 m/s after the others (2.2–2.8 m/s), at least 0.9 m behind;
    who chases is random.
    """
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
    perm = rng.permutation(n)
    return s[:, perm]


def _chasing(plan, t0, t1, rng, dt, start: _Start | None):
    """Running the same way round a loop of 2.5–3.5 × 1.5–2.0 m semi-axes."""
    start_xy = None if start is None else start.xy
    n = plan.target.shape[1]
    c = _centre(rng, start_xy, spread=0.8)
    a, bb = rng.uniform(2.5, 3.5), rng.uniform(1.5, 2.0)
    c = np.clip(c, [_X0 + a - 0.5, _Y0 + bb], [_X1 - a + 0.5, _Y1 - bb])
    way = rng.choice([-1.0, 1.0])
    th = way * np.linspace(0, 2 * np.pi, 400, endpoint=False)
    loop = c + np.stack([a * np.cos(th), bb * np.sin(th)], -1)
    path = Path(loop, closed=True)
    xy, tan = path.at(_chase_positions(rng, n, t1 - t0, dt))
    lat = rng.uniform(-0.4, 0.4, n)
    plan.target[t0:t1] = xy + lat[None, :, None] * unit(tan + np.pi / 2)
    plan.vmax[t0:t1] = 4.0
    plan.facing[t0:t1] = tan


_STAGE = {
    "talking": _talking,
    "queueing": _queueing,
    "gathering": _gathering,
    "dismissal": _dismissal,
    "walking together": _walking_together,
    "chasing": _chasing,
}


def fill_segment(activity, plan, t0, t1, rng, dt, start_xy=None, start_heading=None):
    """Fill frames [t0, t1) of ``plan`` with a dataset-B activity (module docstring).

    Parameters
    ----------
    activity : str
        One of ``ACTIVITIES["B"]``.
    plan : Plan
    t0, t1 : int
    rng : numpy Generator
    dt : float
    start_xy : array (n, 2), optional
        Where the people stand at t0 (None: placed afresh).
    start_heading : array (n,), optional
        Their headings at t0.
    """
    start = None if start_xy is None else _Start(start_xy, start_heading)
    _STAGE[activity](plan, t0, t1, rng, dt, start)
    if start is None:
        plan.reset[t0] = True
