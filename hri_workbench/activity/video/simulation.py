"""Staging one synthetic sequence: groups, people, their trajectories and annotations.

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
replacement); the moving groups enter and leave the view and pass in front of the static ones
(:mod:`.groups_a`). Dataset *B* sequences hold one group doing one activity; with probability
½ the activity changes once, between 35 % and 65 % of the sequence, to one that can follow it
(:mod:`.segments_b`): the people walk from where they are into the new formation.

Everything is drawn from the seed, each part from its own stream (``[seed, k]``): the groups'
plans from ``seed``, the camera from k = 1, the people's bodies and looks from k = 2, their
tracked points from ``[seed, 3, person]`` and their gestures from ``[seed, 4, column]``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ...data import humanoid as _hum
from ...validation import check_choice, check_int, check_real
from ..labels import ACTIVITIES, wrap_angle
from .annotation import annotate
from .camera import make_camera
from .groups_a import MOVING, group_plan
from .motion import IDLE_POSTURES, arm_angles, realise
from .segments_b import NEXT_ACTIVITIES, fill_segment
from .sequence import ANNOTATION_EVERY, FPS, ActivitySequence, dominant_sequence
from .shapes import sample_surface
from .staging import Plan

__all__ = ["N_TRACK_POINTS", "simulate"]

#: Points tracked per person by default.
N_TRACK_POINTS = 32

_SCENE_BOUNDS = (-7.6, 7.6, 0.0, 13.0)  # dispersing people leave the scene beyond these


@dataclass
class _Groups:
    """The plans of a sequence's groups, with each group's activity and id per frame."""

    plans: list[Plan]
    activity: list[np.ndarray]  # (T, n) each
    group: list[np.ndarray]  # (T, n) each


@dataclass
class _People:
    """Everyone's body, looks and tracked points (one row per person)."""

    height: np.ndarray  # (P,)
    build: np.ndarray  # (P,)
    colour: np.ndarray  # (P, 3)
    seed: np.ndarray  # (P,)
    style: np.ndarray  # (P,) idle posture
    track_link: np.ndarray  # (P, S)
    track_offset: np.ndarray  # (P, S, 3)
    track_normal: np.ndarray  # (P, S, 3)


def _check_arguments(dataset, n_frames, fps, n_points, n_people) -> tuple[str, int, int]:
    """The base data set ("A" or "B") and the range of people; ValueError naming a bad one."""
    check_choice(dataset, "dataset", tuple(ACTIVITIES))
    check_int(n_frames, "n_frames", low=2)
    check_real(fps, "fps", low=0.0, low_open=True)
    check_int(n_points, "n_points", low=1)
    base = "A" if dataset == "A'" else dataset
    lo, hi = n_people if n_people is not None else ((2, 5) if base == "A" else (3, 6))
    check_int(lo, "n_people[0]", low=1)
    check_int(hi, "n_people[1]", low=lo)
    return base, int(lo), int(hi)


def _random_camera(seed, size) -> dict:
    """The sequence's camera: 2.6–3.4 m high, pitched 20–30°, within ±5° of +y."""
    cam_rng = np.random.default_rng([int(seed), 1])
    return make_camera(
        size,
        height=cam_rng.uniform(2.6, 3.4),
        pitch_deg=cam_rng.uniform(20.0, 30.0),
        yaw_deg=90.0 + cam_rng.uniform(-5.0, 5.0),
    )


def _activities_a(rng, n_groups, activities) -> list[str]:
    """Dataset A's group activities: drawn without replacement, or the ones forced."""
    labels = ACTIVITIES["A"]
    if activities is not None:
        chosen = list(activities)
        if not chosen or any(a not in labels for a in chosen):
            raise ValueError(f"activities must be names of {labels}, got {activities}")
        return chosen
    g_lo, g_hi = n_groups
    check_int(g_lo, "n_groups[0]", low=1, high=len(labels))
    check_int(g_hi, "n_groups[1]", low=g_lo, high=len(labels))
    k = int(rng.integers(g_lo, g_hi + 1))
    return [labels[j] for j in rng.choice(len(labels), size=k, replace=False)]


