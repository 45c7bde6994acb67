"""Synthetic head-pose data sets (thesis §4.5): rendering, label mirroring and face crops.

Identity-disjoint splits are in :mod:`.splits` (``identity_split`` is re-exported here).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from ...profiles import n_cores
from ...progress import progress_bar
from ...validation import check_choice, check_int, check_real
from ..cache import cached_arrays
from ..rows import ImageRows
from .head import LANDMARK_NAMES, MIRROR_ORDER, sample_identities
from .poses import POSE_KINDS, sample_poses
from .renderer import ImageParams, render_parallel, sample_backgrounds
from .splits import identity_split  # re-exported: it lived here

__all__ = [
    "RENDERER_VERSION",
    "HeadPoseData",
    "crop_faces",
    "identity_split",
    "landmark_mirror_targets",
    "mirror_landmarks",
    "mirror_pose",
    "pose_mirror_targets",
    "render_heads",
    "render_poses",
]

#: Bumped whenever the head model or the renderer changes, so that old caches are not reused.
RENDERER_VERSION = 1


@dataclass
class HeadPoseData(ImageRows):
    """Rendered heads and their labels (numpy arrays, one row per image).

    Attributes
    ----------
    images : uint8 array (N, S, S, 3)
    pose : float32 array (N, 3)
        (pitch, yaw, roll) in degrees, the convention of :mod:`hri_workbench.data.faces.poses`.
    landmarks : float32 array (N, 5, 2)
        (x, y) pixel coordinates (x right, y down; pixel i spans [i, i+1)) of the
        :data:`~hri_workbench.data.faces.head.LANDMARK_NAMES`.
    visible : bool array (N, 5)
        The landmark is inside the image and not hidden by the head itself.
    bbox : float32 array (N, 4)
        Face box (x_min, y_min, x_max, y_max) in pixels.
    identity : int32 array (N,)
    """

    images: np.ndarray
    pose: np.ndarray
    landmarks: np.ndarray
    visible: np.ndarray
    bbox: np.ndarray
    identity: np.ndarray

    def __post_init__(self):
        self._check_rows()

    @property
    def face_width(self) -> np.ndarray:
        """Width of each face box in pixels (the unit of the landmark failure rate, §5.4.4)."""
        return self.bbox[:, 2] - self.bbox[:, 0]

    @property
    def landmark_targets(self) -> np.ndarray:
        """Landmarks flattened to (N, 10): x₁, y₁, …, x₅, y₅ — the regression targets of §5.4.4."""
        return self.landmarks.reshape(len(self), -1)

    def mirrored(self) -> HeadPoseData:
        """The images flipped left-right, with every label flipped consistently."""
        s = self.image_size
        bbox = self.bbox.copy()
        bbox[:, 0], bbox[:, 2] = s - self.bbox[:, 2], s - self.bbox[:, 0]
        return HeadPoseData(
            images=self.images[:, :, ::-1].copy(),
            pose=mirror_pose(self.pose),
            landmarks=mirror_landmarks(self.landmarks, s),
            visible=self.visible[:, list(MIRROR_ORDER)],
            bbox=bbox,
            identity=self.identity.copy(),
        )

    def to_arrays(self) -> dict[str, np.ndarray]:
        """The fields by name (the arrays themselves, not copies)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


def mirror_pose(pose):
    """Pose labels of the mirrored images: pitch kept, yaw and roll negated (numpy or torch)."""
    if pose.shape[-1] != 3:
        raise ValueError(f"pose must end with 3 angles, got shape {tuple(pose.shape)}")
    sign = (
        pose.new_tensor([1.0, -1.0, -1.0])
        if hasattr(pose, "new_tensor")
        else np.array([1.0, -1.0, -1.0], dtype=pose.dtype)
    )
    return pose * sign


def mirror_landmarks(landmarks, width: float):
    """Landmarks of the mirrored images: x → width − x, and left and right swap.

    Accepts (..., 5, 2) or flattened (..., 10) arrays or tensors.
    """
    flat = landmarks.shape[-1] == 2 * len(LANDMARK_NAMES)
    pts = landmarks.reshape(*landmarks.shape[:-1], len(LANDMARK_NAMES), 2) if flat else landmarks
    if pts.shape[-2:] != (len(LANDMARK_NAMES), 2):
        raise ValueError(
            f"landmarks must have shape (..., 5, 2) or (..., 10), got {tuple(landmarks.shape)}"
        )
    out = pts[..., list(MIRROR_ORDER), :]
    out = out * (
        out.new_tensor([-1.0, 1.0]) if hasattr(out, "new_tensor") else np.array([-1.0, 1.0])
    )
    out[..., 0] += width
    return out.reshape(landmarks.shape) if flat else out


