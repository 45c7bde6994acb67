"""The Parse-like body-pose data set (thesis §6.2.2): rendering, caching, rotations, subsets.

Parse has 305 images of people, each labelled with the pixel coordinates of the 14 LSP joints
(:data:`.skeleton.LSP_JOINTS`). Being so small, its *training* images are augmented by every
rotation in [−12°, 12°] by 0.5° (§6.2.2: 49 angles, the labels rotated alike); :func:`rotate`
does that, and :func:`rotation_angles` gives the thesis's angles. Splits are by identity (no
person in two parts): :func:`hri_workbench.data.faces.identity_split` works on any data object
with ``.identity`` and row indexing, and is re-exported here as :func:`identity_split`.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from ...profiles import n_cores
from ...progress import progress_bar
from ...validation import check_int, check_real
from ..cache import cached_arrays
from ..faces.splits import identity_split  # re-exported: splits by person work on any data
from ..rows import ImageRows
from .poses import sample_draws, sample_people
from .renderer import render_parallel
from .skeleton import LSP_JOINTS, MIRROR_ORDER, mirror_joints

__all__ = [
    "IMAGENET_MEAN_RGB",
    "RENDERER_VERSION",
    "BodyPoseData",
    "identity_split",
    "render_bodies",
    "rotate",
    "rotation_angles",
]

#: Bumped whenever the people, the pose draws or the renderer change (old caches are not reused).
RENDERER_VERSION = 4

#: The ImageNet mean colour (0–255, RGB), the "μ" fill of §6.6's α-μPad.
IMAGENET_MEAN_RGB = (123.675, 116.28, 103.53)


@dataclass
class BodyPoseData(ImageRows):
    """Rendered people and their 14 joints (numpy arrays, one row per image).

    Attributes
    ----------
    images : uint8 array (N, S, S, 3)
    joints : float32 array (N, 14, 2)
        (x, y) pixels of the :data:`~.skeleton.LSP_JOINTS` (x right, y down; pixel i spans
        [i, i + 1)), the faces' convention.
    visible : bool array (N, 14)
        Inside the image and not hidden by the body itself.
    identity : int32 array (N,)
        The person (shape and clothes), for identity-disjoint splits.
    """

    images: np.ndarray
    joints: np.ndarray
    visible: np.ndarray
    identity: np.ndarray

    def __post_init__(self):
        self._check_rows()
        if self.joints.shape[1:] != (len(LSP_JOINTS), 2):
            raise ValueError(f"joints must have shape (N, 14, 2), got {self.joints.shape}")

    def subset(self, indices) -> BodyPoseData:
        """The rows ``indices`` (an index array, a slice or a boolean mask)."""
        return self[np.asarray(indices) if not isinstance(indices, slice) else indices]

    @property
    def joint_targets(self) -> np.ndarray:
        """Joints flattened to (N, 28): x₁, y₁, …, x₁₄, y₁₄ — the regression targets."""
        return self.joints.reshape(len(self), -1)

    def mirrored(self) -> BodyPoseData:
        """The images flipped left-right, joints mirrored and renamed (:func:`mirror_joints`)."""
        return BodyPoseData(
            images=self.images[:, :, ::-1].copy(),
            joints=mirror_joints(self.joints, self.image_size),
            visible=self.visible[:, list(MIRROR_ORDER)],
            identity=self.identity.copy(),
        )

    def to_arrays(self) -> dict[str, np.ndarray]:
        """The fields by name (the arrays themselves, not copies)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


def render_bodies(
    n_images: int,
    *,
    n_identities: int = 30,
    image_size: int = 64,
    clutter_share: float = 0.5,
    seed: int = 0,
    progress: bool = True,
    use_cache: bool = True,
    n_workers: int | None = None,
) -> BodyPoseData:
    """Render a Parse-like body-pose data set, or load it from the cache (thesis §6.2.2).

    Parameters
    ----------
    n_images : int
        Parse has 305.
    n_identities : int
        Distinct people, dealt evenly over the images (Parse's images are of different people;
        a few dozen identities keep identity-disjoint splits meaningful).
    image_size : int
        Side of the square images, 32–256 pixels (64 by default).
    clutter_share : float in [0, 1]
        Share of the images whose background has clutter (the rest: a plain gradient).
    seed : int
        People and per-image draws; the same arguments give the same images.
    progress : bool
        A progress bar.
    use_cache : bool
        Read and write ``<cache>/bodies/`` (:mod:`hri_workbench.data.cache`).
    n_workers : int, optional
        Rendering processes (default: the machine's cores); the result does not depend on it.

    Returns
    -------
    BodyPoseData
    """
    check_int(n_images, "n_images", low=1)
    check_int(n_identities, "n_identities", low=1)
    check_int(image_size, "image_size", low=32, high=256)
    check_real(clutter_share, "clutter_share", low=0, high=1)
    check_int(seed, "seed", low=0)
    if n_workers is not None:
        check_int(n_workers, "n_workers", low=1)
    params = dict(
        version=RENDERER_VERSION,
        n_images=int(n_images),
        n_identities=int(n_identities),
        image_size=int(image_size),
        clutter_share=float(clutter_share),
        seed=int(seed),
    )

    def build():
        people = sample_people(n_identities, seed)
        draws = sample_draws(n_images, n_identities, seed, clutter_share)
        workers = n_workers if n_workers is not None else n_cores()
        with progress_bar(
            total=n_images, desc="rendering bodies", unit="img", disable=not progress
        ) as bar:
            out = render_parallel(people, draws, image_size, workers, progress=bar.update)
        return {**out, "identity": draws.identity.astype(np.int32)}

    arrays = cached_arrays("bodies", params, build, use_cache=use_cache)
    return BodyPoseData(**{f.name: arrays[f.name] for f in fields(BodyPoseData)})


