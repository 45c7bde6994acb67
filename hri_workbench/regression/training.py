"""The training loop shared by the deep regression models of chapters 4–6.

Everything a chapter varies is a field of :class:`TrainConfig`, whose defaults are the thesis's
"common baselines" (§5.4): mini-batches of 128, learning rate 10⁻⁴, early stopping with a
patience of 5 epochs on the validation loss, Adam. The loop itself is one function, :func:`fit`,
that reads top to bottom (no callback framework): seed, build the optimiser, then for every
epoch shuffle, (optionally) mirror, take gradient steps on the — possibly weighted — L2 loss,
validate, and stop early; finally restore the weights of the best epoch.

- :func:`weighted_l2` — the L2 loss, weighted per sample (DeepGUM's rₙ, eq. 5.8) or per output
  component (landmark-wise rₙ, §5.3.1);
- :func:`images_to_tensor` — uint8 images ``(N, H, W, C)`` to the network's float input;
- :func:`fit` — the loop; returns a :class:`History`;
- :func:`predict`, :func:`evaluate_mse` — inference in mini-batches;
- :func:`prefix_features`, :class:`PrefixFeatures` — the outputs of a network's frozen blocks,
  computed once: when the blocks below ``finetune_from`` are frozen (CB¹–CB⁴ in the thesis's
  VGG-16 baseline, Table 6.1) they are in eval mode and never change, so every epoch would
  recompute the same activations. :func:`fit` computes them once (the mirrored images' too) and
  trains the rest of the network on them — the same updates, about five times faster on a CPU
  (``benchmarks/bench_regression.py``).
"""

from __future__ import annotations

import copy
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from ..profiles import seed_everything

__all__ = [
    "OPTIMIZERS",
    "PIXEL_MEAN",
    "PIXEL_STD",
    "History",
    "PrefixFeatures",
    "TrainConfig",
    "evaluate_mse",
    "fit",
    "images_to_tensor",
    "predict",
    "prefix_features",
    "standardized_mirror",
    "weighted_l2",
]

#: Optimiser names accepted by :class:`TrainConfig` (§6.3 compares the last four; §4.5's
#: VGG-FCL-FT baseline was trained with SGD).
OPTIMIZERS: tuple[str, ...] = ("adam", "adadelta", "sgd", "rmsprop", "adagrad")

#: Normalisation of :func:`images_to_tensor`: pixels are scaled to [0, 1], then standardised with
#: this mean and standard deviation in every channel, so that inputs lie in [-2, 2]. Fixed
#: constants (not dataset statistics) so that any uint8 mini-batch converts on its own; the thesis's
#: VGG-16 and ResNet-50 subtract ImageNet's channel means instead, which the backbones of the
#: workbench may redo on top of this.
PIXEL_MEAN = 0.5
PIXEL_STD = 0.25


