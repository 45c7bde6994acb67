"""Behaviours of standing groups: the per-frame instructions (:class:`Plan`) of their people.

A behaviour fills frames of a :class:`Plan` — for every person a target point, a top speed, a
facing, whether present, a gesture level and where the head looks — and :mod:`.motion` steers
the people along it. Here: the ground region, standing (small sways, heading fidgets and an
occasional weight-shift step), talking on a circle facing its centre (one speaker at a time),
and a single-file queue that shuffles forward as a wave from its front. Moving groups follow
paths (:mod:`.paths`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "GROUND_REGION",
    "QUEUE_ADVANCE",
    "REGION_CENTRE",
    "Plan",
    "circle_slots",
    "queue",
    "queue_line",
    "slow_noise",
    "spots_in_disc",
    "stand",
    "talk",
    "unit",
]

#: The ground region of the activities, (x0, x1, y0, y1) metres.
GROUND_REGION = (-4.0, 4.0, 3.5, 9.5)
_X0, _X1, _Y0, _Y1 = GROUND_REGION
#: The middle of the ground region.
REGION_CENTRE = np.array([(_X0 + _X1) / 2, (_Y0 + _Y1) / 2])
#: A queue shuffles forward by at most this (metres).
QUEUE_ADVANCE = 2.0


@dataclass
class Plan:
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
    def empty(cls, T, n, dt) -> Plan:
        """A plan of people present throughout, at the origin, with no instructions yet."""
        return cls(
            target=np.zeros((T, n, 2)), vmax=np.full((T, n), 1.5), facing=np.full((T, n), np.nan),
            present=np.ones((T, n), dtype=bool), reset=np.zeros((T, n), dtype=bool),
            gesture=np.zeros((T, n)), look=np.full((T, n), np.nan), dt=float(dt),
        )  # fmt: skip

    def truncated(self, k: int) -> Plan:
        """The plan's first ``k`` frames."""
        arrays = {
            name: getattr(self, name)[:k]
            for name in ("target", "vmax", "facing", "present", "reset", "gesture", "look")
        }
        return Plan(**arrays, dt=self.dt)


def unit(a):
    """Unit vectors (..., 2) of the yaws ``a``."""
    a = np.asarray(a, dtype=float)
    return np.stack([np.cos(a), np.sin(a)], -1)


def slow_noise(rng, T, n, dt, amplitude, periods=(4.0, 10.0)):
    """Smooth noise (T, n): a sum of two sinusoids of random periods and phases."""
    t = np.arange(T)[:, None] * dt
    out = np.zeros((T, n))
    for _ in range(2):
        per = rng.uniform(*periods, n)
        out += np.sin(2 * np.pi * t / per + rng.uniform(0, 2 * np.pi, n))
    return amplitude * out / 2


def spots_in_disc(rng, n, centre, radius, min_dist=0.7):
    """``n`` random points (n, 2) of a disc, ``min_dist`` apart (the disc widens if too tight)."""
    pts = []
    for _ in range(2000):
        q = centre + radius * np.sqrt(rng.uniform()) * unit(rng.uniform(0, 2 * np.pi))
        if all(np.linalg.norm(q - r) >= min_dist for r in pts):
            pts.append(q)
            if len(pts) == n:
                return np.array(pts)
    radius *= 1.3  # too tight: widen (rare)
    return spots_in_disc(rng, n, centre, radius, min_dist)


def _weight_shifts(rng, spots, T, dt):
    """Targets (T, n, 2) at ``spots`` with a 0.15 m step every 5–12 s (at most 0.2 m away)."""
    target = spots[None].repeat(T, 0).astype(float)
    for j in range(len(spots)):
        t = rng.uniform(3.0, 10.0)
        while t < T * dt:
            k = int(t / dt)
            target[k:, j] += 0.15 * unit(rng.uniform(0, 2 * np.pi))
            target[k:, j] = spots[j] + np.clip(target[k:, j] - spots[j], -0.2, 0.2)
            t += rng.uniform(5.0, 12.0)
    return target


