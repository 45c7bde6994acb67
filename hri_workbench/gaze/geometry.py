"""Fields, view, grids and head steps of the simulated gaze environment, derived from NAO.

§3.3, §3.6.3, Appendix A.1.

The thesis's environment is abstract: the head reaches the field [−1, 1]², people move in
[−ξ, ξ]² with ξ = 1.4 (§3.6.3), and the camera sees a rectangle F_t centred on the head
orientation θ_t (A.1). It gives no size for F_t nor for a head step in these units; we derive
both from NAO (§3.6.3):

* NAO's head has a 180° motor field in yaw, which is the reachable [−1, 1]: **one field unit is
  90°**. We use the same angular scale vertically, so that bodies keep their proportions (the
  reachable pitch, ±90°, is then wider than NAO's real one, about −38° … +29°: the square field
  is A.1's, not NAO's).
* NAO's camera sees 60.9° × 47.6°: F_t is θ_t ± (0.338, 0.264) (half-width 60.9 / 2 / 90,
  half-height 47.6 / 2 / 90).
* One action turns the head by 0.15 rad (8.6°) in yaw or 0.10 rad (5.7°) in pitch: a step of
  (0.0955, 0.0637) units. Crossing the reachable field takes 21 steps horizontally and 31
  vertically; the view is 7.1 steps wide and 8.3 steps tall.

Coordinates: ``u`` grows to the robot's right, ``v`` upwards. Positions are ``(..., 2)``
arrays ``(u, v)``. The grids are K × L = 7 × 5 cells by default (§3.6.3): the visual grid
covers F_t in head-centred image coordinates (column ``k`` from the image's left, row ``l``
from its top); the audio grid covers the reachable field robot-centred (column ``k`` from the
left of [−1, 1]; the speech detector gives no elevation, so a source lights its whole column).

Landmarks are the J = 18 of the OpenPose / COCO model (§3.3, ref. [18]) in their order.
"""

from __future__ import annotations

import numpy as np

XI = 1.4  # people's field [−ξ, ξ]², §3.6.3
DEG_PER_UNIT = 90.0  # the 180° motor field is [−1, 1]
CAMERA_FOV_DEG = (60.9, 47.6)  # NAO's camera, horizontal × vertical
HEAD_STEP_RAD = (0.15, 0.10)  # §3.6.3: one action in yaw, in pitch

VIEW_HALF = np.array(CAMERA_FOV_DEG) / 2.0 / DEG_PER_UNIT  # (0.338, 0.264)
STEP = np.degrees(np.array(HEAD_STEP_RAD)) / DEG_PER_UNIT  # (0.0955, 0.0637)
GRID = (7, 5)  # K × L, §3.6.3

ACTIONS = ("stay", "left", "up", "right", "down")  # 𝒜 = {∅, ←, ↑, →, ↓}, §3.3
ACTION_DIRECTIONS = np.array([[0, 0], [-1, 0], [0, 1], [1, 0], [0, -1]], dtype=np.float64)

LANDMARKS = (
    "nose", "neck",
    "right_shoulder", "right_elbow", "right_wrist",
    "left_shoulder", "left_elbow", "left_wrist",
    "right_hip", "right_knee", "right_ankle",
    "left_hip", "left_knee", "left_ankle",
    "right_eye", "left_eye", "right_ear", "left_ear",
)  # fmt: skip
J = len(LANDMARKS)
FACE = (0, 14, 15, 16, 17)  # a face is detected when one of these is (§3.3)
LIMBS = tuple(j for j in range(J) if j not in FACE)


def action_deltas(step=STEP) -> np.ndarray:
    """Head displacement of each action, shape (5, 2), in field units."""
    return ACTION_DIRECTIONS * np.asarray(step, dtype=np.float64)


def in_view(points, theta, view_half=VIEW_HALF) -> np.ndarray:
    """Whether ``points`` (..., 2) lie in the view rectangle F centred on ``theta``.

    ``theta`` is broadcast against ``points``.
    """
    d = np.abs(np.asarray(points) - np.asarray(theta))
    return (d[..., 0] <= view_half[0]) & (d[..., 1] <= view_half[1])


def view_cells(points, theta, grid=GRID, view_half=VIEW_HALF) -> tuple[np.ndarray, np.ndarray]:
    """Visual-grid cell (k, l) of each point, for points inside the view.

    The caller masks the others; their indices are clipped into the grid.
    """
    p = np.asarray(points, dtype=np.float64)
    t = np.asarray(theta, dtype=np.float64)
    x = (p[..., 0] - t[..., 0] + view_half[0]) / (2 * view_half[0])
    y = (t[..., 1] + view_half[1] - p[..., 1]) / (2 * view_half[1])
    k = np.clip(np.floor(x * grid[0]).astype(np.int64), 0, grid[0] - 1)
    l = np.clip(np.floor(y * grid[1]).astype(np.int64), 0, grid[1] - 1)  # noqa: E741
    return k, l


def cell_centres(theta, grid=GRID, view_half=VIEW_HALF) -> np.ndarray:
    """Field positions of the visual-grid cell centres for head orientation(s) ``theta``.

    ``theta`` (..., 2) gives shape (..., K, L, 2).
    """
    t = np.asarray(theta, dtype=np.float64)[..., None, None, :]
    k = (np.arange(grid[0]) + 0.5) / grid[0]
    l = (np.arange(grid[1]) + 0.5) / grid[1]  # noqa: E741
    u = t[..., 0] - view_half[0] + 2 * view_half[0] * k[:, None]
    v = t[..., 1] + view_half[1] - 2 * view_half[1] * l[None, :]
    return np.stack(np.broadcast_arrays(u, v), axis=-1)


def audio_columns(u, columns: int = GRID[0]) -> tuple[np.ndarray, np.ndarray]:
    """Audio-grid column of horizontal positions ``u``, and whether ``u`` is in the field.

    The acoustic field is [−1, 1]; positions outside get the nearest column.
    """
    u = np.asarray(u, dtype=np.float64)
    k = np.clip(np.floor((u + 1.0) / 2.0 * columns).astype(np.int64), 0, columns - 1)
    return k, np.abs(u) <= 1.0


def audio_column_centres(columns: int = GRID[0]) -> np.ndarray:
    """Horizontal position u of each audio-grid column's centre, shape (columns,)."""
    return -1.0 + (np.arange(columns) + 0.5) * 2.0 / columns


def action_towards(theta, target, step=STEP) -> np.ndarray:
    """The unit action that brings the head closest to ``target`` at equal speed.

    An index into :data:`ACTIONS`, one step per time step: along the axis with the larger offset in
    steps, and "stay" when the target is within half a step on both axes.
    """
    d = (np.asarray(target, dtype=np.float64) - np.asarray(theta, dtype=np.float64)) / step
    horizontal = np.abs(d[..., 0]) >= np.abs(d[..., 1])
    act = np.where(
        horizontal,
        np.where(d[..., 0] > 0, 3, 1),
        np.where(d[..., 1] > 0, 2, 4),
    )
    return np.where(np.maximum(np.abs(d[..., 0]), np.abs(d[..., 1])) <= 0.5, 0, act).astype(
        np.int64
    )