def pose_mirror_targets(targets):
    """``mirror_targets`` for :func:`hri_workbench.regression.training.fit` on pose targets."""
    return mirror_pose(targets)


def landmark_mirror_targets(width: float):
    """``mirror_targets`` for landmark targets (N, 10) of images ``width`` pixels wide."""

    def mirror(targets):
        return mirror_landmarks(targets, width)

    return mirror


def _draw_params(n_images, n_identities, pose, clutter, jitter, seed) -> ImageParams:
    rng = np.random.default_rng([seed, 1])
    identity = rng.permutation(np.resize(np.arange(n_identities), n_images))
    light = np.stack(
        [
            rng.uniform(-1, 1, n_images),
            rng.uniform(-1, -0.2, n_images),
            rng.uniform(-0.3, 1, n_images),
        ],
        1,
    )
    light /= np.linalg.norm(light, axis=1, keepdims=True)
    colours, shapes = sample_backgrounds(n_images, rng, clutter)
    offset = np.zeros((n_images, 3))
    offset[:, [0, 2]] = rng.uniform(-jitter, jitter, size=(n_images, 2))
    return ImageParams(
        identity=identity,
        pose=sample_poses(pose, n_images, rng),
        offset=offset,
        light_direction=light,
        light_colour=rng.uniform(0.7, 1.0, size=(n_images, 3)),
        light_coeffs=np.stack(
            [
                rng.uniform(0.3, 0.6, n_images),
                rng.uniform(0.4, 0.8, n_images),
                rng.uniform(0.0, 0.1, n_images),
            ],
            1,
        ),
        background=colours,
        clutter=shapes,
    )


def render_heads(
    n_images: int,
    *,
    n_identities: int = 50,
    pose: str = "biwi",
    image_size: int = 64,
    clutter: bool = False,
    jitter: float = 0.01,
    seed: int = 0,
    n_workers: int | None = None,
    progress: bool = True,
    use_cache: bool = True,
) -> HeadPoseData:
    """Render a synthetic head-pose data set, or load it from the cache (thesis §4.5).

    Parameters
    ----------
    n_images : int
    n_identities : int
        Distinct synthetic people (the thesis used 50 MakeHuman models); images are spread
        evenly over them.
    pose : {"uniform", "biwi", "s2g", "ssv", "yaw"}
        The pose sampler (:func:`hri_workbench.data.faces.poses.sample_poses`).
    image_size : int
        Side of the square images, 32–224 (64 by default).
    clutter : bool
        Random rectangles and discs in the background instead of a plain gradient.
    jitter : float
        Random head translation in metres (the head is about 0.19 m tall), as a face detector's
        crop would leave it.
    seed : int
        Identities and per-image draws; the same arguments give the same images.
    n_workers : int, optional
        Rendering processes (default: the machine's cores). The result does not depend on it.
    progress : bool
        A ``tqdm`` progress bar.
    use_cache : bool
        Read and write ``<cache>/heads/`` (:mod:`hri_workbench.data.cache`).

    Returns
    -------
    HeadPoseData
    """
    check_choice(pose, "pose", POSE_KINDS)
    check_int(n_images, "n_images", low=1)
    check_int(image_size, "image_size", low=32, high=224)
    check_int(n_identities, "n_identities", low=1)
    params = dict(
        version=RENDERER_VERSION,
        n_images=int(n_images),
        n_identities=int(n_identities),
        pose=pose,
        image_size=int(image_size),
        clutter=bool(clutter),
        jitter=float(jitter),
        seed=int(seed),
    )

    def build():
        identities = sample_identities(n_identities, seed=seed)
        draws = _draw_params(n_images, n_identities, pose, clutter, jitter, seed)
        workers = n_workers if n_workers is not None else n_cores()
        with progress_bar(
            total=n_images, desc=f"rendering {pose} heads", unit="img", disable=not progress
        ) as bar:
            out = render_parallel(
                identities, draws, image_size, n_workers=workers, progress=bar.update
            )
        return {
            **out,
            "pose": draws.pose.astype(np.float32),
            "identity": draws.identity.astype(np.int32),
        }

    arrays = cached_arrays("heads", params, build, use_cache=use_cache)
    return HeadPoseData(**{f.name: arrays[f.name] for f in fields(HeadPoseData)})