def rotation_angles(limit: float = 12.0, step: float = 0.5) -> np.ndarray:
    """§6.2.2's rotation angles: every multiple of ``step`` in [−limit, limit] (49 by default)."""
    limit = check_real(limit, "limit", low=0)
    step = check_real(step, "step", low=0, low_open=True)
    k = int(np.floor(limit / step + 1e-9))
    return np.arange(-k, k + 1) * step


def _fill_colour(fill, images: np.ndarray) -> np.ndarray:
    """The fill as (N, 3) floats: a number, an RGB triple, or "mean" (each image's mean colour)."""
    if isinstance(fill, str):
        if fill != "mean":
            raise ValueError(f'fill must be a number, an RGB triple or "mean", got {fill!r}')
        return images.reshape(len(images), -1, 3).mean(axis=1)
    colour = np.asarray(fill, dtype=float)
    if colour.shape not in ((), (3,)) or not np.all((colour >= 0) & (colour <= 255)):
        raise ValueError(
            f'fill must be a number, an RGB triple in [0, 255] or "mean", got {fill!r}'
        )
    return np.broadcast_to(colour, (len(images), 3))


def rotate(data: BodyPoseData, angles_deg, fill=0.0) -> BodyPoseData:
    """Every image rotated by every angle about its centre, joints rotated alike (§6.2.2).

    Positive angles turn the image anticlockwise as it is shown (x right, y down). Pixels are
    interpolated bilinearly (``scipy.ndimage.rotate``, order 1); the corners uncovered by the
    rotation get ``fill`` (§6.6: "padding plays a role only in rotated images"). Joints that
    leave the image become invisible; identities are kept.

    Parameters
    ----------
    data : BodyPoseData
    angles_deg : float or array-like of float
        E.g. :func:`rotation_angles` (the thesis's 49 angles, training images only).
    fill : float, RGB triple or "mean"
        0 (zero padding), a colour in 0–255 (e.g. :data:`IMAGENET_MEAN_RGB`), or "mean": each
        image's own mean colour.

    Returns
    -------
    BodyPoseData
        ``len(data) × len(angles)`` rows, image-major: row ``n · A + a`` is image ``n`` turned by
        ``angles[a]``.
    """
    # scipy.ndimage takes ~0.3 s to import: loaded for rotations only
    from scipy import ndimage

    angles = np.atleast_1d(np.asarray(angles_deg, dtype=float))
    if angles.ndim != 1 or not np.isfinite(angles).all() or len(angles) == 0:
        raise ValueError(f"angles_deg must be finite numbers, got {angles_deg!r}")
    colour = _fill_colour(fill, data.images)[:, None, None, :]
    size = data.image_size
    shifted = data.images.astype(np.float32) - colour.astype(np.float32)
    n, a_count = len(data), len(angles)
    images = np.empty((n, a_count, size, size, 3), dtype=np.uint8)
    joints = np.empty((n, a_count, len(LSP_JOINTS), 2), dtype=np.float32)
    centre = size / 2
    for a, angle in enumerate(angles):
        # fill − fill = 0 outside: bilinear rotation of (image − fill) plus fill equals rotating
        # the image with the fill colour outside it, channel by channel
        turned = ndimage.rotate(shifted, angle, axes=(2, 1), reshape=False, order=1, cval=0.0)
        images[:, a] = np.clip(np.round(turned + colour), 0, 255).astype(np.uint8)
        t = np.radians(angle)
        dx, dy = data.joints[..., 0] - centre, data.joints[..., 1] - centre
        joints[:, a, :, 0] = centre + np.cos(t) * dx + np.sin(t) * dy
        joints[:, a, :, 1] = centre - np.sin(t) * dx + np.cos(t) * dy
    inside = np.all((joints >= 0) & (joints < size), axis=-1)
    return BodyPoseData(
        images=images.reshape(n * a_count, size, size, 3),
        joints=joints.reshape(n * a_count, len(LSP_JOINTS), 2),
        visible=(np.repeat(data.visible, a_count, axis=0) & inside.reshape(n * a_count, -1)),
        identity=np.repeat(data.identity, a_count),
    )