def stand(plan, t0, t1, spots, facing, rng, dt, sway=0.025, fidget=0.12, steps=True):
    """People standing at ``spots`` (n, 2) facing ``facing`` (n,) during frames [t0, t1).

    Small sways, slow heading fidgets and (``steps``) occasional weight-shift steps.
    """
    T = t1 - t0
    n = len(spots)
    if T <= 0:
        return
    if steps:
        target = _weight_shifts(rng, spots, T, dt)
    else:
        target = spots[None].repeat(T, 0).astype(float)
    target += np.stack([slow_noise(rng, T, n, dt, sway, (2, 6)) for _ in range(2)], -1)
    plan.target[t0:t1] = target
    plan.vmax[t0:t1] = 0.5
    plan.facing[t0:t1] = facing[None] + slow_noise(rng, T, n, dt, fidget)


def circle_slots(rng, n, centre, radius=None, order=None):
    """Places (n, 2) on a circle around ``centre``, evenly spread with some jitter.

    The radius is 0.55–0.75 m + 0.1 m per person over three (two people: 1.0–1.3 m apart)
    unless given; ``order`` (n,) keeps the people's angular order around the centre.
    """
    if radius is None:
        if n == 2:
            radius = rng.uniform(1.0, 1.3) / 2
        else:
            radius = rng.uniform(0.55, 0.75) + 0.1 * max(n - 3, 0)
    ang = rng.uniform(0, 2 * np.pi) + 2 * np.pi * np.arange(n) / n + rng.uniform(-0.2, 0.2, n)
    if order is not None:
        ang = np.sort(ang)[np.argsort(np.argsort(order))]
    return centre + radius * unit(ang)


def talk(plan, t0, t1, spots, centre, rng, dt):
    """Standing on a circle facing the centre, one speaker at a time gesturing.

    Turns of 2–5 s; the others look at the speaker.
    """
    n = len(spots)
    face = np.arctan2(centre[1] - spots[:, 1], centre[0] - spots[:, 0])
    face = face + rng.normal(0, 0.08, n)
    stand(plan, t0, t1, spots, face, rng, dt, sway=0.015, fidget=0.05, steps=False)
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


def queue_line(rng, n, centre, direction):
    """Places (n, 2) of a single-file line along ``direction``, front first, 0.6–1.0 m apart."""
    gaps = rng.uniform(0.6, 1.0, max(n - 1, 0))
    along = np.concatenate([[0.0], -np.cumsum(gaps)])
    along -= along.mean()
    u = unit(direction)
    v = np.array([-u[1], u[0]])
    return centre + along[:, None] * u + rng.uniform(-0.04, 0.04, n)[:, None] * v


def queue(plan, t0, t1, spots, direction, rng, dt):
    """A single-file line facing ``direction``, shuffling forward now and then (a wave).

    Every 4–8 s the queue moves forward by 0.3–0.6 m, from the front, 0.4 s per person.
    """
    n = len(spots)
    T = t1 - t0
    stand(plan, t0, t1, spots, np.full(n, direction), rng, dt, sway=0.015, fidget=0.05,
          steps=False)  # fmt: skip
    u = unit(direction)
    advance = np.zeros((T, n))
    total, t = 0.0, rng.uniform(2.0, 6.0)
    while t < T * dt and total < QUEUE_ADVANCE - 0.6:
        d = rng.uniform(0.3, 0.6)
        total += d
        for j in range(n):  # spots are ordered front first
            k = int((t + 0.4 * j) / dt)
            advance[k:, j] += d
        t += rng.uniform(4.0, 8.0)
    plan.target[t0:t1] += advance[..., None] * u
    plan.vmax[t0:t1] = 0.8
    plan.facing[t0:t1] = direction + slow_noise(rng, T, n, dt, 0.05)
