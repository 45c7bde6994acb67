"""Loader of the Parse data set (Ramanan [138]; thesis §6.2.2): 305 people, 14 joints each.

Layout (Ramanan's release, unpacked)::

    im0001.jpg ... im0305.jpg     the images
    labels.mat                    ``ptsAll``: the joints, (14, 2, 305) (x, y per joint per image)

The 14 joints are in LSP order (:data:`hri_workbench.data.bodies.skeleton.LSP_JOINTS`: right
ankle, knee, hip, left hip, knee, ankle, right wrist, elbow, shoulder, left shoulder, elbow,
wrist, neck, head top). The standard split, which §6.2.2 uses, is the first 100 images for
training and the last 205 for testing (:data:`SPLIT`).

:func:`load` returns :class:`~hri_workbench.data.bodies.BodyPoseData`, the object of the
rendered Parse-like people of :func:`hri_workbench.data.bodies.render_bodies`: each image centred
in a black square, resized to ``image_size``, the joints mapped alike; ``visible`` where the
joint lies inside the image; ``identity`` the image number (every image is another person).
The ``.mat`` file is read with :func:`scipy.io.loadmat` (MATLAB v5 format, no pickle).
"""

from __future__ import annotations

import re

import numpy as np

from ..progress import progress_bar
from ._real import DataFormatError, crop_square, find_root, need, read_image

__all__ = ["SPLIT", "load", "read_joints"]

#: The standard split: image numbers (1-based) of each part.
SPLIT = {"train": range(1, 101), "test": range(101, 306)}
_IMAGE = re.compile(r"^im(\d{4})\.(jpg|png)$")


def read_joints(path) -> np.ndarray:
    """``labels.mat``'s ``ptsAll`` as float64 (N, 14, 2)."""
    from scipy.io import loadmat

    path = need(path, "Parse joints (labels.mat)")
    try:
        mat = loadmat(path)
    except (ValueError, OSError) as exc:
        raise DataFormatError(f"{path}: not a MATLAB file ({exc})") from None
    if "ptsAll" not in mat:
        keys = sorted(k for k in mat if not k.startswith("__"))
        raise DataFormatError(f"{path}: no variable 'ptsAll' (found {keys})")
    pts = np.asarray(mat["ptsAll"], dtype=np.float64)
    if pts.ndim != 3 or pts.shape[:2] != (14, 2):
        raise DataFormatError(f"{path}: ptsAll must be (14, 2, N), got {pts.shape}")
    return np.transpose(pts, (2, 0, 1))


def load(root, part: str = "train", image_size: int = 64, progress: bool = False):
    """Read one part (``train``, ``test`` or ``all``) into :class:`BodyPoseData`."""
    from .bodies.dataset import BodyPoseData

    if part not in (*SPLIT, "all"):
        raise ValueError(f"part must be 'train', 'test' or 'all', got {part!r}")
    base = find_root(root, "labels.mat", "Parse data", also=("PARSE", "parse"))
    joints_all = read_joints(base / "labels.mat")
    images_found = {int(m.group(1)): p for p in base.iterdir() if (m := _IMAGE.match(p.name))}
    numbers = list(SPLIT["train"]) + list(SPLIT["test"]) if part == "all" else list(SPLIT[part])
    if len(joints_all) < max(numbers):
        raise DataFormatError(
            f"{base / 'labels.mat'}: ptsAll holds {len(joints_all)} images, the split needs "
            f"{max(numbers)}"
        )
    n = len(numbers)
    images = np.empty((n, image_size, image_size, 3), np.uint8)
    joints = np.empty((n, 14, 2), np.float32)
    for i, k in enumerate(progress_bar(numbers, desc=f"Parse {part}", disable=not progress)):
        if k not in images_found:
            raise FileNotFoundError(f"Parse image {k} is missing: looked for {base}/im{k:04d}.jpg")
        image = read_image(images_found[k])
        h, w = image.shape[:2]
        images[i], to_crop = crop_square(image, (0, 0, w, h), image_size)
        joints[i] = to_crop(joints_all[k - 1])
    visible = np.all((joints >= 0) & (joints < image_size), axis=2)
    return BodyPoseData(
        images=images, joints=joints, visible=visible, identity=np.asarray(numbers, np.int32)
    )