def render_poses(
    poses,
    *,
    identity: int = 0,
    n_identities: int = 1,
    image_size: int = 64,
    clutter: bool = False,
    seed: int = 0,
) -> HeadPoseData:
    """Render one identity at the given poses, head centred, with a fixed frontal light.

    For figures and checks (a yaw sweep under a slider, the label-convention tests); data sets for
    training come from :func:`render_heads`.

    Parameters
    ----------
    poses : array-like (n, 3)
        (pitch, yaw, roll) in degrees.
    identity : int
        Which of the ``n_identities`` people drawn with ``seed``.
    """
    poses = np.atleast_2d(np.asarray(poses, dtype=float))
    if poses.ndim != 2 or poses.shape[1] != 3:
        raise ValueError(f"poses must have shape (n, 3), got {poses.shape}")
    check_int(identity, "identity", low=0, high=n_identities - 1)
    n = len(poses)
    people = sample_identities(n_identities, seed=seed)
    colours, shapes = sample_backgrounds(n, np.random.default_rng(seed), clutter)
    light = np.tile([0.3, -1.0, 0.5], (n, 1))
    params = ImageParams(
        identity=np.full(n, identity),
        pose=poses,
        offset=np.zeros((n, 3)),
        light_direction=light / np.linalg.norm(light[0]),
        light_colour=np.ones((n, 3)),
        light_coeffs=np.tile([0.45, 0.6, 0.05], (n, 1)),
        background=colours,
        clutter=shapes,
    )
    out = render_parallel(people, params, image_size, n_workers=1)
    return HeadPoseData(
        **out, pose=poses.astype(np.float32), identity=np.full(n, identity, dtype=np.int32)
    )


def crop_faces(data: HeadPoseData, size: int | None = None, margin: float = 0.15) -> HeadPoseData:
    """Each image cut to a square around its face box and resized to ``size``.

    These are face crops, as the face-landmark data sets of §5.4.4 (LFW and NET) are.
    The square is centred on the face box, its side max(width, height) · (1 + 2 · margin);
    parts outside the image are black. Landmarks and boxes are mapped by the same translation
    and scale; pose, visibility and identity are unchanged.

    Parameters
    ----------
    data : HeadPoseData
    size : int, optional
        Side of the crops (default: the images' side). Render larger than ``size`` for crops
        that are not up-sampled.
    margin : float
        Border around the face box, as a fraction of its larger side (≥ 0).

    Returns
    -------
    HeadPoseData
    """
    # skimage.transform pulls in scipy.ndimage (~0.4 s): loaded here, for crops only, so that
    # hw.data.faces stays quick to import
    from skimage.transform import resize

    size = check_int(data.image_size if size is None else size, "size", low=2)
    margin = check_real(margin, "margin", low=0)
    x0, y0, x1, y1 = (data.bbox[:, i] for i in range(4))
    side = np.maximum(x1 - x0, y1 - y0) * (1 + 2 * margin)
    if not np.all(side > 0):
        raise ValueError("every face box must have a positive width or height to be cropped")
    left = (x0 + x1) / 2 - side / 2
    top = (y0 + y1) / 2 - side / 2
    pad = int(np.ceil(side.max())) + 1
    images = np.empty((len(data), size, size, data.images.shape[3]), dtype=np.uint8)
    for n, img in enumerate(data.images):
        padded = np.pad(img, ((pad, pad), (pad, pad), (0, 0)))
        r0, c0 = round(float(top[n])) + pad, round(float(left[n])) + pad
        s = round(float(side[n]))
        crop = padded[r0 : r0 + s, c0 : c0 + s]
        out = resize(crop, (size, size), order=1, anti_aliasing=s > size, preserve_range=True)
        images[n] = np.clip(np.round(out), 0, 255).astype(np.uint8)
    # the same integer crop as the pixels, so that labels and pixels agree
    left_i = np.round(left)
    top_i = np.round(top)
    scale = size / np.round(side)
    landmarks = data.landmarks.copy()
    landmarks[..., 0] = (landmarks[..., 0] - left_i[:, None]) * scale[:, None]
    landmarks[..., 1] = (landmarks[..., 1] - top_i[:, None]) * scale[:, None]
    bbox = data.bbox.astype(np.float64).copy()
    bbox[:, [0, 2]] = (bbox[:, [0, 2]] - left_i[:, None]) * scale[:, None]
    bbox[:, [1, 3]] = (bbox[:, [1, 3]] - top_i[:, None]) * scale[:, None]
    return HeadPoseData(
        images=images,
        pose=data.pose.copy(),
        landmarks=landmarks.astype(data.landmarks.dtype),
        visible=data.visible.copy(),
        bbox=bbox.astype(data.bbox.dtype),
        identity=data.identity.copy(),
    )
