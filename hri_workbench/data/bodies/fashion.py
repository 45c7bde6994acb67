"""Fashion landmarks on the rendered humanoids: the synthetic analogue of FLD (thesis §5.4.1).

The Fashion Landmark Dataset (FLD, the thesis's [106]) labels clothes with up to eight landmarks:
left and right collar (C), sleeve (S), hem (H) and trouser leg (T), "left" and "right" being the
wearer's own, in three subsets of images: upper-body clothes (6 landmarks: C, S, H), lower-body
clothes (4: H, T; the hem is the waistline) and full-body clothes (all 8).

Our people are the humanoids of :func:`~.dataset.render_bodies`, who wear a long-sleeved shirt
(torso and arms) and long trousers. The garment's landmarks follow from the body's joints
(:func:`fashion_landmarks`):

=====================  ==================================================================
collar (LC, RC)        the neckline: 35 % of the way from each shoulder joint to the neck
sleeve (LS, RS)        the sleeve's end: the wrist
hem (LH, RH)           the shirt's bottom (the trousers' waistline): the hip joint, pushed
                       outwards by 40 % of the hip joints' distance (to the body's side)
trouser leg (LT, RT)   the trouser leg's end: the ankle
=====================  ==================================================================

:func:`fashion_subset` cuts each image to the box of a subset's landmarks (with a margin) and
resizes it, as FLD's images show the clothes. The crowd-like annotation noise is
:func:`crowd_noise`. This garment geometry is ours: FLD's landmarks are clicked on photographs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...validation import check_choice, check_int, check_real
from ..rows import ImageRows

__all__ = [
    "FASHION_LANDMARKS",
    "FASHION_SUBSETS",
    "FashionData",
    "FashionMirror",
    "crowd_noise",
    "fashion_landmarks",
    "fashion_subset",
]

#: The eight FLD landmarks, in the order of Tables 5.1–5.2 (L/R: the wearer's left and right).
FASHION_LANDMARKS = ("LC", "RC", "LS", "RS", "LH", "RH", "LT", "RT")

#: FLD's three subsets and the landmarks each labels.
FASHION_SUBSETS = {
    "upper": ("LC", "RC", "LS", "RS", "LH", "RH"),
    "lower": ("LH", "RH", "LT", "RT"),
    "full": FASHION_LANDMARKS,
}

# LSP joint indices (:data:`~.skeleton.LSP_JOINTS`)
_R_ANKLE, _R_HIP, _L_HIP, _L_ANKLE = 0, 2, 3, 5
_R_WRIST, _R_SHOULDER, _L_SHOULDER, _L_WRIST, _NECK = 6, 8, 9, 11, 12


def fashion_landmarks(joints: np.ndarray) -> np.ndarray:
    """The eight garment landmarks (N, 8, 2) of bodies with LSP ``joints`` (N, 14, 2).

    In :data:`FASHION_LANDMARKS`'s order; see the module's table for the geometry.
    """
    j = np.asarray(joints, dtype=np.float64)
    if j.ndim != 3 or j.shape[1:] != (14, 2):
        raise ValueError(f"joints must have shape (N, 14, 2) (LSP joints), got {j.shape}")
    neck = j[:, _NECK]
    hips = j[:, _L_HIP] - j[:, _R_HIP]
    out = np.stack(
        [
            j[:, _L_SHOULDER] + 0.35 * (neck - j[:, _L_SHOULDER]),
            j[:, _R_SHOULDER] + 0.35 * (neck - j[:, _R_SHOULDER]),
            j[:, _L_WRIST],
            j[:, _R_WRIST],
            j[:, _L_HIP] + 0.4 * hips,
            j[:, _R_HIP] - 0.4 * hips,
            j[:, _L_ANKLE],
            j[:, _R_ANKLE],
        ],
        axis=1,
    )
    return out


def _mirror_order(names) -> list[int]:
    """Where each landmark of ``names`` goes in a mirrored image (L and R swap)."""
    swap = {"L": "R", "R": "L"}
    return [list(names).index(swap[n[0]] + n[1:]) for n in names]


@dataclass
class FashionData(ImageRows):
    """Images of one FLD-like subset and their landmarks (one row per image).

    Attributes
    ----------
    images : uint8 array (N, S, S, 3)
    landmarks : float array (N, K, 2)
        (x, y) pixels of the subset's landmarks (:attr:`names`).
    identity : int32 array (N,)
        The person (for identity-disjoint splits).
    scale : float array (N,)
        Side of the crop in the rendered image over S (pixels of the crop per rendered pixel⁻¹).
    names : tuple of str
        The subset's landmarks, of :data:`FASHION_LANDMARKS`.
    """

    images: np.ndarray
    landmarks: np.ndarray
    identity: np.ndarray
    scale: np.ndarray
    names: tuple = FASHION_LANDMARKS

    def __post_init__(self):
        n = len(self.images)
        for name in ("landmarks", "identity", "scale"):
            if len(getattr(self, name)) != n:
                raise ValueError(f"{name} has {len(getattr(self, name))} rows but images has {n}")
        if self.images.ndim != 4 or self.images.shape[3] != 3 or self.images.dtype != np.uint8:
            raise ValueError(
                f"images must be uint8 (N, S, S, 3), got {self.images.dtype} {self.images.shape}"
            )
        if self.landmarks.shape[1:] != (len(self.names), 2):
            raise ValueError(
                f"landmarks must have shape (N, {len(self.names)}, 2), got {self.landmarks.shape}"
            )

    def __getitem__(self, index):
        index = np.arange(len(self))[index] if not isinstance(index, np.ndarray) else index
        return FashionData(
            self.images[index],
            self.landmarks[index],
            self.identity[index],
            self.scale[index],
            self.names,
        )

    @property
    def mirror_order(self) -> list[int]:
        """``landmarks[:, mirror_order]`` renames the landmarks of mirrored images."""
        return _mirror_order(self.names)


class FashionMirror:
    """``mirror_targets`` (or, with ``width=None``, ``mirror_weights``) of flattened landmarks.

    Targets (..., 2K): x → width − x and left/right swap; weights (..., 2K) are only permuted.
    A class, not a closure, so that the worker processes of :func:`hri_workbench.parallel.
    run_jobs` can take it.
    """

    def __init__(self, order, width: float | None):
        self.order = list(order)
        self.width = width

    def __call__(self, targets):
        """The mirrored targets (or permuted weights), of the same shape and type."""
        k = len(self.order)
        pts = targets.reshape(*targets.shape[:-1], k, 2)[..., self.order, :]
        if self.width is not None:
            sign = (
                pts.new_tensor([-1.0, 1.0]) if hasattr(pts, "new_tensor") else np.array([-1.0, 1.0])
            )
            pts = pts * sign
            pts[..., 0] += self.width
        return pts.reshape(targets.shape)


def fashion_subset(bodies, subset: str, size: int = 64, margin: float = 0.2) -> FashionData:
    """Each body image cut to its ``subset``'s landmarks and resized to ``size`` (FLD-like).

    The square crop is centred on the box of the subset's landmarks, its side the box's larger
    side times (1 + 2 · ``margin``); parts outside the image are black.

    Parameters
    ----------
    bodies : BodyPoseData
    subset : {"upper", "lower", "full"}
    size : int
    margin : float

    Returns
    -------
    FashionData
    """
    from skimage.transform import resize

    check_choice(subset, "subset", tuple(FASHION_SUBSETS))
    size = check_int(size, "size", low=8)
    margin = check_real(margin, "margin", low=0)
    names = FASHION_SUBSETS[subset]
    pts = fashion_landmarks(bodies.joints)[:, [FASHION_LANDMARKS.index(n) for n in names]]
    lo, hi = pts.min(axis=1), pts.max(axis=1)
    side = np.maximum((hi - lo).max(axis=1), 4.0) * (1 + 2 * margin)
    centre = (lo + hi) / 2
    left = np.round(centre[:, 0] - side / 2)
    top = np.round(centre[:, 1] - side / 2)
    side = np.round(side)
    pad = int(side.max()) + 1
    images = np.empty((len(bodies), size, size, 3), dtype=np.uint8)
    for n, img in enumerate(bodies.images):
        padded = np.pad(img, ((pad, pad), (pad, pad), (0, 0)))
        r0, c0, s = int(top[n]) + pad, int(left[n]) + pad, int(side[n])
        crop = padded[r0 : r0 + s, c0 : c0 + s]
        out = resize(crop, (size, size), order=1, anti_aliasing=s > size, preserve_range=True)
        images[n] = np.clip(np.round(out), 0, 255).astype(np.uint8)
    scale = size / side
    landmarks = (pts - np.stack([left, top], axis=1)[:, None, :]) * scale[:, None, None]
    return FashionData(
        images, landmarks.astype(np.float64), bodies.identity.copy(), scale, tuple(names)
    )


def crowd_noise(
    landmarks,
    names,
    image_size: float,
    misplaced: float,
    swapped: float,
    shift: float = 0.15,
    seed=0,
) -> tuple[np.ndarray, np.ndarray]:
    """Landmarks annotated as a crowd does (FLD's labels are crowd-sourced, §5.4.1).

    The thesis gives no noise model; ours has two kinds of mistakes:

    * **misplaced**: exactly round(``misplaced`` · N · K) landmarks, chosen uniformly, are
      clicked off by a distance d ~ N(``shift`` · S, (``shift`` · S / 4)²) (S: ``image_size``)
      in a uniform direction, clipped to the image;
    * **swapped**: exactly round(``swapped`` · N) images, chosen uniformly, have left and right
      exchanged (every L landmark labelled as its R twin: the annotator took the wearer's left
      for their own).

    Returns
    -------
    (ndarray, ndarray)
        The labels (N, K, 2), a new float64 array, and the mask (N, K) of the landmarks whose
        label is wrong (misplaced, or swapped where L and R differ by more than the ``shift``).
    """
    pts = np.array(landmarks, dtype=np.float64, copy=True)
    if pts.ndim != 3 or pts.shape[1:] != (len(names), 2):
        raise ValueError(f"landmarks must have shape (N, {len(names)}, 2), got {pts.shape}")
    check_real(misplaced, "misplaced", low=0, high=1)
    check_real(swapped, "swapped", low=0, high=1)
    n, k = pts.shape[:2]
    rng = np.random.default_rng(seed)
    truth = pts.copy()
    mask = np.zeros((n, k), dtype=bool)
    rows = rng.choice(n, size=round(swapped * n), replace=False)
    pts[rows] = pts[rows][:, _mirror_order(names)]
    far = np.linalg.norm(pts[rows] - truth[rows], axis=2) > shift * image_size
    mask[rows] = far
    flat = rng.choice(n * k, size=round(misplaced * n * k), replace=False)
    d = np.abs(rng.normal(shift * image_size, shift * image_size / 4, size=len(flat)))
    angle = rng.uniform(0, 2 * np.pi, size=len(flat))
    i, j = np.unravel_index(flat, (n, k))
    pts[i, j] += np.stack([d * np.cos(angle), d * np.sin(angle)], axis=1)
    pts = np.clip(pts, 0, image_size)
    mask[i, j] = True
    return pts, mask