@dataclass(frozen=True)
class TrainConfig:
    """Settings of :func:`fit`; the defaults are the thesis's common baselines.

    Frozen: derive variants with ``dataclasses.replace(config, lr=1e-3)``, which validates again.

    Attributes
    ----------
    optimizer : {"adam", "adadelta", "sgd", "rmsprop", "adagrad"}
        The optimiser (§6.3 compares AdaGrad, AdaDelta, Adam and RMSProp; Adam is the chapter-5
        and ResNet-50 choice). torch's defaults are used for every other hyper-parameter. Note that
        the thesis ran Keras (ref. [26]), whose AdaDelta uses a learning rate of 1.0: with AdaDelta
        set ``lr=1.0``, since 10⁻⁴ barely moves the weights.
    lr : float
        Learning rate, 10⁻⁴ (§5.4). §4.5's VGG-FCL-FT used SGD with 10⁻³.
    batch_size : int
        Mini-batch size, 128 (§5.4, and §6.3.2 for VGG-16; ResNet-50 used 64).
    max_epochs : int
        Upper bound on the number of epochs (§6.3.1 trains for 50).
    patience : int
        Early stopping: stop when the validation loss has not improved for this many
        consecutive epochs; 5 (§5.4). §6.5 uses 4.
    momentum : float
        Momentum of SGD (ignored by the other optimisers), 0.9.
    weight_decay : float
        L2 penalty passed to the optimiser, 0 (none in the thesis).
    lr_decay : float or None
        Step decay: multiply the learning rate by this factor in (0, 1] every ``lr_decay_every``
        epochs; ``None`` keeps it constant. §4.5's VGG-FCL-FT: 0.5 every 3 epochs.
    lr_decay_every : int
        Epochs between two decays (used only when ``lr_decay`` is set), 3 (§4.5).
    mirror : bool
        Augment the training set by horizontal mirroring (§5.4: "the data is augmented using
        mirroring"); each training sample of a mini-batch is flipped with probability 1/2.
        Requires ``mirror_targets`` in :func:`fit`. Off by default so that a dataset without a
        mirror rule is not flipped by accident.
    seed : int
        Seeds :func:`~hri_workbench.profiles.seed_everything`, the shuffling and the coin flips.
    progress : bool
        Show a progress bar over epochs.
    prefix_cache_mb : float
        Memory (MiB) that :func:`fit` may spend on the outputs of the model's frozen prefix
        (:func:`prefix_features`), computed once instead of every epoch; when they would take
        more, or with 0, the images go through the whole network at every step. Not a thesis
        setting: it changes the speed, not the updates.
    """

    optimizer: str = "adam"  # §5.4 (chapter 5's baselines), §6.3 for the alternatives
    lr: float = 1e-4  # §5.4
    batch_size: int = 128  # §5.4, §6.3.2
    max_epochs: int = 50  # §6.3.1
    patience: int = 5  # §5.4; §6.5 uses 4
    momentum: float = 0.9  # SGD only
    weight_decay: float = 0.0
    lr_decay: float | None = None  # §4.5's VGG-FCL-FT: 0.5 ...
    lr_decay_every: int = 3  # ... every 3 epochs
    mirror: bool = False  # §5.4 mirrors the training images
    seed: int = 0
    progress: bool = True
    prefix_cache_mb: float = 2048.0

    def __post_init__(self) -> None:
        if not isinstance(self.optimizer, str) or self.optimizer.lower() not in OPTIMIZERS:
            raise ValueError(
                f"optimizer must be one of {', '.join(OPTIMIZERS)}; got {self.optimizer!r}"
            )
        object.__setattr__(self, "optimizer", self.optimizer.lower())
        for name in ("batch_size", "max_epochs", "patience", "lr_decay_every"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
                raise ValueError(f"{name} must be a positive integer, got {value!r}")
        if not _is_real(self.lr) or not 0 < self.lr < math.inf:
            raise ValueError(f"lr must be a positive finite number, got {self.lr!r}")
        if not _is_real(self.momentum) or not 0 <= self.momentum < 1:
            raise ValueError(f"momentum must be in [0, 1), got {self.momentum!r}")
        if not _is_real(self.weight_decay) or not 0 <= self.weight_decay < math.inf:
            raise ValueError(
                f"weight_decay must be a non-negative finite number, got {self.weight_decay!r}"
            )
        if self.lr_decay is not None and (
            not _is_real(self.lr_decay) or not 0 < self.lr_decay <= 1
        ):
            raise ValueError(f"lr_decay must be None or a factor in (0, 1], got {self.lr_decay!r}")
        for name in ("mirror", "progress"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int | np.integer):
            raise ValueError(f"seed must be an integer, got {self.seed!r}")
        if not 0 <= self.seed < 2**32:
            raise ValueError(f"seed must be in [0, 2**32), got {self.seed}")
        if not _is_real(self.prefix_cache_mb) or not 0 <= self.prefix_cache_mb < math.inf:
            raise ValueError(
                "prefix_cache_mb must be a non-negative finite number, got "
                f"{self.prefix_cache_mb!r}"
            )

    def lr_at(self, epoch: int) -> float:
        """Learning rate of epoch ``epoch`` (1-based) under the step decay."""
        if self.lr_decay is None:
            return float(self.lr)
        return float(self.lr) * float(self.lr_decay) ** ((epoch - 1) // self.lr_decay_every)


def _is_real(x: Any) -> bool:
    return not isinstance(x, bool) and isinstance(x, int | float | np.integer | np.floating)


@dataclass
class History:
    """What :func:`fit` did, epoch by epoch.

    Attributes
    ----------
    epochs : list of dict
        One dict per epoch run, with keys ``epoch`` (1-based), ``train_loss`` (mean of the
        mini-batch training losses, weighted by batch size, while the weights were changing),
        ``val_loss`` (unweighted MSE on the whole validation set after the epoch, or the value
        of :func:`fit`'s ``val_loss`` callable; NaN without validation), ``lr``, ``seconds``
        (the whole epoch: hook, training and validation) and ``samples_per_second`` (training
        pass only).
    best_epoch : int or None
        Epoch whose weights the model holds after :func:`fit`: the one with the lowest
        validation loss, or the last epoch without validation.
    stopped_early : bool
        Whether the patience ran out before ``max_epochs`` epochs.
    total_seconds : float
        Wall-clock time of the whole call.
    prefix_cached : bool
        Whether the training ran on the frozen prefix's outputs (:func:`prefix_features`).
    """

    epochs: list[dict[str, float]] = field(default_factory=list)
    best_epoch: int | None = None
    stopped_early: bool = False
    total_seconds: float = 0.0
    prefix_cached: bool = False

    @property
    def best_val_loss(self) -> float:
        """Validation loss of :attr:`best_epoch` (NaN without validation)."""
        if self.best_epoch is None:
            return math.nan
        return float(self.epochs[self.best_epoch - 1]["val_loss"])

    def to_frame(self):
        """The epochs as a pandas DataFrame indexed by epoch."""
        import pandas as pd

        columns = ["epoch", "train_loss", "val_loss", "lr", "seconds", "samples_per_second"]
        return pd.DataFrame(self.epochs, columns=columns).set_index("epoch")

    def plot(self, ax=None):
        """Draw the training and validation loss curves; returns the matplotlib Axes."""
        if ax is None:
            import matplotlib.pyplot as plt

            _, ax = plt.subplots(figsize=(5, 3.5))
        frame = self.to_frame()
        ax.plot(frame.index, frame["train_loss"], marker="o", label="train")
        if frame["val_loss"].notna().any():
            ax.plot(frame.index, frame["val_loss"], marker="o", label="validation")
        if self.best_epoch is not None:
            ax.axvline(self.best_epoch, color="grey", linestyle="--", label="kept weights")
        ax.set_xlabel("epoch")
        ax.set_ylabel("loss")
        ax.legend()
        return ax


def _check_images(images: Any, name: str) -> int:
    """Validate images without converting them; return their number."""
    if isinstance(images, PrefixFeatures):
        return len(images)
    if isinstance(images, np.ndarray):
        if images.dtype != np.uint8 or images.ndim != 4:
            raise ValueError(
                f"{name} as a numpy array must be uint8 of shape (N, H, W, C), got dtype "
                f"{images.dtype} and shape {images.shape}"
            )
        return images.shape[0]
    if isinstance(images, torch.Tensor):
        if not images.is_floating_point() or images.ndim != 4:
            raise ValueError(
                f"{name} as a torch tensor must be float of shape (N, C, H, W), got dtype "
                f"{images.dtype} and shape {tuple(images.shape)}"
            )
        return images.shape[0]
    raise ValueError(
        f"{name} must be a uint8 numpy array (N, H, W, C), a float torch tensor (N, C, H, W) or "
        f"PrefixFeatures, got {type(images).__name__}"
    )


# --------------------------------------------------------------------------------------------
# the frozen prefix, computed once


@dataclass(frozen=True)
class PrefixFeatures:
    """A model's frozen-prefix outputs for a set of images: what its trainable part sees.

    Made by :func:`prefix_features`; accepted wherever images are (:func:`fit`,
    :func:`predict`, :func:`evaluate_mse`) for the model that made them, whose
    ``forward_from_prefix`` then runs the rest of the network.

    Attributes
    ----------
    features : torch.Tensor, shape (N, ...)
        float32 outputs of the frozen blocks for the images.
    mirrored : torch.Tensor or None
        The same for the horizontally flipped images (for :func:`fit`'s mirroring), or None.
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
    """Whether ``model`` exposes a non-empty frozen prefix (``prefix_forward`` and
    ``forward_from_prefix``, as :class:`~.backbones.RegressionNet` and
    :class:`~.deep_ir.DeepIRNet` do)."""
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
    mirror : bool
        Also compute the outputs for the horizontally flipped images (``PrefixFeatures.mirrored``).
    max_bytes : float, optional
        Return None instead when the result would take more memory than this.

    Returns
    -------
    PrefixFeatures or None
        None when the model has no frozen prefix or the budget is exceeded.
    """
    n = _check_images(images, "images")
    if isinstance(images, PrefixFeatures):
        return images
    if not has_frozen_prefix(model) or n == 0:
        return None
    device = _device(model)

    def run(idx: torch.Tensor, flip: bool) -> torch.Tensor:
        x = _batch(images, idx)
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


def check_uint8_images(X: Any, name: str = "images", *, square: bool = False) -> np.ndarray:
    """``X`` as a non-empty uint8 numpy array of images (N, H, W, C), square when asked.

    The input check of the estimators that take images (DeepRegressor, DeepInverseRegressor, the
    baselines' transformers); raises ValueError naming ``name``, its dtype and shape.
    """
    if isinstance(X, torch.Tensor):
        raise ValueError(f"{name} must be a uint8 numpy array (N, H, W, C), got a torch tensor")
    X = np.asarray(X)
    layout = "(N, S, S, C)" if square else "(N, H, W, C)"
    if X.dtype != np.uint8 or X.ndim != 4 or (square and X.shape[1] != X.shape[2]):
        raise ValueError(
            f"{name} must be uint8 images of shape {layout}, got dtype {X.dtype} and shape "
            f"{X.shape}"
        )
    if X.shape[0] == 0:
        raise ValueError(f"{name} holds no images (shape {X.shape})")
    return X


def images_to_tensor(images: np.ndarray | torch.Tensor) -> torch.Tensor:
    """The network input of a batch of images.

    Parameters
    ----------
    images : numpy.ndarray of uint8, shape (N, H, W, C), or torch.Tensor of float, (N, C, H, W)
        A uint8 array is moved to channels-first, scaled to [0, 1] and standardised as
        ``(x - PIXEL_MEAN) / PIXEL_STD`` (0.5 and 0.25 in every channel, so values lie in
        [-2, 2]). A float tensor is taken to be prepared already and is returned as is.

    Returns
    -------
    torch.Tensor
        float32 (N, C, H, W) for uint8 input; the very same tensor for tensor input.

    Raises
    ------
    ValueError
        For anything else (float numpy arrays, wrong number of axes, integer tensors), naming the
        dtype and shape.
    """
    _check_images(images, "images")
    if isinstance(images, torch.Tensor):
        return images
    x = torch.from_numpy(np.ascontiguousarray(images)).permute(0, 3, 1, 2)
    x = x.to(torch.float32).div_(255.0)
    return x.sub_(PIXEL_MEAN).div_(PIXEL_STD).contiguous()


def weighted_l2(
    pred: torch.Tensor, target: torch.Tensor, weights: torch.Tensor | None = None
) -> torch.Tensor:
    """Mean over samples and components of ``w · (pred − target)²``.

    With per-sample weights this is DeepGUM's loss (eq. 5.8) divided by N·D — the rₙ multiply each
    sample's learning rate (§5.3.3); per-component weights give the landmark- or component-wise
    rₙ of §5.3.1 (or rₙ·Σ⁻¹, or GLLiM's per-component precisions).

    Parameters
    ----------
    pred, target : torch.Tensor, shape (N, D)
    weights : torch.Tensor, shape (N,) or (N, D), optional
        ``None`` is the plain mean squared error, computed by ``F.mse_loss`` itself; unit weights
        give the same value exactly (same elementwise squares, same reduction). Shape (N,)
        broadcasts over the D components.

    Returns
    -------
    torch.Tensor
        A scalar. The normalisation is N·D whatever the weights, so a zero weight removes a
        sample's influence without rescaling the others.

    Raises
    ------
    ValueError
        When the shapes do not fit, naming them.
    """
    if pred.ndim != 2 or pred.shape != target.shape:
        raise ValueError(
            f"pred and target must have the same shape (N, D); got pred {tuple(pred.shape)} "
            f"and target {tuple(target.shape)}"
        )
    if weights is None:
        return F.mse_loss(pred, target)
    n, d = pred.shape
    if weights.shape == (n,):
        weights = weights.unsqueeze(1)
    elif weights.shape != (n, d):
        raise ValueError(
            f"weights must have shape (N,) = ({n},) or (N, D) = ({n}, {d}); "
            f"got {tuple(weights.shape)}"
        )
    return (weights * (pred - target) ** 2).mean()


def _float_tensor(x: Any) -> torch.Tensor:
    """A float32 CPU tensor (no gradient) from a tensor or an array-like."""
    if isinstance(x, torch.Tensor):
        return x.detach().to("cpu", torch.float32)
    return torch.as_tensor(np.asarray(x, dtype=np.float32))


def _as_targets(targets: Any, n: int, name: str) -> torch.Tensor:
    t = (
        targets.detach()
        if isinstance(targets, torch.Tensor)
        else torch.as_tensor(np.asarray(targets))
    )
    if t.ndim != 2 or t.shape[0] != n:
        raise ValueError(
            f"{name} must have shape (N, D) with N = {n} images; got {tuple(t.shape)}"
            + (" (reshape a single target with .reshape(-1, 1))" if t.ndim == 1 else "")
        )
    t = t.to(torch.float32)
    if not torch.isfinite(t).all():
        raise ValueError(f"{name} holds NaN or infinite values")
    return t


def _as_pair(data: Any, name: str) -> tuple[Any, torch.Tensor]:
    if not isinstance(data, tuple | list) or len(data) != 2:
        raise ValueError(f"{name} must be an (images, targets) pair, got {type(data).__name__}")
    images, targets = data
    n = _check_images(images, f"{name} images")
    if n == 0:
        raise ValueError(f"{name} holds no samples")
    return images, _as_targets(targets, n, f"{name} targets")


def standardized_mirror(mirror_targets: Callable, mean, scale) -> Callable:
    """``mirror_targets`` for standardised targets z = (t − mean) / scale: the dataset's rule
    acts on targets in their own units, so z is mapped back, mirrored and standardised again."""
    m = torch.as_tensor(np.asarray(mean), dtype=torch.float32)
    s = torch.as_tensor(np.asarray(scale), dtype=torch.float32)

    def mirror(z):
        raw = torch.as_tensor(mirror_targets(z * s + m), dtype=torch.float32)
        return (raw - m) / s

    return mirror


def _batch(images: Any, idx: torch.Tensor) -> torch.Tensor:
    if isinstance(images, PrefixFeatures):
        return images.features[idx]
    if isinstance(images, np.ndarray):
        return images_to_tensor(images[idx.numpy()])
    return images[idx]


def _forward(model: nn.Module, images: Any, x: torch.Tensor) -> torch.Tensor:
    """The model on a mini-batch ``x`` of ``images`` (the rest of it for prefix features)."""
    if isinstance(images, PrefixFeatures):
        return model.forward_from_prefix(x)
    return model(x)


def _build_optimizer(params: list[nn.Parameter], config: TrainConfig) -> torch.optim.Optimizer:
    kw = {"lr": config.lr, "weight_decay": config.weight_decay}
    if config.optimizer == "adam":
        return torch.optim.Adam(params, **kw)
    if config.optimizer == "adadelta":
        return torch.optim.Adadelta(params, **kw)
    if config.optimizer == "sgd":
        return torch.optim.SGD(params, momentum=config.momentum, **kw)
    if config.optimizer == "rmsprop":
        return torch.optim.RMSprop(params, **kw)
    if config.optimizer == "adagrad":
        return torch.optim.Adagrad(params, **kw)
    raise ValueError(f"optimizer must be one of {', '.join(OPTIMIZERS)}; got {config.optimizer!r}")


def _device(model: nn.Module) -> torch.device:
    p = next(model.parameters(), None)
    return p.device if p is not None else torch.device("cpu")


def evaluate_mse(model: nn.Module, data: tuple[Any, Any], batch_size: int = 256) -> float:
    """Unweighted mean squared error of ``model`` on an ``(images, targets)`` pair.

    This is :func:`fit`'s validation loss: eval mode, no gradients, mini-batches of
    ``batch_size``, squared errors summed in float64 and divided by N·D. The model's training mode
    is restored afterwards.
    """
    images, targets = _as_pair(data, "data")
    n, d = targets.shape
    device = _device(model)
    was_training = model.training
    model.eval()
    total = 0.0
    with torch.no_grad():
        for start in range(0, n, batch_size):
            idx = torch.arange(start, min(start + batch_size, n))
            pred = _forward(model, images, _batch(images, idx).to(device))
            if pred.shape != (len(idx), d):
                raise ValueError(
                    f"model output has shape {tuple(pred.shape)} but targets have shape "
                    f"({len(idx)}, {d}) for this batch"
                )
            total += float(((pred - targets[idx].to(device)) ** 2).sum(dtype=torch.float64))
    model.train(was_training)
    return total / (n * d)


def predict(
    model: nn.Module, images: np.ndarray | torch.Tensor, batch_size: int = 256
) -> np.ndarray:
    """The model's outputs for ``images`` (as accepted by :func:`images_to_tensor`).

    Eval mode, no gradients, mini-batches of ``batch_size``; the model's training mode is
    restored afterwards.

    Returns
    -------
    numpy.ndarray, shape (N, D)
        In the model's float dtype (float32).
    """
    n = _check_images(images, "images")
    if isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1:
        raise ValueError(f"batch_size must be a positive integer, got {batch_size!r}")
    device = _device(model)
    was_training = model.training
    model.eval()
    out = []
    with torch.no_grad():
        for start in range(0, n, batch_size):
            idx = torch.arange(start, min(start + batch_size, n))
            out.append(_forward(model, images, _batch(images, idx).to(device)).cpu())
    model.train(was_training)
    if not out:
        raise ValueError("images holds no samples")
    pred = torch.cat(out)
    return pred.reshape(n, -1).numpy() if pred.ndim == 1 else pred.numpy()


LossFn = Callable[[torch.Tensor, torch.Tensor, torch.Tensor | None], torch.Tensor]


def fit(
    model: nn.Module,
    train: tuple[Any, Any],
    val: tuple[Any, Any] | None = None,
    config: TrainConfig = TrainConfig(),  # frozen, so sharing the default is safe
    *,
    loss: LossFn | None = None,
    sample_weights: Any = None,
    mirror_targets: Callable[[torch.Tensor], Any] | None = None,
    mirror_weights: Callable[[torch.Tensor], Any] | None = None,
    on_epoch_start: Callable[[int, nn.Module], None] | None = None,
    val_loss: Callable[[nn.Module], float] | None = None,
) -> History:
    """Train ``model`` by mini-batch gradient descent with early stopping (§5.4, §6.3, §6.5).

    Parameters
    ----------
    model : torch.nn.Module
        Maps a float batch (B, C, H, W) to (B, D). Only parameters with ``requires_grad`` are
        optimised, so frozen blocks stay frozen (their BatchNorm running statistics, which are
        buffers, still update in train mode).
    train, val : (images, targets)
        Images as accepted by :func:`images_to_tensor` — uint8 arrays stay uint8 and are
        converted one mini-batch at a time — or :class:`PrefixFeatures` of this model, and
        targets (N, D) floats. When the model has frozen blocks, their outputs are computed once
        (:func:`prefix_features`, within ``config.prefix_cache_mb``). Without ``val`` the model
        trains for ``config.max_epochs`` and keeps its last weights.
    config : TrainConfig
    loss : callable, optional
        ``loss(pred, target, weights) -> scalar tensor``, ``weights`` being the mini-batch's rows
        of ``sample_weights`` (or ``None``); default :func:`weighted_l2`.
    sample_weights : array-like, shape (N,) or (N, D), optional
        Non-negative weights aligned with the training samples (DeepGUM's rₙ); they follow their
        samples through shuffling and mirroring.
    mirror_targets : callable, optional
        Required when ``config.mirror``: receives the float32 targets (k, D) of the rows flipped in
        a mini-batch and returns their mirrored targets (tensor or array of the same shape). It is
        the dataset's rule (head pose: yaw and roll change sign; landmarks: x → W − x and left and
        right swap), supplied by the data module.
    mirror_weights : callable, optional
        For per-component ``sample_weights`` (N, D) whose components mirroring permutes (the
        left/right landmark swap): receives the weights (k, D) of the flipped rows and returns
        them permuted alike. Without it, flipped rows keep their weights as they are, which is
        right for per-sample weights and for rules that only change signs.
    on_epoch_start : callable, optional
        ``on_epoch_start(epoch, model)`` with the 1-based epoch, called before each epoch and
        before the model is put in train mode (chapter 5's biweight baseline recomputes its MAD
        scale on the whole training set there).
    val_loss : callable, optional
        ``val_loss(model) -> float``, the validation criterion of early stopping instead of the
        MSE on ``val`` (chapter 5: DeepGUM's r-weighted loss (5.8) on the validation set, the
        biweight baseline's own loss); called after each epoch with the model in eval mode.
        ``val`` may then be None.

    Returns
    -------
    History
        The model holds the weights of ``history.best_epoch`` and is left in eval mode.

    Raises
    ------
    ValueError
        On malformed data, weights, loss or a missing ``mirror_targets``.
    FloatingPointError
        When a mini-batch loss becomes NaN or infinite (lower the learning rate).

    Notes
    -----
    Deterministic on a given machine: :func:`~hri_workbench.profiles.seed_everything` is called
    with ``config.seed`` (weight initialisation happened before, so seed before building the
    model too), and a ``torch.Generator`` seeded from it draws the shuffling and the mirroring
    coin flips. The validation loss is the unweighted MSE of :func:`evaluate_mse`, whatever the
    training loss.
    """
    from tqdm.auto import tqdm

    t_start = time.perf_counter()
    if not isinstance(config, TrainConfig):
        raise ValueError(f"config must be a TrainConfig, got {type(config).__name__}")
    images, targets = _as_pair(train, "train")
    n, d = targets.shape
    if val is not None:
        val = _as_pair(val, "val")
    if isinstance(images, PrefixFeatures) and config.mirror and images.mirrored is None:
        raise ValueError(
            "config.mirror is True but the training PrefixFeatures hold no mirrored features: "
            "make them with prefix_features(..., mirror=True)"
        )
    if config.mirror and mirror_targets is None:
        raise ValueError(
            "config.mirror is True but mirror_targets is None: mirroring needs the dataset's rule "
            "for the targets of a flipped image (see the data module)"
        )
    weights = None
    if sample_weights is not None:
        weights = _float_tensor(sample_weights)
        if weights.shape not in {(n,), (n, d)}:
            raise ValueError(
                f"sample_weights must have shape (N,) = ({n},) or (N, D) = ({n}, {d}); "
                f"got {tuple(weights.shape)}"
            )
        if not torch.isfinite(weights).all() or (weights < 0).any():
            raise ValueError("sample_weights must be finite and non-negative")
    loss_fn = weighted_l2 if loss is None else loss
    params = [p for p in model.parameters() if p.requires_grad]
    if not params:
        raise ValueError("model has no parameter with requires_grad=True: nothing to train")

    # the frozen blocks' outputs, once (same updates, fewer FLOPs); within the memory budget
    budget = config.prefix_cache_mb * 2**20
    if budget > 0 and not isinstance(images, PrefixFeatures):
        cached = prefix_features(model, images, mirror=config.mirror, max_bytes=budget)
        if cached is not None:
            images = cached
            budget -= cached.nbytes
            if val is not None and not isinstance(val[0], PrefixFeatures):
                val_cached = prefix_features(model, val[0], max_bytes=budget)
                val = val if val_cached is None else (val_cached, val[1])

    seed_everything(int(config.seed))
    gen = torch.Generator().manual_seed(int(config.seed))
    device = _device(model)
    optimizer = _build_optimizer(params, config)

    history = History(prefix_cached=isinstance(images, PrefixFeatures))
    validating = val is not None or val_loss is not None
    best_loss, best_state, bad_epochs = math.inf, None, 0
    bar = tqdm(range(1, config.max_epochs + 1), desc="epochs", disable=not config.progress)
    for epoch in bar:
        t_epoch = time.perf_counter()
        lr = config.lr_at(epoch)
        for group in optimizer.param_groups:
            group["lr"] = lr
        if on_epoch_start is not None:
            on_epoch_start(epoch, model)

        # --- one pass over the shuffled training set
        t_train = time.perf_counter()
        model.train()
        order = torch.randperm(n, generator=gen)
        loss_sum = 0.0
        # a last mini-batch of one sample would break BatchNorm: it joins the one before
        starts = list(range(0, n, config.batch_size))
        if len(starts) > 1 and n - starts[-1] == 1:
            starts.pop()
        for k, start in enumerate(starts):
            stop = n if k == len(starts) - 1 else start + config.batch_size
            idx = order[start:stop]
            x, y = _batch(images, idx), targets[idx]  # copies: safe to modify in place
            w = None if weights is None else weights[idx]
            if config.mirror:  # §5.4: flip each sample with probability 1/2
                flip = torch.rand(len(idx), generator=gen) < 0.5
                if flip.any():
                    if isinstance(images, PrefixFeatures):
                        x[flip] = images.mirrored[idx[flip]]
                    else:
                        x[flip] = x[flip].flip(-1)
                    mirrored = _float_tensor(mirror_targets(y[flip].clone()))
                    if mirrored.shape != (int(flip.sum()), d):
                        raise ValueError(
                            f"mirror_targets must return shape {(int(flip.sum()), d)}, got "
                            f"{tuple(mirrored.shape)}"
                        )
                    y[flip] = mirrored
                    if w is not None and w.ndim == 2 and mirror_weights is not None:
                        w[flip] = _float_tensor(mirror_weights(w[flip].clone()))
            x, y = x.to(device), y.to(device)
            w = None if w is None else w.to(device)

            batch_loss = loss_fn(_forward(model, images, x), y, w)
            if not isinstance(batch_loss, torch.Tensor) or batch_loss.ndim != 0:
                raise ValueError(
                    f"loss must return a scalar tensor, got {type(batch_loss).__name__}"
                    + (
                        f" of shape {tuple(batch_loss.shape)}"
                        if torch.is_tensor(batch_loss)
                        else ""
                    )
                )
            value = float(batch_loss.detach())
            if not math.isfinite(value):  # stop before the step spoils the weights
                raise FloatingPointError(
                    f"training loss became {value} at epoch {epoch}, samples {start}–"
                    f"{start + len(idx) - 1} of the shuffled set; lower the learning rate "
                    f"(lr = {lr:g})"
                )
            optimizer.zero_grad(set_to_none=True)
            batch_loss.backward()
            optimizer.step()
            loss_sum += value * len(idx)
        train_seconds = time.perf_counter() - t_train
        train_loss = loss_sum / n

        # --- validation and early stopping (§5.4: patience 5; §6.5: 4)
        epoch_val = math.nan
        if validating:
            if val_loss is not None:
                model.eval()
                with torch.no_grad():
                    epoch_val = float(val_loss(model))
            else:
                epoch_val = evaluate_mse(model, val, batch_size=config.batch_size)
            if epoch_val < best_loss:
                best_loss, bad_epochs = epoch_val, 0
                best_state = copy.deepcopy(model.state_dict())
                history.best_epoch = epoch
            else:
                bad_epochs += 1
        history.epochs.append(
            {
                "epoch": epoch,
                "train_loss": train_loss,
                "val_loss": epoch_val,
                "lr": lr,
                "seconds": time.perf_counter() - t_epoch,
                "samples_per_second": n / train_seconds if train_seconds > 0 else math.inf,
            }
        )
        bar.set_postfix(train=f"{train_loss:.4g}", val=f"{epoch_val:.4g}")
        if validating and bad_epochs >= config.patience:
            history.stopped_early = epoch < config.max_epochs
            break
    bar.close()

    if best_state is not None:
        model.load_state_dict(best_state)
    else:  # no validation (or never a finite validation loss): keep the last weights
        history.best_epoch = len(history.epochs)
    model.eval()
    history.total_seconds = time.perf_counter() - t_start
    return history
