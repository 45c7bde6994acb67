"""Box arrays (N, 4) [x0, y0, x1, y1]: the checks shared by HOG and the trajectory selection."""

from __future__ import annotations

import numpy as np

__all__ = ["as_boxes", "check_box_values"]


def as_boxes(boxes) -> np.ndarray:
    """``boxes`` as a float array (N, 4); ValueError naming the shape otherwise."""
    b = np.asarray(boxes, dtype=float)
    if b.ndim != 2 or b.shape[1] != 4:
        raise ValueError(f"boxes must have shape (N, 4) [x0, y0, x1, y1], got {b.shape}")
    return b


def check_box_values(b: np.ndarray) -> None:
    """Raise ValueError naming the first box that is not finite or is empty."""
    bad = ~np.isfinite(b).all(axis=1)
    if bad.any():
        raise ValueError(f"boxes[{int(np.flatnonzero(bad)[0])}] is not finite: {b[bad][0]}")
    bad = (b[:, 2] <= b[:, 0]) | (b[:, 3] <= b[:, 1])
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"boxes[{i}] = {b[i]} must have x1 > x0 and y1 > y0")
