"""First-level features of the group-activity model (thesis §2.6, Fig. 2.4).

The individual features of a person's box are a HOG descriptor of the box (Dalal & Triggs
[32], :func:`hog_features`) and a trajectory descriptor built from the points tracked across
``[t - Δt, t + Δt]`` (the improved dense trajectories of Wang & Schmid [179], adapted as §2.6
says); the pairwise features ``y_ij`` of two boxes are built the same way from the trajectories
that cross either box (eq. 2.2-2.3 consume them through the mappings φ₁ and φ₂).

Synthetic stand-in for dense trajectories
-----------------------------------------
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

Encoding
--------
Each box's (or pair's) *set* of local descriptors is reduced to half its dimension by PCA and
encoded as an improved Fisher vector (Perronnin, Sánchez & Mensink 2010) of a diagonal Gaussian
mixture of κ components [152]: :class:`FisherVectorEncoder`, of dimension ``2·κ·d'`` with
``d' = round(d/2)``. The thesis uses κ = 128 and then reduces the Fisher vectors to 1500
dimensions by a PCA trained on a balanced set (§2.7); that last step belongs to the model.
The encoders are fitted on training sequences only: :func:`extract` gives the local descriptor
sets, :class:`SceneEncoder` ``.fit`` on the training scenes, ``.transform`` on any scenes.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any, NamedTuple

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.decomposition import PCA
from sklearn.mixture import GaussianMixture
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted

__all__ = [
    "HOF_BINS",
    "N_SPATIAL_CELLS",
    "N_TEMPORAL_CELLS",
    "FisherVectorEncoder",
    "SceneEncoder",
    "Trajectories",
    "descriptor_dim",
    "descriptor_layout",
    "extract",
    "hog_features",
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


# --------------------------------------------------------------------------------------------
# HOG of the boxes [32]
# --------------------------------------------------------------------------------------------


def _as_boxes(boxes, name: str = "boxes") -> np.ndarray:
    b = np.asarray(boxes, dtype=float)
    if b.ndim != 2 or b.shape[1] != 4:
        raise ValueError(f"{name} must have shape (N, 4) [x0, y0, x1, y1], got {b.shape}")
    return b


def _check_box_values(b: np.ndarray, name: str = "boxes") -> None:
    bad = ~np.isfinite(b).all(axis=1)
    if bad.any():
        raise ValueError(f"{name}[{int(np.flatnonzero(bad)[0])}] is not finite: {b[bad][0]}")
    bad = (b[:, 2] <= b[:, 0]) | (b[:, 3] <= b[:, 1])
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{name}[{i}] = {b[i]} must have x1 > x0 and y1 > y0")


def hog_features(
    frames,
    boxes,
    size: tuple[int, int] = (64, 32),
    *,
    orientations: int = 9,
    pixels_per_cell: tuple[int, int] = (8, 8),
    cells_per_block: tuple[int, int] = (2, 2),
    **hog_kw: Any,
) -> np.ndarray:
    """HOG descriptors [32] of box crops, the posture feature x_i^HOG of §2.6.

    Each box is clipped to its image, cropped, resized to ``size`` (rows, columns) with
    :func:`skimage.transform.resize` (anti-aliased) and described by
    :func:`skimage.feature.hog` (colour images: the gradient of the strongest channel, as in
    [32]). With the defaults (64 × 32 crop, 8 × 8-pixel cells, 2 × 2-cell blocks, 9
    orientations) the dimension is 7 · 3 · 2 · 2 · 9 = 756.

    Parameters
    ----------
    frames : sequence of N images (H, W) or (H, W, 3), or an array (N, H, W[, 3])
        The image of each box (the same image may be repeated for the boxes of one frame).
    boxes : array (N, 4)
        [x0, y0, x1, y1] in pixels. A box that is NaN (absent person), empty or entirely
        outside its image raises ValueError naming its row: select present persons first.
    size : (int, int)
        Rows and columns of the resized crop.
    orientations, pixels_per_cell, cells_per_block, **hog_kw
        Passed to :func:`skimage.feature.hog`.

    Returns
    -------
    float array (N, D)
    """
    from skimage.feature import hog
    from skimage.transform import resize

    b = _as_boxes(boxes)
    if len(frames) != len(b):
        raise ValueError(f"frames ({len(frames)}) and boxes ({len(b)}) must have the same length")
    _check_box_values(b)
    out = []
    for n, (image, box) in enumerate(zip(frames, b, strict=True)):
        image = np.asarray(image)
        if image.ndim not in (2, 3):
            raise ValueError(f"frames[{n}] must be (H, W) or (H, W, 3), got {image.shape}")
        h, w = image.shape[:2]
        x0, y0 = max(int(np.floor(box[0])), 0), max(int(np.floor(box[1])), 0)
        x1, y1 = min(int(np.ceil(box[2])), w), min(int(np.ceil(box[3])), h)
        if x1 <= x0 or y1 <= y0:
            raise ValueError(f"boxes[{n}] = {box} lies outside its {w}x{h} image")
        crop = resize(image[y0:y1, x0:x1], size, anti_aliasing=True)
        out.append(
            hog(
                crop,
                orientations=orientations,
                pixels_per_cell=pixels_per_cell,
                cells_per_block=cells_per_block,
                channel_axis=-1 if crop.ndim == 3 else None,
                feature_vector=True,
                **hog_kw,
            )
        )
    if not out:
        d = hog(
            np.zeros(size),
            orientations=orientations,
            pixels_per_cell=pixels_per_cell,
            cells_per_block=cells_per_block,
            **hog_kw,
        ).size
        return np.zeros((0, d))
    return np.stack(out)


# --------------------------------------------------------------------------------------------
# Trajectory descriptors (Fig. 2.4, [179])
# --------------------------------------------------------------------------------------------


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
    b = _as_boxes(boxes)
    _check_box_values(b)
    n_frames, n_persons, n_samples, _ = tracks.shape
    delta_t = int(delta_t)
    if delta_t < 2:
        raise ValueError(f"delta_t must be at least 2 (3 temporal cells), got {delta_t}")
    if not 0 <= t < n_frames:
        raise ValueError(f"frame t={t} outside the sequence's {n_frames} frames")
    if edge not in ("skip", "hold"):
        raise ValueError(f"edge must be 'skip' or 'hold', got {edge!r}")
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
    b = _as_boxes(boxes)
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
    b = _as_boxes(boxes)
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


# --------------------------------------------------------------------------------------------
# Improved Fisher vectors (Perronnin, Sánchez & Mensink 2010) [152]
# --------------------------------------------------------------------------------------------


def _check_sets(sets, n_features: int | None = None) -> list[np.ndarray]:
    if isinstance(sets, np.ndarray) and sets.ndim == 2:
        raise TypeError("sets must be a list of (n_i, d) arrays (one per box), not one array")
    out = []
    for i, s in enumerate(sets):
        s = np.asarray(s, dtype=float)
        if s.ndim == 1 and s.size == 0 and n_features is not None:
            s = s.reshape(0, n_features)
        if s.ndim != 2:
            raise ValueError(f"sets[{i}] must be a 2-D array (n_i, d), got shape {s.shape}")
        if n_features is None:
            n_features = s.shape[1]
        if s.shape[1] != n_features:
            raise ValueError(f"sets[{i}] has {s.shape[1]} features, expected {n_features}")
        if not np.isfinite(s).all():
            raise ValueError(f"sets[{i}] holds non-finite values")
        out.append(s)
    return out


class FisherVectorEncoder(TransformerMixin, BaseEstimator):
    """PCA + diagonal GMM + improved Fisher vector of sets of local descriptors (§2.6).

    ``fit`` stacks the training sets' descriptors (at most ``max_fit_samples`` of them, drawn
    at random), reduces them to ``d' = max(1, round(pca_fraction · d))`` dimensions by PCA
    (the D/2 of §2.6) and fits a diagonal :class:`~sklearn.mixture.GaussianMixture` of κ
    components. ``transform`` maps each set X = {x_n} (N descriptors, PCA-projected) to the
    gradients of the average log-likelihood with respect to the means and standard deviations,
    written here by hand (no installed library computes Fisher vectors)::

        G_μk = 1/(N √w_k)  Σ_n γ_nk (x_n − μ_k) / σ_k
        G_σk = 1/(N √2w_k) Σ_n γ_nk [(x_n − μ_k)² / σ_k² − 1]

    (γ_nk the posteriors), concatenated as [G_μ1 … G_μκ, G_σ1 … G_σκ] (dimension 2·κ·d'), then
    power-normalised (sign(z)|z|^power) and L2-normalised (the "improved" Fisher vector). An
    empty set gives the zero vector.

    Parameters
    ----------
    n_components : int
        κ (128 in §2.7).
    pca_fraction : float
        Fraction of the descriptor dimension kept by the PCA.
    power : float
        Exponent of the power normalisation (1 disables it).
    normalize : bool
        Apply the power and L2 normalisations (False gives the raw gradients).
    var_floor : float
        Variance floor of the mixture, relative to the mean variance of the projected
        descriptors (passed as ``reg_covar``): static trajectories give many identical
        descriptors, on which a mixture component would otherwise collapse.
    max_fit_samples : int
        Descriptors used to fit the PCA and the mixture.
    max_iter : int
        EM iterations of the mixture.
    random_state : int, RandomState or None

    Attributes
    ----------
    pca_ : PCA
    gmm_ : GaussianMixture
    n_features_in_ : int
        d.
    n_features_out_ : int
        2·κ·d'.
    """

    def __init__(
        self,
        n_components: int = 16,
        pca_fraction: float = 0.5,
        *,
        power: float = 0.5,
        normalize: bool = True,
        var_floor: float = 1e-3,
        max_fit_samples: int = 100_000,
        max_iter: int = 100,
        random_state=None,
    ):
        self.n_components = n_components
        self.pca_fraction = pca_fraction
        self.power = power
        self.normalize = normalize
        self.var_floor = var_floor
        self.max_fit_samples = max_fit_samples
        self.max_iter = max_iter
        self.random_state = random_state

    def fit(self, sets, y=None):
        """Fit the PCA and the mixture on the descriptors of the training ``sets``.

        Parameters
        ----------
        sets : sequence of arrays (n_i, d)
            One set of local descriptors per box (or pair) of the training scenes.
        """
        sets = _check_sets(sets)
        if not sets:
            raise ValueError("fit needs at least one set of descriptors")
        x = np.concatenate(sets)
        d = x.shape[1]
        if not 0 < self.pca_fraction <= 1:
            raise ValueError(f"pca_fraction must be in (0, 1], got {self.pca_fraction}")
        n_pca = max(1, round(self.pca_fraction * d))
        rng = check_random_state(self.random_state)
        if len(x) > self.max_fit_samples:
            x = x[rng.choice(len(x), self.max_fit_samples, replace=False)]
        if len(x) < max(self.n_components, n_pca):
            raise ValueError(
                f"fit needs at least {max(self.n_components, n_pca)} descriptors "
                f"(n_components={self.n_components}, PCA dimension {n_pca}), got {len(x)}"
            )
        self.pca_ = PCA(n_components=n_pca, random_state=rng).fit(x)
        z = self.pca_.transform(x)
        floor = self.var_floor * max(float(z.var(axis=0).mean()), np.finfo(float).tiny)
        self.gmm_ = GaussianMixture(
            n_components=self.n_components,
            covariance_type="diag",
            reg_covar=floor,
            max_iter=self.max_iter,
            random_state=rng,
        ).fit(z)
        self.n_features_in_ = d
        self.n_features_out_ = 2 * self.n_components * n_pca
        return self

    def transform(self, sets) -> np.ndarray:
        """Fisher vectors of the ``sets``: float array (n_sets, 2·κ·d')."""
        check_is_fitted(self, "gmm_")
        sets = _check_sets(sets, self.n_features_in_)
        n_sets = len(sets)
        counts = np.array([len(s) for s in sets], dtype=int)
        out = np.zeros((n_sets, self.n_features_out_))
        if counts.sum() == 0:
            return out
        z = self.pca_.transform(np.concatenate(sets))
        gamma = np.concatenate(
            [self.gmm_.predict_proba(z[i : i + 50_000]) for i in range(0, len(z), 50_000)]
        )
        # zero-, first- and second-order statistics of each set (one matrix product per set)
        w, mu, var = self.gmm_.weights_, self.gmm_.means_, self.gmm_.covariances_  # (κ, d')
        s0 = np.zeros((n_sets, self.n_components))
        s1 = np.zeros((n_sets, *mu.shape))
        s2 = np.zeros((n_sets, *mu.shape))
        bounds = np.concatenate([[0], np.cumsum(counts)])
        z2 = z * z
        for i in np.flatnonzero(counts):
            lo, hi = bounds[i], bounds[i + 1]
            s0[i] = gamma[lo:hi].sum(axis=0)
            s1[i] = gamma[lo:hi].T @ z[lo:hi]
            s2[i] = gamma[lo:hi].T @ z2[lo:hi]
        n = np.maximum(counts, 1)[:, None, None].astype(float)
        s0 = s0[:, :, None]
        g_mu = (s1 - mu * s0) / (np.sqrt(var) * n * np.sqrt(w)[:, None])
        g_sig = ((s2 - 2 * mu * s1 + mu**2 * s0) / var - s0) / (n * np.sqrt(2 * w)[:, None])
        out = np.concatenate([g_mu.reshape(n_sets, -1), g_sig.reshape(n_sets, -1)], axis=1)
        if self.normalize:
            out = np.sign(out) * np.abs(out) ** self.power
            norm = np.linalg.norm(out, axis=1, keepdims=True)
            out = np.divide(out, norm, out=np.zeros_like(out), where=norm > 0)
        return out


# --------------------------------------------------------------------------------------------
# Scenes: the per-frame inputs of the model
# --------------------------------------------------------------------------------------------


def _frame_list(seq, mask, name) -> np.ndarray:
    n_frames = len(seq.boxes)
    if isinstance(mask, str):
        if mask == "annotated":
            return np.flatnonzero(np.asarray(seq.annotated, dtype=bool))
        if mask == "all":
            return np.arange(n_frames)
        raise ValueError(f"frames_mask must be 'annotated', 'all' or boolean arrays, got {mask!r}")
    m = np.asarray(mask, dtype=bool)
    if m.shape != (n_frames,):
        raise ValueError(f"frames_mask for sequence {name!r} must have shape ({n_frames},)")
    return np.flatnonzero(m)


def extract(
    sequences,
    frames_mask="annotated",
    delta_t: int = 7,
    *,
    hog: bool = True,
    hog_kw: dict | None = None,
    min_motion: float = MIN_MOTION,
    edge: str = "skip",
    encoder: SceneEncoder | None = None,
) -> list[dict]:
    """Per-frame scenes of the model (eq. 2.2): the features of every present person and pair.

    Parameters
    ----------
    sequences : ActivitySequence or iterable of them
        Objects with the contract's fields (``name``, ``frames``, ``camera``, ``boxes``,
        ``activity``, ``pose``, ``tracks``, ``track_visible``, ``annotated``; ``dataset`` and
        ``group`` when present).
    frames_mask : "annotated", "all", or a list of boolean arrays (T,) (one per sequence)
        The frames described. With ``edge="skip"`` frames closer than Δt to either end of the
        sequence are left out (their window leaves the video).
    delta_t : int
        Δt (7: 15-frame trajectories, §2.7).
    hog : bool
        Compute x_hog (needs rendered ``frames``; ValueError naming the sequence otherwise).
    hog_kw : dict, optional
        Keyword arguments of :func:`hog_features`.
    min_motion, edge
        See :func:`trajectory_descriptors` and :func:`select_trajectories`.
    encoder : fitted SceneEncoder, optional
        Encode the trajectory sets at once (and drop them) instead of returning them.

    Returns
    -------
    list of dict, one per described frame with at least one present person (finite box):
        ``"x_hog"`` (I, Dh) or None; ``"x_traj_sets"`` list of I arrays (n_i, d);
        ``"y_sets"`` I × I nested list (:func:`pairwise_trajectory_features`); ``"x_traj"`` and
        ``"y"`` None until encoded (then (I, Dt) and (I, I, Dy), zero diagonal);
        ``"boxes"`` (I, 4); ``"camera"`` dict; ``"pose"`` (I,); ``"activity"`` (I,);
        ``"person"`` (I,) the column of each person in the sequence's arrays; ``"group"`` (I,)
        when the sequence has groups; ``"sequence"`` name; ``"dataset"``; ``"frame"`` t.
    """
    if hasattr(sequences, "tracks"):
        sequences = [sequences]
    sequences = list(sequences)
    masks: Iterable = (
        [frames_mask] * len(sequences) if isinstance(frames_mask, str) else list(frames_mask)
    )
    masks = list(masks)
    if len(masks) != len(sequences):
        raise ValueError(f"frames_mask: {len(masks)} masks for {len(sequences)} sequences")
    if encoder is not None:
        check_is_fitted(encoder, "individual_")
    scenes = []
    for seq, mask in zip(sequences, masks, strict=True):
        name = getattr(seq, "name", "?")
        if hog and seq.frames is None:
            raise ValueError(f"sequence {name!r} has no rendered frames: pass hog=False")
        boxes_all = np.asarray(seq.boxes, dtype=float)
        n_frames = len(boxes_all)
        group = getattr(seq, "group", None)
        for t in _frame_list(seq, mask, name):
            t = int(t)
            if edge == "skip" and (t - delta_t < 0 or t + delta_t >= n_frames):
                continue
            person = np.flatnonzero(np.isfinite(boxes_all[t]).all(axis=1))
            if len(person) == 0:
                continue
            boxes = boxes_all[t, person]
            args = (seq.tracks, seq.track_visible, t, boxes, delta_t)
            kw = {"min_motion": min_motion, "edge": edge}
            tr = select_trajectories(*args, edge=edge)
            scene = {
                "x_hog": (
                    hog_features([seq.frames[t]] * len(person), boxes, **(hog_kw or {}))
                    if hog
                    else None
                ),
                "x_traj_sets": trajectory_features(*args, trajectories=tr, **kw),
                "y_sets": pairwise_trajectory_features(*args, trajectories=tr, **kw),
                "x_traj": None,
                "y": None,
                "boxes": boxes,
                "camera": seq.camera,
                "pose": np.asarray(seq.pose)[t, person],
                "activity": np.asarray(seq.activity)[t, person],
                "person": person,
                "sequence": name,
                "dataset": getattr(seq, "dataset", None),
                "frame": t,
            }
            if group is not None:
                scene["group"] = np.asarray(group)[t, person]
            if encoder is not None:
                scene = encoder.transform([scene])[0]
            scenes.append(scene)
    return scenes


def _pair_sets(scenes: Sequence[dict]) -> list[np.ndarray]:
    out = []
    for scene in scenes:
        sets = scene["y_sets"]
        n = len(sets)
        out.extend(sets[i][j] for i in range(n) for j in range(i + 1, n))
    return out


class SceneEncoder(BaseEstimator):
    """Fisher-vector encoders of the individual and pairwise trajectory sets (§2.6).

    ``fit`` fits one :class:`FisherVectorEncoder` on the boxes' sets and another on the
    pairs' sets of the *training* scenes; ``transform`` returns copies of any scenes with
    ``"x_traj"`` (I, Dt) and ``"y"`` (I, I, Dy) filled (y[i, i] = 0, y[i, j] = y[j, i]).
    Parameters are those of :class:`FisherVectorEncoder`.

    Attributes
    ----------
    individual_, pairwise_ : FisherVectorEncoder
    """

    def __init__(
        self,
        n_components: int = 16,
        pca_fraction: float = 0.5,
        *,
        power: float = 0.5,
        var_floor: float = 1e-3,
        max_fit_samples: int = 100_000,
        random_state=None,
    ):
        self.n_components = n_components
        self.pca_fraction = pca_fraction
        self.power = power
        self.var_floor = var_floor
        self.max_fit_samples = max_fit_samples
        self.random_state = random_state

    def _encoder(self, seed) -> FisherVectorEncoder:
        return FisherVectorEncoder(
            self.n_components,
            self.pca_fraction,
            power=self.power,
            var_floor=self.var_floor,
            max_fit_samples=self.max_fit_samples,
            random_state=seed,
        )

    def fit(self, scenes, y=None):
        """Fit both encoders on the trajectory sets of the training ``scenes``."""
        scenes = list(scenes)
        for n, scene in enumerate(scenes):
            if scene.get("x_traj_sets") is None:
                raise ValueError(f"scenes[{n}] holds no trajectory sets (already encoded?)")
        rng = check_random_state(self.random_state)
        seeds = rng.randint(np.iinfo(np.int32).max, size=2)
        self.individual_ = self._encoder(int(seeds[0])).fit(
            [s for scene in scenes for s in scene["x_traj_sets"]]
        )
        pairs = _pair_sets(scenes)
        if not pairs:
            raise ValueError("the training scenes hold no pair of persons")
        self.pairwise_ = self._encoder(int(seeds[1])).fit(pairs)
        return self

    def transform(self, scenes, *, keep_sets: bool = False) -> list[dict]:
        """Encoded copies of ``scenes`` (the sets are dropped unless ``keep_sets``)."""
        check_is_fitted(self, "pairwise_")
        scenes = list(scenes)
        for n, scene in enumerate(scenes):
            if scene.get("x_traj_sets") is None:
                raise ValueError(f"scenes[{n}] holds no trajectory sets (already encoded?)")
        x_all = self.individual_.transform([s for sc in scenes for s in sc["x_traj_sets"]])
        p_all = self.pairwise_.transform(_pair_sets(scenes)) if scenes else None
        out, xi, pi = [], 0, 0
        dy = self.pairwise_.n_features_out_
        for scene in scenes:
            n = len(scene["x_traj_sets"])
            a, c = np.triu_indices(n, k=1)
            y = np.zeros((n, n, dy))
            y[a, c] = y[c, a] = p_all[pi : pi + len(a)]
            new = dict(scene, x_traj=x_all[xi : xi + n], y=y)
            if not keep_sets:
                new["x_traj_sets"] = new["y_sets"] = None
            out.append(new)
            xi, pi = xi + n, pi + len(a)
        return out
