"""A procedural set of 2-D body poses for the simulated gaze environment (Appendix A.1).

The thesis samples its poses from the detections of a multi-person pose estimator (ref. [18])
on AVDIAR; neither is available here, so :func:`make_pose_set` draws poses procedurally from a
stick figure with the J = 18 landmarks of :data:`~.geometry.LANDMARKS`:

* **posture**: standing (60 %) or sitting (thighs foreshortened towards the camera, knees at
  hip height, shins vertical);
* **turn** of the body about the vertical axis, uniform in [−180°, 180°): widths shrink by
  |cos| and the far side's eye and ear are hidden past ±60°, both eyes and the nose when the
  person shows their back (|turn| > 110°; the ears stay visible);
* **arm gestures**: each arm's upper-arm and forearm angles from a mixture of hanging, hand on
  hip, raised, pointing sideways and waving;
* head tilt and body lean of a few degrees, and a detector's misses: each landmark absent with
  probability 5 %.

Coordinates are *standardised* as A.1 does before sampling: the nose at (0, 0), ``v`` upwards,
lengths in body heights (nose to ankles of a standing person ≈ 0.95). The environment places a
pose at a person's head position and scales it by the person's apparent size. Absent
landmarks have visibility 0 and coordinates (0, 0).

Continuity of motion uses the distance of eq. (A.1) (:func:`pose_distance`): the next pose is
the closest of M candidates drawn from the set. The full P × P matrix of distances
(:func:`distance_matrix`) is computed once per set, so that a simulator step only gathers from
it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .geometry import LANDMARKS, J

_IDX = {name: j for j, name in enumerate(LANDMARKS)}


@dataclass(frozen=True)
class PoseSet:
    """Standardised poses.

    Attributes
    ----------
    coords : ndarray (P, J, 2), float32
        Landmark offsets from the nose, in body heights, ``v`` upwards.
    visible : ndarray (P, J), bool
        Whether the landmark is detected in this pose (s_j of eq. A.1).
    """

    coords: np.ndarray
    visible: np.ndarray

    def __len__(self) -> int:
        return len(self.coords)


def _rot(angle):
    """Unit vectors (sin a, −cos a): a limb hanging down at a = 0, raised sideways at ±90°."""
    return np.stack([np.sin(angle), -np.cos(angle)], axis=-1)


def make_pose_set(n: int = 2000, seed: int = 0, miss_rate: float = 0.05) -> PoseSet:
    """Draw ``n`` standardised poses (see the module docstring).

    Parameters
    ----------
    n : int >= 1
    seed : int
        Seeds :func:`numpy.random.default_rng`.
    miss_rate : float in [0, 1)
        Probability that the detector misses a landmark of the set.

    Returns
    -------
    PoseSet
    """
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    if not 0.0 <= miss_rate < 1.0:
        raise ValueError(f"miss_rate must be in [0, 1), got {miss_rate}")
    rng = np.random.default_rng(seed)
    c = np.zeros((n, J, 2))
    turn = rng.uniform(-np.pi, np.pi, n)
    width = np.abs(np.cos(turn))[:, None]
    side = np.where(turn >= 0, 1.0, -1.0)  # which way the body is turned
    sitting = rng.random(n) < 0.4
    lean = rng.normal(0.0, np.radians(4.0), n)
    tilt = rng.normal(0.0, np.radians(6.0), n)

    def at(name, x, y):
        c[:, _IDX[name], 0] = x
        c[:, _IDX[name], 1] = y

    # head: nose at the origin, eyes and ears around it (the nose shifts sideways when turned)
    nose_shift = 0.03 * np.sin(turn)
    for s, lr in ((1, "left"), (-1, "right")):
        # the subject's left is on the image's right for a person facing the camera
        at(f"{lr}_eye", -nose_shift + s * 0.028 * width[:, 0], 0.022 + tilt * s * 0.028)
        at(f"{lr}_ear", -nose_shift + s * 0.065 * width[:, 0], 0.0 + tilt * s * 0.065)
    c[:, _IDX["nose"]] = 0.0
    # trunk, leaning: the neck below the nose, hips below the neck
    neck = np.stack([-nose_shift, np.full(n, -0.10)], axis=1)
    down = _rot(lean)
    hip_mid = neck + 0.33 * down
    shoulder_w = 0.105 * width[:, 0]
    hip_w = 0.065 * width[:, 0]
    across = np.stack([np.cos(lean), np.sin(lean)], axis=1)
    c[:, _IDX["neck"]] = neck
    for s, lr in ((1, "left"), (-1, "right")):
        shoulder = neck + 0.03 * down + s * shoulder_w[:, None] * across
        hip = hip_mid + s * hip_w[:, None] * across
        c[:, _IDX[f"{lr}_shoulder"]] = shoulder
        c[:, _IDX[f"{lr}_hip"]] = hip
        # arms: a gesture per arm, angles from hanging (0) outwards (s·a)
        kind = rng.choice(5, size=n, p=[0.45, 0.15, 0.15, 0.15, 0.10])
        upper = np.select(
            [kind == 0, kind == 1, kind == 2, kind == 3],
            [
                rng.normal(0.1, 0.08, n),  # hanging
                rng.normal(0.6, 0.1, n),  # hand on hip
                rng.normal(2.6, 0.25, n),  # raised
                rng.normal(1.55, 0.15, n),  # pointing sideways
            ],
            rng.normal(1.9, 0.3, n),  # waving
        )
        bend = np.select(
            [kind == 0, kind == 1, kind == 2, kind == 3],
            [
                rng.normal(0.1, 0.1, n),
                rng.normal(-1.9, 0.2, n),  # forearm back to the hip
                rng.normal(0.2, 0.2, n),
                rng.normal(0.05, 0.1, n),
            ],
            rng.normal(0.9, 0.4, n),
        )
        elbow = shoulder + 0.16 * _rot(s * upper * width[:, 0] + lean)
        wrist = elbow + 0.14 * _rot(s * (upper + bend) * width[:, 0] + lean)
        c[:, _IDX[f"{lr}_elbow"]] = elbow
        c[:, _IDX[f"{lr}_wrist"]] = wrist
        # legs: standing straight (slightly apart) or sitting (thighs foreshortened)
        thigh = np.where(sitting, 0.06, 0.24)
        knee = hip + np.stack([s * 0.01 * width[:, 0], -thigh], axis=1)
        ankle = knee + np.stack([s * 0.005 * width[:, 0], np.full(n, -0.24)], axis=1)
        c[:, _IDX[f"{lr}_knee"]] = knee
        c[:, _IDX[f"{lr}_ankle"]] = ankle

    visible = np.ones((n, J), dtype=bool)
    # the far side's eye and ear past ±60°; the nose and both eyes from behind
    far_eye = np.where(side > 0, _IDX["right_eye"], _IDX["left_eye"])
    far_ear = np.where(side > 0, _IDX["right_ear"], _IDX["left_ear"])
    profile = np.abs(turn) > np.radians(60)
    visible[np.flatnonzero(profile), far_eye[profile]] = False
    visible[np.flatnonzero(profile), far_ear[profile]] = False
    back = np.abs(turn) > np.radians(110)
    for name in ("nose", "left_eye", "right_eye"):
        visible[back, _IDX[name]] = False
    visible &= rng.random((n, J)) >= miss_rate
    coords = np.where(visible[..., None], c, 0.0).astype(np.float32)
    return PoseSet(coords=coords, visible=visible)


def pose_distance(coords_a, visible_a, coords_b, visible_b) -> np.ndarray:
    """Eq. (A.1): the mean landmark distance over the landmarks visible in both poses.

    d(p₁, p₂) = Σ_j s₁ʲ s₂ʲ ‖(u₁ʲ, v₁ʲ) − (u₂ʲ, v₂ʲ)‖ / Σ_j s₁ʲ s₂ʲ. Broadcasts over leading
    axes (coords (..., J, 2), visible (..., J)). Poses with no visible landmark in common are
    at distance +inf.
    """
    a = np.asarray(coords_a, dtype=np.float64)
    b = np.asarray(coords_b, dtype=np.float64)
    both = np.asarray(visible_a, dtype=bool) & np.asarray(visible_b, dtype=bool)
    dist = np.sqrt(((a - b) ** 2).sum(axis=-1))
    count = both.sum(axis=-1)
    total = np.where(both, dist, 0.0).sum(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / np.maximum(count, 1), np.inf)


@lru_cache(maxsize=4)
def _cached(n: int, seed: int) -> tuple[PoseSet, np.ndarray]:
    poses = make_pose_set(n, seed)
    d = np.empty((n, n), dtype=np.float32)
    chunk = max(1, 2_000_000 // (n * J))
    for start in range(0, n, chunk):
        stop = min(n, start + chunk)
        d[start:stop] = pose_distance(
            poses.coords[start:stop, None],
            poses.visible[start:stop, None],
            poses.coords[None],
            poses.visible[None],
        )
    return poses, d


def distance_matrix(n: int = 2000, seed: int = 0) -> tuple[PoseSet, np.ndarray]:
    """The pose set of :func:`make_pose_set` and its P × P matrix of eq.-(A.1) distances.

    Float32; computed once per ``(n, seed)`` in a process and kept.
    """
    return _cached(int(n), int(seed))
