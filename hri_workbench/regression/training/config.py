"""The settings of the training loop, :class:`TrainConfig`, and the optimiser they name."""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import nn

from ...validation import check_choice, check_int, check_real

__all__ = ["OPTIMIZERS", "TrainConfig", "build_optimizer"]

#: Optimiser names accepted by :class:`TrainConfig` (§6.3 compares the last four; §4.5's
#: VGG-FCL-FT baseline was trained with SGD).
OPTIMIZERS: tuple[str, ...] = ("adam", "adadelta", "sgd", "rmsprop", "adagrad")

_OPTIMIZER_CLASSES: dict[str, type[torch.optim.Optimizer]] = {
    "adam": torch.optim.Adam,
    "adadelta": torch.optim.Adadelta,
    "sgd": torch.optim.SGD,
    "rmsprop": torch.optim.RMSprop,
    "adagrad": torch.optim.Adagrad,
}


@dataclass(frozen=True)
class TrainConfig:
    """Settings of :func:`~.loop.fit`; the defaults are the thesis's common baselines.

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
    nesterov : bool
        Nesterov momentum for SGD, off by default. The M-network step of the authors' code
        (Stephlat/DMLIR, ``deepMLIR.py``: ``SGD(lr=0.1, momentum=0.9, nesterov=True)``) uses it.
        Only with ``optimizer="sgd"`` and a positive ``momentum``.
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
        Requires ``mirror_targets`` in :func:`~.loop.fit`. Off by default so that a dataset
        without a mirror rule is not flipped by accident.
    seed : int
        Seeds :func:`~hri_workbench.profiles.seed_everything`, the shuffling and the coin flips;
        in [0, 2³²).
    progress : bool
        Show a progress bar over epochs.
    prefix_cache_mb : float
        Memory (MiB) that :func:`~.loop.fit` may spend on the outputs of the model's frozen
        prefix (:func:`~.prefix.prefix_features`), computed once instead of every epoch; when
        they would take more, or with 0, the images go through the whole network at every step.
        Not a thesis setting: it changes the speed, not the updates.
    """

    optimizer: str = "adam"  # §5.4 (chapter 5's baselines), §6.3 for the alternatives
    lr: float = 1e-4  # §5.4
    batch_size: int = 128  # §5.4, §6.3.2
    max_epochs: int = 50  # §6.3.1
    patience: int = 5  # §5.4; §6.5 uses 4
    momentum: float = 0.9  # SGD only
    nesterov: bool = False  # SGD only; DMLIR's M-network step uses it
    weight_decay: float = 0.0
    lr_decay: float | None = None  # §4.5's VGG-FCL-FT: 0.5 ...
    lr_decay_every: int = 3  # ... every 3 epochs
    mirror: bool = False  # §5.4 mirrors the training images
    seed: int = 0
    progress: bool = True
    prefix_cache_mb: float = 2048.0

    def __post_init__(self) -> None:
        name = self.optimizer.lower() if isinstance(self.optimizer, str) else self.optimizer
        object.__setattr__(self, "optimizer", check_choice(name, "optimizer", OPTIMIZERS))
        for field in ("batch_size", "max_epochs", "patience", "lr_decay_every"):
            check_int(getattr(self, field), field, low=1)
        check_real(self.lr, "lr", low=0, low_open=True)
        check_real(self.momentum, "momentum", low=0, high=1, high_open=True)
        check_real(self.weight_decay, "weight_decay", low=0)
        if self.lr_decay is not None:
            check_real(self.lr_decay, "lr_decay", low=0, high=1, low_open=True)
        for field in ("mirror", "progress", "nesterov"):
            if not isinstance(getattr(self, field), bool):
                raise ValueError(f"{field} must be True or False, got {getattr(self, field)!r}")
        if self.nesterov and (self.optimizer != "sgd" or self.momentum == 0):
            raise ValueError(
                f"nesterov=True needs optimizer='sgd' and a positive momentum, got "
                f"optimizer={self.optimizer!r}, momentum={self.momentum}"
            )
        check_int(self.seed, "seed", low=0, high=2**32 - 1)
        check_real(self.prefix_cache_mb, "prefix_cache_mb", low=0)

    def lr_at(self, epoch: int) -> float:
        """Learning rate of epoch ``epoch`` (1-based) under the step decay."""
        if self.lr_decay is None:
            return float(self.lr)
        return float(self.lr) * float(self.lr_decay) ** ((epoch - 1) // self.lr_decay_every)


def build_optimizer(params: list[nn.Parameter], config: TrainConfig) -> torch.optim.Optimizer:
    """The torch optimiser that ``config.optimizer`` names, on ``params``, with torch's defaults.

    ``lr`` and ``weight_decay`` come from ``config``, and ``momentum`` for SGD. Adam and SGD use
    torch's fused kernel (``fused=True``: one kernel over all the parameters, the same update
    rule as torch's default per-tensor loop up to float rounding) when every parameter is a
    floating-point tensor on the CPU or a CUDA device: on this project's networks Adam's step is
    then about 5× faster on a CPU, about a quarter of a chapter-5 training step less
    (``benchmarks/bench_regression.py``).
    """
    params = list(params)
    kw = {"lr": config.lr, "weight_decay": config.weight_decay}
    if config.optimizer == "sgd":
        kw["momentum"] = config.momentum
        kw["nesterov"] = config.nesterov
    if config.optimizer in _FUSED and _fusable(params):
        kw["fused"] = True
    return _OPTIMIZER_CLASSES[config.optimizer](params, **kw)


#: The optimisers built with torch's fused kernel where the parameters allow it.
_FUSED = ("adam", "sgd")


def _fusable(params) -> bool:
    """Whether torch's fused optimiser kernels take ``params`` (floating point, CPU or CUDA)."""
    return bool(params) and all(
        t.is_floating_point() and t.device.type in ("cpu", "cuda") for t in params
    )
