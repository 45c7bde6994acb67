"""Dataset *A*'s groups: one plan per group, for the five activities of [25].

Static groups (*waiting*, *queueing*, *talking*) are placed inside the ground region, their
people at least 1.2 m from other static groups' (a queue's ground includes its 2 m of advance);
moving groups (*crossing*, *walking*) pass through the view (:func:`~.paths.passes`), keeping
0.9 m from the static groups where they can. ``footprints`` (a list of (k, 2) arrays) holds the
ground the static groups placed so far occupy.
"""

from __future__ import annotations

import numpy as np

from .paths import crossing_path, formation_cluster, formation_rows, passes, walking_path
from .staging import (
    GROUND_REGION,
    QUEUE_ADVANCE,
    Plan,
    circle_slots,
    queue,
    queue_line,
    slow_noise,
    spots_in_disc,
    stand,
    talk,
    unit,
)

__all__ = ["MOVING", "group_plan"]

#: Dataset A's activities whose groups move through the view (the others stand).
MOVING = ("crossing", "walking")

_X0, _X1, _Y0, _Y1 = GROUND_REGION


def _place(rng, spots, footprints, extra=None, margin=1.2):
    """A random offset putting a static group inside the ground region, clear of the others.

    ``spots`` (n, 2) are around the origin; the group keeps ``margin`` metres from the other
    static groups' footprints (their points) and then joins them; ``extra`` are further points
    the group will occupy (a queue's advance). None when there is no room.
    """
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


def _waiting(plan, n, rng, dt, T, footprints) -> bool:
    """Standing loosely (≥ 0.7 m apart) in a disc, facing one direction, looking around."""
    spots = spots_in_disc(rng, n, np.zeros(2), 0.15 + 0.35 * np.sqrt(n))
    c = _place(rng, spots, footprints)
    if c is None:
        return False
    facing = rng.uniform(-np.pi, np.pi) + rng.normal(0, 0.15, n)
    stand(plan, 0, T, spots + c, facing, rng, dt)
    plan.look[:] = plan.facing + slow_noise(rng, T, n, dt, 0.6, (5, 12))
    return True


def _queueing(plan, n, rng, dt, T, footprints) -> bool:
    direction = rng.uniform(-np.pi, np.pi)
    spots = queue_line(rng, n, np.zeros(2), direction)
    c = _place(rng, spots, footprints, extra=spots[:1] + QUEUE_ADVANCE * unit(direction))
    if c is None:
        return False
    queue(plan, 0, T, spots + c, direction, rng, dt)
    return True


def _talking(plan, n, rng, dt, T, footprints) -> bool:
    slots = circle_slots(rng, n, np.zeros(2))
    c = _place(rng, slots, footprints)
    if c is None:
        return False
    talk(plan, 0, T, slots + c, c, rng, dt)
    return True


def _crossing(plan, n, rng, dt, T, footprints) -> bool:
    """A loose cluster walking across the view, 1.2–1.6 m/s, coming back along other lanes."""
    passes(plan, n, rng, dt, T, lambda: crossing_path(rng), (1.2, 1.6),
           formation_cluster(rng, n), footprints)  # fmt: skip
    return True


def _walking(plan, n, rng, dt, T, footprints) -> bool:
    """Side-by-side pairs walking 1.0–1.4 m/s towards or away from the camera."""
    passes(plan, n, rng, dt, T, lambda: walking_path(rng), (1.0, 1.4),
           formation_rows(rng, n), footprints)  # fmt: skip
    return True


_STAGE = {
    "waiting": _waiting,
    "queueing": _queueing,
    "talking": _talking,
    "crossing": _crossing,
    "walking": _walking,
}


def group_plan(activity: str, n: int, rng, dt, T, footprints) -> Plan | None:
    """The plan of one dataset-A group of ``n`` people (None when a static group finds no room)."""
    plan = Plan.empty(T, n, dt)
    if not _STAGE[activity](plan, n, rng, dt, T, footprints):
        return None
    plan.reset[0] = True
    return plan
