"""Augmentation by horizontal mirroring (§5.4: "the data is augmented using mirroring").

Each training sample of a mini-batch is flipped with probability 1/2 (:func:`mirror_batch`);
its targets follow the dataset's mirror rule (head pose: yaw and roll change sign; landmarks:
x → W − x and left and right swap), supplied by the data module as ``mirror_targets``, and
:func:`standardized_mirror` applies such a rule to standardised targets.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import torch

from .images import float_tensor
from .prefix import PrefixFeatures

__all__ = ["mirror_batch", "standardized_mirror"]


def mirror_batch(
    images: Any,
    idx: torch.Tensor,
    batch: tuple[torch.Tensor, torch.Tensor, torch.Tensor | None],
    gen: torch.Generator,
    mirror_targets: Callable[[torch.Tensor], Any],
    mirror_weights: Callable[[torch.Tensor], Any] | None = None,
) -> None:
    """Flip each sample of a mini-batch with probability 1/2, in place (§5.4).

    Parameters
    ----------
    images : uint8 array, float tensor or PrefixFeatures
        The training set the mini-batch comes from (PrefixFeatures give the flipped samples'
        precomputed ``mirrored`` features).
    idx : torch.Tensor
        The rows of ``images`` in the mini-batch.
    batch : (x, y, w)
        The mini-batch's network input, float32 targets (k, D) and weights (or None): copies,
        modified in place.
    gen : torch.Generator
        Draws the coin flips.
    mirror_targets : callable
        The targets (k, D) of the flipped rows → their mirrored targets, same shape.
    mirror_weights : callable, optional
        Per-component weights (k, D) of the flipped rows → permuted alike; without it, flipped
        rows keep their weights.

    Raises
    ------
    ValueError
        When ``mirror_targets`` returns another shape.
    """
    x, y, w = batch
    flip = torch.rand(len(idx), generator=gen) < 0.5
    if not flip.any():
        return
    if isinstance(images, PrefixFeatures):
        x[flip] = images.mirrored[idx[flip]]
    else:
        x[flip] = x[flip].flip(-1)
    mirrored = float_tensor(mirror_targets(y[flip].clone()))
    if mirrored.shape != (int(flip.sum()), y.shape[1]):
        raise ValueError(
            f"mirror_targets must return shape {(int(flip.sum()), y.shape[1])}, got "
            f"{tuple(mirrored.shape)}"
        )
    y[flip] = mirrored
    if w is not None and w.ndim == 2 and mirror_weights is not None:
        w[flip] = float_tensor(mirror_weights(w[flip].clone()))


def standardized_mirror(mirror_targets: Callable, mean, scale) -> Callable:
    """``mirror_targets`` for standardised targets z = (t − mean) / scale.

    The dataset's rule acts on targets in their own units, so z is mapped back, mirrored and
    standardised again.
    """
    m = torch.as_tensor(np.asarray(mean), dtype=torch.float32)
    s = torch.as_tensor(np.asarray(scale), dtype=torch.float32)

    def mirror(z):
        raw = torch.as_tensor(mirror_targets(z * s + m), dtype=torch.float32)
        return (raw - m) / s

    return mirror
