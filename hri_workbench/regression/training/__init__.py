"""The training loop shared by the deep regression models of chapters 4–6.

Everything a chapter varies is a field of :class:`TrainConfig`, whose defaults are the thesis's
"common baselines" (§5.4): mini-batches of 128, learning rate 10⁻⁴, early stopping with a
patience of 5 epochs on the validation loss, Adam. The loop itself is one function, :func:`fit`,
that reads top to bottom (no callback framework): seed, build the optimiser, then for every
epoch shuffle, (optionally) mirror, take gradient steps on the — possibly weighted — L2 loss,
validate, and stop early; finally restore the weights of the best epoch.

Its parts, one module each (every name is importable from this package too):

- :mod:`.config` — :class:`TrainConfig`, :data:`OPTIMIZERS` and the torch optimiser they name;
- :mod:`.loop` — :func:`fit`, the loop, returning a :class:`History`; :func:`predict` and
  :func:`evaluate_mse`, inference in mini-batches;
- :mod:`.history` — :class:`History` and the patience rule of early stopping;
- :mod:`.loss` — :func:`weighted_l2`, the L2 loss weighted per sample (DeepGUM's rₙ, eq. 5.8)
  or per output component (landmark-wise rₙ, §5.3.1);
- :mod:`.mirroring` — §5.4's augmentation by horizontal mirroring, :func:`standardized_mirror`;
- :mod:`.images` — :func:`images_to_tensor`, uint8 images ``(N, H, W, C)`` to the network's
  float input, and the checks of image arrays (:func:`check_uint8_images`);
- :mod:`.prefix` — :func:`prefix_features`, :class:`PrefixFeatures`: the outputs of a
  network's frozen blocks, computed once. When the blocks below ``finetune_from`` are frozen
  (CB¹–CB⁴ in the thesis's VGG-16 baseline, Table 6.1) they are in eval mode and never change,
  so every epoch would recompute the same activations. :func:`fit` computes them once (the
  mirrored images' too) and trains the rest of the network on them — the same updates, about
  five times faster on a CPU (``benchmarks/bench_regression.py``).
"""

from __future__ import annotations

from .config import OPTIMIZERS, TrainConfig, build_optimizer
from .history import EarlyStopping, History
from .images import PIXEL_MEAN, PIXEL_STD, check_uint8_images, images_to_tensor
from .loop import evaluate_mse, fit, predict
from .loss import LossFn, weighted_l2
from .mirroring import standardized_mirror
from .prefix import PrefixFeatures, has_frozen_prefix, prefix_features

__all__ = [
    "OPTIMIZERS",
    "PIXEL_MEAN",
    "PIXEL_STD",
    "EarlyStopping",
    "History",
    "LossFn",
    "PrefixFeatures",
    "TrainConfig",
    "build_optimizer",
    "check_uint8_images",
    "evaluate_mse",
    "fit",
    "has_frozen_prefix",
    "images_to_tensor",
    "predict",
    "prefix_features",
    "standardized_mirror",
    "weighted_l2",
]