def _groups_a(rng, T, dt, people, n_groups, activities) -> _Groups:
    """Dataset A's groups: the static ones first (they claim their ground), then the moving."""
    lo, hi = people
    labels = ACTIVITIES["A"]
    chosen = _activities_a(rng, n_groups, activities)
    out = _Groups([], [], [])
    footprints: list = []
    for g in sorted(range(len(chosen)), key=lambda g: chosen[g] in MOVING):
        n = int(rng.integers(lo, hi + 1))
        plan = None
        for _ in range(5):
            plan = group_plan(chosen[g], n, rng, dt, T, footprints)
            if plan is not None:
                break
            n = max(lo, n - 1)
        if plan is None:
            continue  # no room left for a static group (rare): drop it
        out.plans.append(plan)
        out.activity.append(np.full((T, n), labels.index(chosen[g])))
        out.group.append(np.full((T, n), g))
    return out


def _activities_b(rng, p_change, activities) -> list[str]:
    """Dataset B's one or two activities (a change): drawn, or the ones forced."""
    labels = ACTIVITIES["B"]
    if activities is None:
        first = labels[int(rng.integers(len(labels)))]
        chosen = [first]
        if NEXT_ACTIVITIES[first] and rng.uniform() < p_change:
            chosen.append(NEXT_ACTIVITIES[first][int(rng.integers(len(NEXT_ACTIVITIES[first])))])
        return chosen
    chosen = list(activities)
    if not 1 <= len(chosen) <= 2 or any(a not in labels for a in chosen):
        raise ValueError(f"activities must be one or two names of {labels}, got {activities}")
    if len(chosen) == 2 and chosen[1] not in NEXT_ACTIVITIES[chosen[0]]:
        raise ValueError(f"{chosen[1]!r} cannot follow {chosen[0]!r}; it may follow with "
                         f"{NEXT_ACTIVITIES[chosen[0]]}")  # fmt: skip
    return chosen


def _group_b(rng, T, dt, people, p_change, activities) -> _Groups:
    """Dataset B's group; after a change of activity the people go on from where they are."""
    lo, hi = people
    labels = ACTIVITIES["B"]
    n = int(rng.integers(lo, hi + 1))
    chosen = _activities_b(rng, p_change, activities)
    cut = T if len(chosen) == 1 else min(max(int(rng.uniform(0.35, 0.65) * T), 1), T - 1)
    plan = Plan.empty(T, n, dt)
    fill_segment(chosen[0], plan, 0, cut, rng, dt)
    act = np.full((T, n), labels.index(chosen[0]))
    if cut < T:
        pos, head, *_ = realise(plan.truncated(cut), np.full(n, 1.7), dt)
        fill_segment(chosen[1], plan, cut, T, rng, dt, pos[-1], head[-1])
        act[cut:] = labels.index(chosen[1])
    return _Groups([plan], [act], [np.zeros((T, n), dtype=np.int64)])


def _draw_people(seed, P: int, n_points: int) -> _People:
    """Everyone's body, looks, idle posture and tracked points.

    Bodies from :data:`~hri_workbench.data.humanoid.BODY_SHAPES` (children rarer).
    """
    rng = np.random.default_rng([int(seed), 2])
    shapes = list(_hum.BODY_SHAPES.values())
    weights = np.array([0.3 if s.height < 1.5 else 1.0 for s in shapes])
    pick = rng.choice(len(shapes), size=P, p=weights / weights.sum())
    heights = np.array([shapes[k].height for k in pick]) * rng.uniform(0.97, 1.03, P)
    builds = np.array([shapes[k].build for k in pick]) * rng.uniform(0.95, 1.05, P)
    colour = rng.uniform(0.1, 0.9, (P, 3))
    person_seed = rng.integers(0, 2**31 - 1, P)
    style = rng.choice(len(IDLE_POSTURES), size=P, p=[0.5, 0.2, 0.15, 0.15])
    track_link = np.zeros((P, n_points), dtype=np.int64)
    track_offset = np.zeros((P, n_points, 3))
    track_normal = np.zeros((P, n_points, 3))
    for j in range(P):
        tr = np.random.default_rng([int(seed), 3, j])
        track_link[j], track_offset[j], track_normal[j] = sample_surface(
            tr, heights[j], builds[j], n_points
        )
    return _People(heights, builds, colour, person_seed, style, track_link, track_offset,
                   track_normal)  # fmt: skip


