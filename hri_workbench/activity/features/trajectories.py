"""Trajectories of the tracked points and their local descriptors (thesis §2.6, Fig. 2.4).

The synthetic sequences carry ``tracks`` (T, P, S, 2): the image positions of S points sampled on
each person's body and moved with it, with ``track_visible`` (T, P, S). Together they play the
part of the densely sampled, tracked points of [179]. As §2.6 and Fig. 2.4 describe, to describe
a box at frame ``t``: every tracked point of the scene (all persons) that is visible at
``t - Δt`` is followed to ``t``; those inside the box at ``t`` are kept and followed to
``t + Δt`` (a point that is not visible at some frame of the window is a lost track and is
dropped). As in §2.6 (and unlike [179]) static trajectories are kept: lack of motion is
informative for *waiting* and *queueing*.

Local descriptor of one trajectory (:func:`trajectory_descriptors`), dimension
``d = 4·Δt + 108`` (136 for Δt = 7, 15 frames):

* ``[0, 4Δt)`` *trajectory shape* [179]: the 2Δt displacements (dx₀, dy₀, dx₁, dy₁, ...)
  divided by the trajectory's total length Σ‖ΔP‖; zero when the mean speed is below
  ``min_motion`` (a static point has no shape).
* ``[4Δt, 4Δt + 108)`` *HOF-like motion histogram*: a 2 × 2 spatial grid of the box × 3
  temporal cells × 9 bins, index ``((cell · 3) + τ) · 9 + b``. ``cell = 2·row + column``
  (row 0 at the top) is the quadrant of the box in which the trajectory crosses it at ``t``;
  ``τ`` splits the 2Δt displacements into three consecutive cells (5, 5, 4 for Δt = 7); bins
  0-7 are motion directions of 45° centred on 0°, 45°, ... in image coordinates (x right,
  y down: bin 0 = moving right, 2 = down, 4 = left, 6 = up) and bin 8 is the zero-motion bin
  for displacements slower than ``min_motion`` box heights per frame. Each displacement votes
  with weight ``max(speed, min_motion)`` (the magnitude weighting of HOF), votes are averaged
  inside each temporal cell, and the histogram is L1-normalised and square-rooted (the
  RootSIFT normalisation of improved trajectories), so that its squared entries sum to one
  and the squared zero-motion entries give the fraction of static motion.

The thesis's descriptor has D = 426 dimensions (§2.7: trajectory shape 30, HOG 96, HOF 108 and
MBH 192 of [179], computed on dense optical flow). Tracked points carry no flow field around
them, so the HOG, MBH and the flow of the trajectory's neighbourhood are not available: the
motion histogram here is that of the trajectory's own displacements, and the appearance is
left to the box-level HOG. These descriptors are written by hand (no library computes them from
point tracks); ``scikit-image``, ``scikit-learn`` do the HOG, PCA and mixture.

Speeds are measured in box heights per frame, so that the descriptor does not depend on the
person's distance to the camera. For a pair, the grid is that of the union of the two boxes and
the speed unit the mean of the two heights: both are symmetric in (i, j), so ``y_ij = y_ji`` by
construction, and the grid places the two persons' motions in different cells (side by side,
the two persons fill the left and right columns: moving apart or together shows).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from ...validation import check_choice, check_int
from .boxes import as_boxes, check_box_values

__all__ = [
    "HOF_BINS",
    "MIN_MOTION",
    "N_SPATIAL_CELLS",
    "N_TEMPORAL_CELLS",
    "Trajectories",
    "descriptor_dim",
    "descriptor_layout",
    "pairwise_trajectory_features",
    "select_trajectories",
    "trajectory_descriptors",
    "trajectory_features",
]

#: Direction bins of the motion histogram (8 directions + the zero-motion bin).
HOF_BINS = 9
#: Quadrants of the box (2 × 2 grid) and temporal cells of the motion histogram ([179]).
N_SPATIAL_CELLS = 4
N_TEMPORAL_CELLS = 3
_HOF_DIM = N_SPATIAL_CELLS * N_TEMPORAL_CELLS * HOF_BINS

#: Default zero-motion threshold, in box heights per frame.
MIN_MOTION = 0.005


def descriptor_dim(delta_t: int = 7) -> int:
    """Dimension d of the local trajectory descriptor: 2·(2Δt) shape + 108 motion histogram."""
    return 4 * int(delta_t) + _HOF_DIM


def descriptor_layout(delta_t: int = 7) -> dict[str, Any]:
    """Slices of the local descriptor (see the module docstring).

    Returns a dict with ``"shape"`` and ``"hof"`` (slices of the descriptor), ``"zero_motion"``
    (the indices of the 12 zero-motion entries) and ``"hof_shape"`` = (4, 3, 9), the
    (spatial cell, temporal cell, bin) layout of the ``"hof"`` block.
    """
    s = 4 * int(delta_t)
    zero = s + np.arange(N_SPATIAL_CELLS * N_TEMPORAL_CELLS) * HOF_BINS + HOF_BINS - 1
    return {
        "shape": slice(0, s),
        "hof": slice(s, s + _HOF_DIM),
        "zero_motion": zero,
        "hof_shape": (N_SPATIAL_CELLS, N_TEMPORAL_CELLS, HOF_BINS),
    }


def trajectory_descriptors(
    traj,
    grid_boxes,
    scales,
    *,
    t_index: int | None = None,
    min_motion: float = MIN_MOTION,
) -> np.ndarray:
    """Local descriptors (trajectory shape + HOF-like histogram) of N trajectories.

    Parameters
    ----------
    traj : array (N, L + 1, 2)
        Image positions along each trajectory (L = 2Δt displacements, L ≥ 3).
    grid_boxes : array (4,) or (N, 4)
        The box whose 2 × 2 grid places each trajectory (its position at ``t_index``).
    scales : float or array (N,)
        Speed unit in pixels (the box height): speeds are in scales per frame.
    t_index : int, optional
        The frame t inside the window; default L // 2 (the window [t - Δt, t + Δt]).
    min_motion : float
        Zero-motion threshold, in scales per frame.

    Returns
    -------
    float32 array (N, 2L + 108), laid out as :func:`descriptor_layout` says.
    """
    traj = np.asarray(traj, dtype=float)
    if traj.ndim != 3 or traj.shape[2] != 2 or traj.shape[1] < 4:
        raise ValueError(f"traj must have shape (N, L + 1, 2) with L >= 3, got {traj.shape}")
    n, length = traj.shape[0], traj.shape[1] - 1
    t_index = length // 2 if t_index is None else int(t_index)
    grid = np.broadcast_to(np.asarray(grid_boxes, dtype=float), (n, 4))
    scale = np.broadcast_to(np.asarray(scales, dtype=float), (n,))
    if np.any(scale <= 0):
        raise ValueError("scales must be positive (box heights in pixels)")

    disp = np.diff(traj, axis=1)  # (N, L, 2)
    speed = np.hypot(disp[..., 0], disp[..., 1]) / scale[:, None]  # scales per frame
    total = speed.sum(axis=1)
    moving_traj = total >= min_motion * length
    denom = np.where(moving_traj, total * scale, 1.0)
    shape = np.where(moving_traj[:, None, None], disp / denom[:, None, None], 0.0)

    # motion histogram: direction bin (8 of 45°) or the zero-motion bin
    moving = speed >= min_motion
    direction = np.rint(np.arctan2(disp[..., 1], disp[..., 0]) / (np.pi / 4)).astype(int) % 8
    bins = np.where(moving, direction, HOF_BINS - 1)
    votes = np.zeros((n, length, HOF_BINS))
    np.put_along_axis(votes, bins[..., None], np.maximum(speed, min_motion)[..., None], axis=2)
    tcell = np.arange(length) * N_TEMPORAL_CELLS // length
    pool = np.zeros((length, N_TEMPORAL_CELLS))
    pool[np.arange(length), tcell] = 1.0 / np.bincount(tcell)[tcell]  # mean inside each cell
    cells = np.einsum("nlb,lc->ncb", votes, pool)  # (N, 3, 9)

    p = traj[:, t_index]
    col = np.clip(np.floor(2 * (p[:, 0] - grid[:, 0]) / (grid[:, 2] - grid[:, 0])), 0, 1)
    row = np.clip(np.floor(2 * (p[:, 1] - grid[:, 1]) / (grid[:, 3] - grid[:, 1])), 0, 1)
    hof = np.zeros((n, N_SPATIAL_CELLS, N_TEMPORAL_CELLS, HOF_BINS))
    hof[np.arange(n), (2 * row + col).astype(int)] = cells
    hof = hof.reshape(n, _HOF_DIM)
    hof = np.sqrt(hof / hof.sum(axis=1, keepdims=True))  # RootSIFT (L1 then square root)
    return np.concatenate([shape.reshape(n, 2 * length), hof], axis=1).astype(np.float32)


class Trajectories(NamedTuple):
    """Trajectories of one frame's window (:func:`select_trajectories`).

    points : float array (K, 2Δt + 1, 2), the complete (visible throughout) trajectories;
    keep : bool array (I, K), trajectory k is inside box i at frame t;
    index : int array (K,), the tracked point of each trajectory, ``person · S + sample``.
    """

    points: np.ndarray
    keep: np.ndarray
    index: np.ndarray


def _check_tracks(tracks, track_visible) -> tuple[np.ndarray, np.ndarray]:
    tracks = np.asarray(tracks, dtype=float)
    vis = np.asarray(track_visible, dtype=bool)
    if tracks.ndim != 4 or tracks.shape[3] != 2:
        raise ValueError(f"tracks must have shape (T, P, S, 2), got {tracks.shape}")
    if vis.shape != tracks.shape[:3]:
        raise ValueError(f"track_visible must have shape {tracks.shape[:3]}, got {vis.shape}")
    return tracks, vis


def select_trajectories(
    tracks, track_visible, t: int, boxes, delta_t: int = 7, *, edge: str = "skip"
) -> Trajectories:
    """The trajectories of frame t's window and which boxes they cross at t (Fig. 2.4).

    All the scene's tracked points visible at ``t - Δt`` are followed through
    ``[t - Δt, t + Δt]``; a point not visible (or NaN) at some frame of the window is dropped.
    A trajectory is kept for box i when its position at t lies inside the box (borders
    included).

    Parameters
    ----------
    tracks : array (T, P, S, 2); track_visible : bool array (T, P, S)
    t : int
    boxes : array (I, 4)
        Finite [x0, y0, x1, y1] boxes at frame t.
    delta_t : int
        Half window (Δt = 7: 15 frames, §2.7).
    edge : {"skip", "hold"}
        When the window leaves the sequence: ``"skip"`` gives no trajectory (K = 0);
        ``"hold"`` holds the first/last frame (the missing steps are static).
    """
    tracks, vis = _check_tracks(tracks, track_visible)
    b = as_boxes(boxes)
    check_box_values(b)
    n_frames, n_persons, n_samples, _ = tracks.shape
    delta_t = check_int(delta_t, "delta_t", low=2)  # three temporal cells
    t = check_int(t, "t", low=0, high=n_frames - 1)
    check_choice(edge, "edge", ("skip", "hold"))
    length = 2 * delta_t + 1
    if edge == "skip" and (t - delta_t < 0 or t + delta_t >= n_frames):
        return Trajectories(np.zeros((0, length, 2)), np.zeros((len(b), 0), bool), np.zeros(0, int))
    frames = np.clip(np.arange(t - delta_t, t + delta_t + 1), 0, n_frames - 1)
    k_all = n_persons * n_samples
    pts = tracks[frames].reshape(length, k_all, 2).transpose(1, 0, 2)  # (K, L + 1, 2)
    ok = vis[frames].reshape(length, k_all).all(axis=0) & np.isfinite(pts).all(axis=(1, 2))
    index = np.flatnonzero(ok)
    pts = pts[index]
    at_t = pts[:, delta_t]
    keep = (
        (at_t[None, :, 0] >= b[:, None, 0])
        & (at_t[None, :, 0] <= b[:, None, 2])
        & (at_t[None, :, 1] >= b[:, None, 1])
        & (at_t[None, :, 1] <= b[:, None, 3])
    )
    return Trajectories(pts, keep, index)


def _split(desc: np.ndarray, owner: np.ndarray, n: int) -> list[np.ndarray]:
    counts = np.bincount(owner, minlength=n)
    return np.split(desc, np.cumsum(counts)[:-1])


def trajectory_features(
    tracks,
    track_visible,
    t: int,
    boxes,
    delta_t: int = 7,
    *,
    min_motion: float = MIN_MOTION,
    edge: str = "skip",
    trajectories: Trajectories | None = None,
) -> list[np.ndarray]:
    """Sets of local trajectory descriptors of each box at frame t (x_i^traj before encoding).

    Returns a list of I float32 arrays (n_i, d), d = :func:`descriptor_dim` (Δt); the grid is
    the box's and the speed unit its height. A box no trajectory crosses has an empty set.
    ``trajectories`` (from :func:`select_trajectories` with the same arguments) saves the
    selection when it is already done.
    """
    b = as_boxes(boxes)
    tr = trajectories
    if tr is None:
        tr = select_trajectories(tracks, track_visible, t, b, delta_t, edge=edge)
    box_i, k = np.nonzero(tr.keep)  # sorted by box
    desc = (
        trajectory_descriptors(
            tr.points[k],
            b[box_i],
            b[box_i, 3] - b[box_i, 1],
            t_index=delta_t,
            min_motion=min_motion,
        )
        if len(k)
        else np.zeros((0, descriptor_dim(delta_t)), np.float32)
    )
    return _split(desc, box_i, len(b))


def pairwise_trajectory_features(
    tracks,
    track_visible,
    t: int,
    boxes,
    delta_t: int = 7,
    *,
    min_motion: float = MIN_MOTION,
    edge: str = "skip",
    trajectories: Trajectories | None = None,
) -> list[list[np.ndarray | None]]:
    """Sets of local descriptors of each pair of boxes at frame t (y_ij before encoding, §2.6).

    The trajectories kept for (i, j) are those that cross box i or box j at t (each once);
    they are described like the individual ones (:func:`trajectory_descriptors`) with the grid
    of the union of the two boxes and the mean of their heights as speed unit. Both choices
    are symmetric, so the set of (i, j) equals that of (j, i) by construction.

    Returns
    -------
    list of I lists of I entries: ``sets[i][j]`` a float32 array (n_ij, d) for i ≠ j (the same
    array object for (i, j) and (j, i)), None on the diagonal. ``trajectories`` as in
    :func:`trajectory_features`.
    """
    b = as_boxes(boxes)
    n = len(b)
    tr = trajectories
    if tr is None:
        tr = select_trajectories(tracks, track_visible, t, b, delta_t, edge=edge)
    a, c = np.triu_indices(n, k=1)
    sets: list[list[np.ndarray | None]] = [[None] * n for _ in range(n)]
    if len(a) == 0:
        return sets
    pair_keep = tr.keep[a] | tr.keep[c]  # (n_pairs, K)
    pair_i, k = np.nonzero(pair_keep)
    union = np.concatenate([np.minimum(b[a, :2], b[c, :2]), np.maximum(b[a, 2:], b[c, 2:])], 1)
    scale = 0.5 * ((b[a, 3] - b[a, 1]) + (b[c, 3] - b[c, 1]))
    desc = (
        trajectory_descriptors(
            tr.points[k], union[pair_i], scale[pair_i], t_index=delta_t, min_motion=min_motion
        )
        if len(k)
        else np.zeros((0, descriptor_dim(delta_t)), np.float32)
    )
    for p, s in enumerate(_split(desc, pair_i, len(a))):
        sets[a[p]][c[p]] = sets[c[p]][a[p]] = s
    return sets
