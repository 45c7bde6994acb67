"""Head-pose samplers (degrees): the target distributions of thesis §4.5 and §5.4.3.

Convention (the one every label of :mod:`hri_workbench.data.faces` uses), for a camera that
faces the subject, image x to the right and y down:

- **pitch** > 0: the head tilts up (the nose moves up in the image);
- **yaw** > 0: the head turns towards the subject's own left (the nose moves to the image's right);
- **roll** > 0: the head tilts towards the subject's left shoulder (clockwise in the image).

The rotation of the head is R = R_z(yaw) · R_x(−pitch) · R_y(roll) in the world frame of
:mod:`hri_workbench.data.faces.head` (x to the subject's left, y away from the camera, z up).
Mirroring an image changes the signs of yaw and roll and keeps pitch. These are Biwi's ranges
(pitch ±60°, yaw ±75°, roll ±20°, §4.5); we could not check the signs against Biwi's own files
here, so a loader of the real data set must map its angles to this convention.

Samplers (``kind``):

``uniform``  uniform over Biwi's ranges (the thesis's 100K synthetic images, §4.5);
``biwi``     concentrated near frontal, as §4.5 says of Biwi: independent normals truncated to the
             ranges, with σ = (30.0°, 35.7°, 10.6°) so that the mean-pose estimator's MAE
             (σ·sqrt(2/π) before truncation) is about Table 4.1's (23.9°, 28.5°, 8.5°);
``s2g``      two Gaussians centred at (35°, 60°, 0°) and (−35°, −60°, 0°) (§4.5),
             σ = (12°, 12°, 6°), kept inside the ranges;
``ssv``      "only side views" (§4.5): uniform with a Gaussian hole at (0, 0, 0) — a uniform pose is
             kept with probability 1 − exp(−½ Σ (θᵢ/σᵢ)²), σ = (25°, 30°, 10°);
``yaw``      Chapter 5's McGill-like task (§5.4.3): yaw uniform over [−90°, 90°], pitch and roll
             small (normal, σ = 5° and 3°, within ±15° and ±10°).
``frontal``  Chapter 5's face-landmark task (§5.4.4): LFW and NET hold faces found by a face
             detector, mostly near frontal; independent normals σ = (10°, 15°, 6°) truncated to
             (±30°, ±45°, ±20°) — our choice, the thesis gives no distribution.
"""

from __future__ import annotations

import numpy as np

from ...validation import check_choice, check_int

__all__ = ["POSE_KINDS", "RANGES", "rotation_matrices", "sample_poses"]

RANGES = np.array([60.0, 75.0, 20.0])  # Biwi's half-ranges of pitch, yaw, roll (§4.5)
POSE_KINDS = ("uniform", "biwi", "s2g", "ssv", "yaw", "frontal")

_BIWI_SIGMA = np.array([23.92, 28.50, 8.48]) / np.sqrt(2 / np.pi)
_S2G_MEANS = np.array([[35.0, 60.0, 0.0], [-35.0, -60.0, 0.0]])
_S2G_SIGMA = np.array([12.0, 12.0, 6.0])
_SSV_SIGMA = np.array([25.0, 30.0, 10.0])
_FRONTAL_SIGMA = np.array([10.0, 15.0, 6.0])
_FRONTAL_RANGES = np.array([30.0, 45.0, 20.0])


def _inside(poses: np.ndarray, limits: np.ndarray) -> np.ndarray:
    return np.all(np.abs(poses) <= limits, axis=1)


def _rejection(n: int, rng: np.random.Generator, propose, accept) -> np.ndarray:
    out = np.empty((0, 3))
    while len(out) < n:
        cand = propose(max(64, 2 * (n - len(out))))
        out = np.concatenate([out, cand[accept(cand)]])
    return out[:n]


def sample_poses(kind: str, n: int, rng: np.random.Generator) -> np.ndarray:
    """Draw ``n`` poses (pitch, yaw, roll) in degrees, shape (n, 3); see the module docstring."""
    check_choice(kind, "pose kind", POSE_KINDS)
    check_int(n, "n", low=0)
    if kind == "uniform":
        return rng.uniform(-RANGES, RANGES, size=(n, 3))
    if kind == "biwi":
        return _rejection(
            n,
            rng,
            lambda m: rng.normal(0.0, _BIWI_SIGMA, size=(m, 3)),
            lambda c: _inside(c, RANGES),
        )
    if kind == "s2g":

        def propose(m):
            centres = _S2G_MEANS[rng.integers(2, size=m)]
            return centres + rng.normal(0.0, _S2G_SIGMA, size=(m, 3))

        return _rejection(n, rng, propose, lambda c: _inside(c, RANGES))
    if kind == "ssv":

        def accept(c):
            keep = 1.0 - np.exp(-0.5 * np.sum((c / _SSV_SIGMA) ** 2, axis=1))
            return rng.uniform(size=len(c)) < keep

        return _rejection(n, rng, lambda m: rng.uniform(-RANGES, RANGES, size=(m, 3)), accept)
    if kind == "frontal":
        return _rejection(
            n,
            rng,
            lambda m: rng.normal(0.0, _FRONTAL_SIGMA, size=(m, 3)),
            lambda c: _inside(c, _FRONTAL_RANGES),
        )
    # yaw-only
    yaw = rng.uniform(-90.0, 90.0, size=n)
    pitch = np.clip(rng.normal(0.0, 5.0, size=n), -15.0, 15.0)
    roll = np.clip(rng.normal(0.0, 3.0, size=n), -10.0, 10.0)
    return np.stack([pitch, yaw, roll], axis=1)


def rotation_matrices(poses_deg: np.ndarray) -> np.ndarray:
    """R = R_z(yaw) · R_x(−pitch) · R_y(roll) for each pose, shape (n, 3, 3)."""
    poses = np.deg2rad(np.asarray(poses_deg, dtype=float))
    if poses.ndim != 2 or poses.shape[1] != 3:
        raise ValueError(f"poses must have shape (n, 3), got {poses.shape}")
    pitch, yaw, roll = -poses[:, 0], poses[:, 1], poses[:, 2]
    n = len(poses)
    rz, rx, ry = (np.zeros((n, 3, 3)) for _ in range(3))
    c, s = np.cos(yaw), np.sin(yaw)
    rz[:, 0, 0], rz[:, 0, 1], rz[:, 1, 0], rz[:, 1, 1], rz[:, 2, 2] = c, -s, s, c, 1
    c, s = np.cos(pitch), np.sin(pitch)
    rx[:, 0, 0], rx[:, 1, 1], rx[:, 1, 2], rx[:, 2, 1], rx[:, 2, 2] = 1, c, -s, s, c
    c, s = np.cos(roll), np.sin(roll)
    ry[:, 0, 0], ry[:, 0, 2], ry[:, 1, 1], ry[:, 2, 0], ry[:, 2, 2] = c, s, 1, -s, c
    return rz @ rx @ ry
