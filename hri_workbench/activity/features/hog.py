"""HOG of person boxes (Dalal & Triggs [32]): the posture feature x_i^HOG of thesis §2.6."""

from __future__ import annotations

from typing import Any

import numpy as np
from skimage.feature import hog
from skimage.transform import resize

from .boxes import as_boxes, check_box_values

__all__ = ["hog_features"]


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
    b = as_boxes(boxes)
    if len(frames) != len(b):
        raise ValueError(f"frames ({len(frames)}) and boxes ({len(b)}) must have the same length")
    check_box_values(b)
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
