"""Input checks shared by the statistics functions: clear errors naming the argument."""

from __future__ import annotations

import numpy as np


def as_sample(x, name: str, *, min_size: int = 2) -> np.ndarray:
    """A 1-D float array with no NaN or infinity and at least ``min_size`` values."""
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be an array of numbers: {exc}") from exc
    if arr.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional, got shape {arr.shape}")
    if arr.size < min_size:
        raise ValueError(f"{name} needs at least {min_size} values, got {arr.size}")
    bad = ~np.isfinite(arr)
    if bad.any():
        where = np.flatnonzero(bad)
        raise ValueError(
            f"{name} holds {bad.sum()} NaN or infinite value(s), first at index {where[0]}"
        )
    return arr


def as_paired(a, b, names: tuple[str, str] = ("a", "b")) -> tuple[np.ndarray, np.ndarray]:
    """Two samples of equal length, checked as :func:`as_sample`."""
    a = as_sample(a, names[0])
    b = as_sample(b, names[1])
    if a.shape != b.shape:
        raise ValueError(
            f"paired samples must have the same length: {names[0]} has {a.size}, "
            f"{names[1]} has {b.size}"
        )
    return a, b
