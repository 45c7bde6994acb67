"""The regression network of chapter 6, :class:`RegressionNet`: a trunk, BN and REG (§6.2.1).

:func:`build_backbone` makes it from a :class:`~.config.BackboneConfig`; its blocks carry the
thesis's names (``cb1`` … ``cb5``, ``pool``, ``fc1``, ``fc2``, ``bn``, ``reg``), the blocks
below ``finetune_from`` are frozen, and :func:`describe` tabulates them.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Iterator

import pandas as pd
import torch
from torch import nn

from .config import BLOCK_ORDER, BackboneConfig
from .resnet import resnet50_convolutions
from .vgg import vgg16_convolutions, vgg16_fully_connected

__all__ = ["RegressionNet", "build_backbone", "describe"]


def _pool(kind: str) -> nn.Module:
    """The pooling layer PL: Fl (``flatten``), GAP or GMP followed by a flatten."""
    if kind == "flatten":
        return nn.Flatten()
    layer = nn.AdaptiveAvgPool2d(1) if kind == "gap" else nn.AdaptiveMaxPool2d(1)
    return nn.Sequential(layer, nn.Flatten())


class RegressionNet(nn.Module):
    """A VGG-16 or ResNet-50 regression network with the block names of §6.2.1.

    Build it with :func:`build_backbone`. Submodules: ``cb1`` … ``cb5``, ``pool``, then for
    VGG-16 ``fc1`` and ``fc2`` as far as ``regress_from`` reaches, then ``bn`` (BatchNorm1d or
    Identity) and ``reg`` (Linear to ``output_dim``).

    Attributes
    ----------
    config : BackboneConfig
        The resolved configuration (no ``None`` left).
    feature_dim : int
        Size of the representation that enters ``bn``, the output of ρ(·).
    """

    def __init__(self, config: BackboneConfig) -> None:
        super().__init__()
        cfg = config.resolved()
        self.config = cfg
        vgg = cfg.arch == "vgg16"
        # created in forward order, which is also the order of the random initialisation
        convolutions, channels = (vgg16_convolutions if vgg else resnet50_convolutions)(cfg)
        for name, block in convolutions.items():
            self.add_module(name, block)
        self.pool = _pool(cfg.pooling)
        side = cfg.input_size // 32
        dim = channels * side * side if cfg.pooling == "flatten" else channels
        if vgg:
            fully_connected, dim = vgg16_fully_connected(cfg, dim)
            for name, layer in fully_connected.items():
                self.add_module(name, layer)
        self.feature_dim = dim
        self.bn = nn.BatchNorm1d(dim) if cfg.batch_norm == "BN" else nn.Identity()
        self.reg = nn.Linear(dim, cfg.output_dim)
        self._init_weights()

        # Blocks below finetune_from, in forward order; pool/bn/reg are always trained.
        upto = BLOCK_ORDER.index(cfg.finetune_from.lower())
        self._frozen = tuple(
            name
            for name in self.blocks()
            if BLOCK_ORDER.index(name) < upto and name not in ("pool", "bn", "reg")
        )
        for name in self._frozen:
            getattr(self, name).requires_grad_(False)
        self.train()

    def _init_weights(self) -> None:
        """Kaiming-normal convolutions (fan-out, as torchvision), BN γ=1 β=0.

        FC¹ and FC² (followed by a ReLU) get Kaiming-normal (fan-in) weights, so that the
        activations keep their scale at every width when training from scratch; REG gets
        N(0, 0.01²) weights and zero bias, so a fresh network predicts ≈ 0, the mean of
        standardised targets.
        """
        for module in self.modules():
            if isinstance(module, nn.Conv2d):
                nn.init.kaiming_normal_(module.weight, mode="fan_out", nonlinearity="relu")
                if module.bias is not None:
                    nn.init.zeros_(module.bias)
            elif isinstance(module, nn.BatchNorm1d | nn.BatchNorm2d):
                nn.init.ones_(module.weight)
                nn.init.zeros_(module.bias)
            elif isinstance(module, nn.Linear):
                if module is self.reg:
                    nn.init.normal_(module.weight, 0.0, 0.01)
                else:
                    nn.init.kaiming_normal_(module.weight, mode="fan_in", nonlinearity="relu")
                nn.init.zeros_(module.bias)

    # -- structure ---------------------------------------------------------------------------

    def blocks(self) -> OrderedDict[str, nn.Module]:
        """The blocks in forward order: cb1 … cb5, pool, fc1, fc2 (as built), bn, reg."""
        return OrderedDict(
            (name, getattr(self, name)) for name in BLOCK_ORDER if hasattr(self, name)
        )

    def frozen_blocks(self) -> list[str]:
        """Names of the blocks below ``finetune_from``: not trained, and always in eval mode."""
        return list(self._frozen)

    def trainable_parameters(self) -> list[nn.Parameter]:
        """The parameters to give to the optimiser (those with ``requires_grad``)."""
        return [p for p in self.parameters() if p.requires_grad]

    def train(self, mode: bool = True) -> RegressionNet:
        """Set train/eval mode; frozen blocks stay in eval mode (BN statistics, no dropout)."""
        super().train(mode)
        for name in self._frozen:
            getattr(self, name).train(False)
        return self

    # -- forward -----------------------------------------------------------------------------

    def _check_input(self, x: torch.Tensor) -> None:
        cfg = self.config
        expected = (cfg.in_channels, cfg.input_size, cfg.input_size)
        if not isinstance(x, torch.Tensor):
            raise TypeError(f"input must be a torch.Tensor, got {type(x).__name__}")
        if x.ndim != 4 or tuple(x.shape[1:]) != expected:
            raise ValueError(
                f"expected input of shape (N, {', '.join(map(str, expected))}), "
                f"got {tuple(x.shape)}"
            )
        if not x.is_floating_point():
            raise TypeError(f"input must be a floating-point tensor, got dtype {x.dtype}")

    def _trunk(self) -> Iterator[nn.Module]:
        for name, block in self.blocks().items():
            if name in ("bn", "reg"):
                return
            yield block

    def features(self, x: torch.Tensor) -> torch.Tensor:
        """The output of ρ(·), the representation that enters ``bn``: (N, feature_dim)."""
        self._check_input(x)
        for block in self._trunk():
            x = block(x)
        return x

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Regression output, (N, output_dim)."""
        return self.reg(self.bn(self.features(x)))

    # -- the frozen prefix (computed once by training.prefix_features) ----------------------

    @property
    def has_frozen_prefix(self) -> bool:
        """Whether some blocks are frozen (``finetune_from`` above CB¹)."""
        return bool(self._frozen)

    def prefix_forward(self, x: torch.Tensor) -> torch.Tensor:
        """The output of the frozen blocks (always in eval mode) for an input batch."""
        self._check_input(x)
        for name in self._frozen:
            x = getattr(self, name)(x)
        return x

    def features_from_prefix(self, h: torch.Tensor) -> torch.Tensor:
        """:meth:`features` from the frozen blocks' output ``h``.

        ``features(x) == features_from_prefix(prefix_forward(x))``.
        """
        for name, block in self.blocks().items():
            if name in ("bn", "reg"):
                break
            if name not in self._frozen:
                h = block(h)
        return h

    def forward_from_prefix(self, h: torch.Tensor) -> torch.Tensor:
        """:meth:`forward` from the frozen blocks' output ``h``."""
        return self.reg(self.bn(self.features_from_prefix(h)))

    def extra_repr(self) -> str:
        """The arch, width, input size, feature size and frozen blocks, for ``repr``."""
        cfg = self.config
        return (
            f"arch={cfg.arch!r}, width={cfg.width}, input_size={cfg.input_size}, "
            f"feature_dim={self.feature_dim}, frozen={list(self._frozen)}"
        )


