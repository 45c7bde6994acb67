"""The outputs of a network's frozen blocks, computed once: :class:`PrefixFeatures`.

When the blocks below ``finetune_from`` are frozen (CB¹–CB⁴ in the thesis's VGG-16 baseline,
Table 6.1) they are in eval mode and never change, so every epoch would recompute the same
activations. :func:`prefix_features` computes them once (the mirrored images' too) and
:func:`~.loop.fit` trains the rest of the network on them — the same updates, about five times
faster on a CPU (``benchmarks/bench_regression.py``).

A :class:`PrefixFeatures` is accepted wherever images are; :func:`n_samples`, :func:`rows` and
:func:`forward` are what the loop uses to treat both alike (the whole network on images, the
rest of it on prefix features).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from torch import nn

from .images import check_image_batch, images_to_tensor

__all__ = [
    "PrefixFeatures",
    "forward",
    "has_frozen_prefix",
    "model_device",
    "n_samples",
    "prefix_features",
    "rows",
]


@dataclass(frozen=True)
class PrefixFeatures:
    """A model's frozen-prefix outputs for a set of images: what its trainable part sees.

    Made by :func:`prefix_features`; accepted wherever images are (:func:`~.loop.fit`,
    :func:`~.loop.predict`, :func:`~.loop.evaluate_mse`) for the model that made them, whose
    ``forward_from_prefix`` then runs the rest of the network.

    Attributes
    ----------
    features : torch.Tensor, shape (N, ...)
        float32 outputs of the frozen blocks for the images.
    mirrored : torch.Tensor or None
        The same for the horizontally flipped images (for :func:`~.loop.fit`'s mirroring), or
        None.
    """

    features: torch.Tensor
    mirrored: torch.Tensor | None = None

    def __post_init__(self) -> None:
        if self.mirrored is not None and self.mirrored.shape != self.features.shape:
            raise ValueError(
                f"mirrored features have shape {tuple(self.mirrored.shape)}, features "
                f"{tuple(self.features.shape)}"
            )

    def __len__(self) -> int:
        return int(self.features.shape[0])

    @property
    def nbytes(self) -> int:
        """Memory held, in bytes."""
        m = 0 if self.mirrored is None else self.mirrored.nelement() * self.mirrored.element_size()
        return self.features.nelement() * self.features.element_size() + m


def has_frozen_prefix(model: nn.Module) -> bool:
    """Whether ``model`` exposes a non-empty frozen prefix.

    That is ``has_frozen_prefix`` true and a ``forward_from_prefix`` method, as
    :class:`~..backbones.RegressionNet` and :class:`~..deep_ir.DeepIRNet` have.
    """
    return bool(getattr(model, "has_frozen_prefix", False)) and hasattr(
        model, "forward_from_prefix"
    )


def prefix_features(
    model: nn.Module,
    images: np.ndarray | torch.Tensor,
    *,
    mirror: bool = False,
    batch_size: int = 256,
    max_bytes: float | None = None,
) -> PrefixFeatures | None:
    """The outputs of ``model``'s frozen blocks for ``images``, computed once (no gradients).

    The frozen blocks (below ``finetune_from``) are always in eval mode and have no trainable
    parameter, so their outputs are a fixed function of the image: training the rest of the
    network on them gives the same updates as running the whole network at every step.

    Parameters
    ----------
    model : torch.nn.Module
        A model with ``has_frozen_prefix``, ``prefix_forward(x)`` and ``forward_from_prefix(h)``.
    images : uint8 array (N, H, W, C) or float tensor (N, C, H, W)
        PrefixFeatures are returned as they are.
    mirror : bool
        Also compute the outputs for the horizontally flipped images (``PrefixFeatures.mirrored``).
    batch_size : int
        Images per forward pass.
    max_bytes : float, optional
        Return None instead when the result would take more memory than this.

    Returns
    -------
    PrefixFeatures or None
        None when the model has no frozen prefix or the budget is exceeded.
    """
    n = n_samples(images, "images")
    if isinstance(images, PrefixFeatures):
        return images
    if not has_frozen_prefix(model) or n == 0:
        return None
    device = model_device(model)

    def run(idx: torch.Tensor, flip: bool) -> torch.Tensor:
        x = rows(images, idx)
        if flip:
            x = x.flip(-1)
        # channels-last input: 1.3–1.5× faster convolutions on CPU here (oneDNN), same values
        # to float rounding (~1e-6)
        x = x.to(device).contiguous(memory_format=torch.channels_last)
        return model.prefix_forward(x).contiguous().cpu()

    with torch.no_grad():
        first = run(torch.arange(1), False)
        if max_bytes is not None:
            need = first.nelement() * first.element_size() * n * (2 if mirror else 1)
            if need > max_bytes:
                return None
        out = {False: [], True: []}
        for flip in (False, True) if mirror else (False,):
            for start in range(0, n, batch_size):
                out[flip].append(run(torch.arange(start, min(start + batch_size, n)), flip))
    return PrefixFeatures(torch.cat(out[False]), torch.cat(out[True]) if mirror else None)


# --------------------------------------------------------------------------------------------
# images or prefix features, alike

_INPUT_TYPES = (
    "a uint8 numpy array (N, H, W, C), a float torch tensor (N, C, H, W) or PrefixFeatures"
)


def n_samples(images: Any, name: str) -> int:
    """The number of images in ``images`` (uint8 array, float tensor or PrefixFeatures), checked.

    Raises
    ------
    ValueError
        Naming ``name`` and what is wrong (see :func:`~.images.check_image_batch`).
    """
    if isinstance(images, PrefixFeatures):
        return len(images)
    return check_image_batch(images, name, accepted=_INPUT_TYPES)


def rows(images: Any, idx: torch.Tensor) -> torch.Tensor:
    """The network input (or prefix features) of the rows ``idx``: a new tensor."""
    if isinstance(images, PrefixFeatures):
        return images.features[idx]
    if isinstance(images, np.ndarray):
        return images_to_tensor(images[idx.numpy()])
    return images[idx]


def forward(model: nn.Module, images: Any, x: torch.Tensor) -> torch.Tensor:
    """The model on a mini-batch ``x`` of ``images`` (the rest of it for prefix features)."""
    if isinstance(images, PrefixFeatures):
        return model.forward_from_prefix(x)
    return model(x)


def model_device(model: nn.Module) -> torch.device:
    """The device of the model's parameters (CPU for a model without any)."""
    p = next(model.parameters(), None)
    return p.device if p is not None else torch.device("cpu")