def _left_the_scene(pos) -> np.ndarray:
    """(T, n) whether each person has been outside the scene (dispersing people leave it)."""
    x0, x1, y0, y1 = _SCENE_BOUNDS
    out = (pos[..., 0] < x0) | (pos[..., 0] > x1) | (pos[..., 1] < y0) | (pos[..., 1] > y1)
    return np.cumsum(out, axis=0) > 0


def _trajectories(groups: _Groups, people: _People, base: str, T: int, dt: float, seed):
    """The per-frame state (T, P) of everyone: where, which way, how they walk and gesture."""
    P = len(people.height)
    out = {
        "position": np.full((T, P, 2), np.nan),
        "heading": np.full((T, P), np.nan),
        "walk_phase": np.zeros((T, P)),
        "stride": np.zeros((T, P)),
        "head_yaw": np.zeros((T, P)),
        "arms": np.zeros((T, P, 6)),
        "activity": np.full((T, P), -1, dtype=np.int64),
        "group": np.full((T, P), -1, dtype=np.int64),
    }
    t_sec = np.arange(T) * dt
    col = 0
    for plan, act, grp in zip(groups.plans, groups.activity, groups.group, strict=True):
        n = plan.target.shape[1]
        cols = slice(col, col + n)
        pos, head, phase, st = realise(plan, people.height[cols], dt)
        pres = plan.present
        if base == "B":
            pres = pres & ~_left_the_scene(pos)
        out["position"][:, cols] = np.where(pres[..., None], pos, np.nan)
        out["heading"][:, cols] = np.where(pres, head, np.nan)
        out["walk_phase"][:, cols] = np.where(pres, phase, 0.0)
        out["stride"][:, cols] = np.where(pres, st, 0.0)
        look = np.where(np.isfinite(plan.look), plan.look, head)
        out["head_yaw"][:, cols] = np.where(pres, np.clip(wrap_angle(look - head), -1.2, 1.2), 0.0)
        out["arms"][:, cols] = arm_angles(people.style[cols], phase, st, plan.gesture, t_sec,
                                          np.random.default_rng([int(seed), 4, col]))  # fmt: skip
        out["arms"][:, cols][~pres] = 0.0
        out["activity"][:, cols] = np.where(pres, act, -1)
        out["group"][:, cols] = np.where(pres, grp, -1)
        col += n
    return out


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
        :func:`~.sequence.dominant_sequence`.
    n_frames : int
        At least 2.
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
        With ``frames`` None; :func:`~.rendering.render` draws them.
    """
    base, lo, hi = _check_arguments(dataset, n_frames, fps, n_points, n_people)
    T, dt = int(n_frames), 1.0 / float(fps)
    rng = np.random.default_rng(seed)
    camera = _random_camera(seed, size)
    if base == "A":
        groups = _groups_a(rng, T, dt, (lo, hi), n_groups, activities)
    else:
        groups = _group_b(rng, T, dt, (lo, hi), p_change, activities)
    P = sum(plan.target.shape[1] for plan in groups.plans)
    people = _draw_people(seed, P, int(n_points))
    annotated = np.zeros(T, dtype=bool)
    annotated[:: ANNOTATION_EVERY[base]] = True
    seq = ActivitySequence(
        name=name or f"{base}-{seed}",
        dataset=base,
        frames=None,
        camera=camera,
        boxes=np.zeros((T, P, 4)),
        pose=np.zeros((T, P), dtype=np.int64),
        tracks=np.zeros((T, P, n_points, 2)),
        track_visible=np.zeros((T, P, n_points), dtype=bool),
        annotated=annotated,
        fps=float(fps),
        seed=int(seed),
        body=np.stack([people.height, people.build], -1),
        colour=people.colour,
        person_seed=people.seed,
        track_link=people.track_link,
        track_offset=people.track_offset,
        track_normal=people.track_normal,
        **_trajectories(groups, people, base, T, dt, seed),
    )
    ann = annotate(seq, camera)
    ann.pop("unclipped")
    seq = dataclasses.replace(seq, **ann)
    if dataset == "A'":
        seq = dominant_sequence(seq)
        if name:
            seq.name = name
    return seq.validate()