def build_backbone(config: BackboneConfig) -> RegressionNet:
    """The network that ``config`` describes, freshly initialised, in train mode.

    Build it under ``with torch.device("meta"):`` to count parameters of a full-size network
    without allocating memory.
    """
    if not isinstance(config, BackboneConfig):
        raise TypeError(f"config must be a BackboneConfig, got {type(config).__name__}")
    return RegressionNet(config)


def describe(net: RegressionNet) -> pd.DataFrame:
    """One row per block: ``name``, ``output_shape``, ``parameters``, ``trainable``.

    ``output_shape`` is the shape of the block's output for one input image (batch dimension
    left out), computed by a forward pass of a zero image in eval mode (the net's mode is
    restored); ``trainable`` is False for the frozen blocks.
    """
    cfg = net.config
    ref = next(net.parameters())
    x = torch.zeros(
        1, cfg.in_channels, cfg.input_size, cfg.input_size, device=ref.device, dtype=ref.dtype
    )
    was_training = net.training
    frozen = set(net.frozen_blocks())
    rows = []
    net.eval()
    try:
        with torch.no_grad():
            for name, block in net.blocks().items():
                x = block(x)
                rows.append(
                    {
                        "name": name,
                        "output_shape": tuple(x.shape[1:]),
                        "parameters": sum(p.numel() for p in block.parameters()),
                        "trainable": name not in frozen,
                    }
                )
    finally:
        net.train(was_training)
    return pd.DataFrame(rows, columns=["name", "output_shape", "parameters", "trainable"])
