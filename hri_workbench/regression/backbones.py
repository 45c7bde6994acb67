"""VGG-16 and ResNet-50 written by hand, with named blocks for the variants of thesis chapter 6.

The study of chapter 6 fine-tunes two ImageNet networks for regression. In the notation of
§6.2.1, VGG-16 is

    CB¹ – CB² – CB³ – CB⁴ – CB⁵ – Fl – FC¹ – FC² – SM

and ResNet-50 is

    CB¹ – CB² – CB³ – CB⁴ – CB⁵ – GAP – SM,

where CBⁱ is the i-th convolution block (for ResNet-50, CB² to CB⁵ are its residual stages), Fl
a flatten layer, FCⁱ a fully connected layer (dropout rate 50 %), GAP global average pooling and
SM the ImageNet soft-max. For regression SM is removed and replaced by REG, a linear layer with
as many outputs as the target space has dimensions. §6.5 then varies one choice at a time around
the baselines of Table 6.1:

=========  ====  ====  =====  =========  ====
network    BN    FT    DO     RL         PL
=========  ====  ====  =====  =========  ====
VGG-16     BN    CB⁵   10-DO  ρ(FC²)     Fl
ResNet-50  none  CB³   –      ρ(GAP)     GAP
=========  ====  ====  =====  =========  ====

(batch normalisation before REG, fine-tuning depth, dropout, regressed layer, pooling layer;
Table 6.1 writes VGG-16's PL as FC², meaning the flatten layer Fl that feeds FC¹, and its
ResNet-50 BN cell, printed "BN" in the extracted text, is the overlined no-BN of §6.5.1).
:class:`BackboneConfig` has one field for each of these columns, and :func:`build_backbone`
returns a :class:`RegressionNet` whose submodules carry the thesis's block names (``cb1`` …
``cb5``, ``pool``, ``fc1``, ``fc2``, ``bn``, ``reg``), so a notebook can freeze, inspect or
regress from any of them.

The topologies are written here with plain :mod:`torch.nn` because torchvision is not usable
in this environment. They follow torchvision's definitions layer for layer (VGG-16 "model D" of
Simonyan & Zisserman, ResNet-50 v1.5 with the stride on the 3×3 convolution of a bottleneck), so
that at ``width=1.0`` the parameter counts are torchvision's (138,357,544 and 25,557,032 with a
1000-way REG and no BN) and torchvision's ImageNet weights can be copied in by
:func:`load_torchvision_weights` when its weights files are already on disk. Those weights are
optional: nothing is ever downloaded, and every network here can also be trained from scratch —
at ``width`` 0.125–0.25 and small inputs, on two CPU cores (the thesis's Keras 1.1.1 networks
differ in small details, e.g. Keras's ResNet-50 strides its first 1×1 convolution).

Examples
--------
>>> from hri_workbench.regression.backbones import BackboneConfig, build_backbone
>>> net = build_backbone(BackboneConfig("vgg16", output_dim=3, width=0.125, input_size=64))
>>> list(net.blocks())
['cb1', 'cb2', 'cb3', 'cb4', 'cb5', 'pool', 'fc1', 'fc2', 'bn', 'reg']
>>> net.frozen_blocks()
['cb1', 'cb2', 'cb3', 'cb4']
"""

from __future__ import annotations

import dataclasses
from collections import OrderedDict
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import torch
from torch import nn

__all__ = [
    "ARCHS",
    "TORCHVISION_WEIGHT_FILES",
    "BackboneConfig",
    "Bottleneck",
    "RegressionNet",
    "build_backbone",
    "describe",
    "load_torchvision_weights",
    "torchvision_key_map",
]

ARCHS: tuple[str, ...] = ("vgg16", "resnet50")

# Channels of the convolutions of CB¹…CB⁵ in VGG-16 (model D of Simonyan & Zisserman).
_VGG_BLOCKS: tuple[tuple[int, ...], ...] = (
    (64, 64),
    (128, 128),
    (256, 256, 256),
    (512, 512, 512),
    (512, 512, 512),
)
_VGG_FC = 4096
# ResNet-50: stem width, then (bottleneck width, number of blocks, stride) of CB²…CB⁵.
_RESNET_STEM = 64
_RESNET_STAGES: tuple[tuple[int, int, int], ...] = (
    (64, 3, 1),
    (128, 4, 2),
    (256, 6, 2),
    (512, 3, 2),
)
_EXPANSION = 4

_POOLINGS = ("flatten", "gap", "gmp")
_DROPOUTS = ("00", "10", "01", "11")
_BATCH_NORMS = ("BN", "none", "BNB")
_CB = ("CB1", "CB2", "CB3", "CB4", "CB5")
_REGRESS_FROM = {"vgg16": ("CB5", "FC1", "FC2"), "resnet50": ("CB5", "GAP")}
_FINETUNE_FROM = {"vgg16": (*_CB, "FC1"), "resnet50": _CB}
# Table 6.1 baselines (the ``None`` defaults).
_BASELINE = {
    "vgg16": {"regress_from": "FC2", "batch_norm": "BN", "finetune_from": "CB5"},
    "resnet50": {"regress_from": "GAP", "batch_norm": "none", "finetune_from": "CB3"},
}

#: Standard file names of torchvision's ImageNet weights, looked up (never downloaded) in
#: ``torch.hub.get_dir()/checkpoints`` by :func:`load_torchvision_weights`, in this order.
TORCHVISION_WEIGHT_FILES: dict[str, tuple[str, ...]] = {
    "vgg16": ("vgg16-397923af.pth",),
    "vgg16_bn": ("vgg16_bn-6c64b313.pth",),
    "resnet50": ("resnet50-0676ba61.pth", "resnet50-11ad3fa6.pth"),
}


def _choice(field: str, value, allowed, context: str = "") -> None:
    if value not in allowed:
        where = f" for {context}" if context else ""
        raise ValueError(
            f"{field} must be one of {', '.join(map(repr, allowed))}{where}, got {value!r}"
        )


@dataclass(frozen=True)
class BackboneConfig:
    """One network of chapter 6: a base architecture (§6.2.1) and its §6.5 variant.

    ``None`` in ``pooling``, ``dropout``, ``regress_from``, ``batch_norm`` and ``finetune_from``
    means the arch's baseline of Table 6.1 (resolved by :meth:`resolved`; for ``dropout`` and
    ``pooling`` the baseline is adapted to the layers that ``regress_from`` builds, see below).
    Keeping ``None`` in the stored config lets ``dataclasses.replace(cfg, regress_from="CB5")``
    vary one choice at a time, as §6.5 does.

    Parameters
    ----------
    arch : {"vgg16", "resnet50"}
        The base architecture (§6.2.1).
    output_dim : int
        Dimension of the target space, the number of outputs of REG (§6.2.1); 3 for head pose.
    width : float
        Multiplier of every channel count and FC size; 1.0 is the real network (VGG-16: 64, 128,
        256, 512, 512 channels and FC 4096; ResNet-50: stem 64 and bottleneck widths 64, 128,
        256, 512, expanded 4× to 256 … 2048 channels). A count ``c`` becomes
        ``max(1, round(c * width))``; a ResNet bottleneck's output is 4 × its rounded width.
        0.125–0.25 gives networks that train on two CPU cores. Not a thesis parameter.
    input_size : int
        Side of the square input in pixels, at least 32 and divisible by 32 (the five 2× poolings
        of both networks). The thesis resizes every image to 224 (§6.6).
    in_channels : int
        Channels of the input image (3 for RGB).
    pooling : {"flatten", "gap", "gmp"} or None
        The pooling layer PL (§6.5, §6.5.5) that turns the maps of CB⁵ into a vector. VGG-16:
        baseline "flatten" (Fl); "gap"/"gmp" replace Fl before FC¹. ResNet-50: baseline "gap";
        "gmp" replaces it; "flatten" is the no-pooling of ρ(CB⁵). With ``regress_from="CB5"``
        only "flatten" is valid (and ``None`` resolves to it).
    dropout : {"00", "10", "01", "11"} or None
        Dropout DO of §6.5 / §6.5.2, VGG-16 only: first digit, dropout after FC¹; second digit,
        after FC². Baseline "10" (Table 6.1); ``None`` drops the digits of layers that
        ``regress_from`` does not build (so "00" for ρ(CB⁵)). ResNet-50 has no FC layers: "00".
    dropout_rate : float
        Rate of every dropout layer, 0.5 in §6.2.1.
    regress_from : str or None
        The regressed layer RL, ρ(·) of §6.5 / §6.5.4, whose output feeds BN and REG. VGG-16:
        "CB5", "FC1", "FC2" (baseline); ResNet-50: "CB5", "GAP" (baseline). ρ(CB⁵) is the
        flattened output of CB⁵ (no pooling, no FC; the later layers are not built). "GAP" means
        the output of the pooling layer, whatever ``pooling`` is.
    batch_norm : {"BN", "none", "BNB"} or None
        Batch normalisation of §6.5 / §6.5.1: "BN", a BatchNorm1d right before REG (baseline of
        VGG-16); "none" (baseline of ResNet-50, which has its own BatchNorm2d layers); "BNB",
        VGG-16 with ρ(FC²) only, a BatchNorm1d before the activation of FC².
    conv_batch_norm : bool
        A BatchNorm2d after every VGG-16 convolution ("VGG-16-BN", torchvision's ``vgg16_bn``),
        for training from scratch. Not a thesis variant; VGG-16 only (ResNet-50 always has its
        BatchNorm2d layers).
    finetune_from : str or None
        Fine-tuning depth FT of §6.5 / §6.5.3: the first block that is trained; every block
        below it is frozen. VGG-16: "CB1" … "CB5" (baseline: CB¹–CB⁴ frozen), "FC1"; ResNet-50:
        "CB1" … "CB5", baseline "CB3" (CB¹, CB² frozen). "CB1" trains everything. The pooling,
        BN and REG layers are always trained.
    """

    arch: str = "vgg16"
    output_dim: int = 3
    width: float = 1.0
    input_size: int = 224
    in_channels: int = 3
    pooling: str | None = None
    dropout: str | None = None
    dropout_rate: float = 0.5
    regress_from: str | None = None
    batch_norm: str | None = None
    conv_batch_norm: bool = False
    finetune_from: str | None = None

    def __post_init__(self) -> None:
        arch = self.arch
        _choice("arch", arch, ARCHS)
        for name in ("output_dim", "input_size", "in_channels"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be a positive int, got {value!r}")
        if self.input_size < 32 or self.input_size % 32:
            raise ValueError(
                f"input_size must be at least 32 and divisible by 32 (five 2x poolings), "
                f"got {self.input_size!r}"
            )
        if isinstance(self.width, bool) or not isinstance(self.width, int | float):
            raise ValueError(f"width must be a positive float, got {self.width!r}")
        if not self.width > 0 or self.width != self.width or self.width == float("inf"):
            raise ValueError(f"width must be a positive, finite float, got {self.width!r}")
        rate = self.dropout_rate
        if isinstance(rate, bool) or not isinstance(rate, int | float) or not 0 <= rate < 1:
            raise ValueError(f"dropout_rate must be a float in [0, 1), got {rate!r}")
        if not isinstance(self.conv_batch_norm, bool):
            raise ValueError(f"conv_batch_norm must be a bool, got {self.conv_batch_norm!r}")
        if self.conv_batch_norm and arch != "vgg16":
            raise ValueError(
                "conv_batch_norm=True is valid for arch='vgg16' only (ResNet-50 always has its "
                f"BatchNorm2d layers), got arch={arch!r}"
            )

        ctx = f"arch={arch!r}"
        if self.regress_from is not None:
            _choice("regress_from", self.regress_from, _REGRESS_FROM[arch], ctx)
        regress = self.regress_from or _BASELINE[arch]["regress_from"]
        ctx_rl = f"arch={arch!r} and regress_from={regress!r}"

        if self.pooling is not None:
            allowed = ("flatten",) if regress == "CB5" else _POOLINGS
            _choice("pooling", self.pooling, allowed, ctx_rl)

        if self.batch_norm is not None:
            if arch == "vgg16" and regress == "FC2":
                allowed = _BATCH_NORMS
            else:
                allowed = ("BN", "none")
            _choice("batch_norm", self.batch_norm, allowed, ctx_rl)

        if self.dropout is not None:
            _choice("dropout", self.dropout, _DROPOUTS)
            allowed = _dropouts_for(arch, regress)
            _choice("dropout", self.dropout, allowed, ctx_rl)

        if self.finetune_from is not None:
            allowed = _FINETUNE_FROM[arch]
            if arch == "vgg16" and regress == "CB5":
                allowed = _CB  # FC¹ is not built
            _choice("finetune_from", self.finetune_from, allowed, ctx_rl)

    def resolved(self) -> BackboneConfig:
        """The same network with every ``None`` replaced by the value it stands for."""
        arch = self.arch
        base = _BASELINE[arch]
        regress = self.regress_from or base["regress_from"]
        if self.pooling is not None:
            pooling = self.pooling
        elif arch == "resnet50" and regress == "GAP":
            pooling = "gap"
        else:
            pooling = "flatten"
        if self.dropout is not None:
            dropout = self.dropout
        elif arch == "vgg16":
            dropout = "00" if regress == "CB5" else "10"
        else:
            dropout = "00"
        return dataclasses.replace(
            self,
            regress_from=regress,
            pooling=pooling,
            dropout=dropout,
            batch_norm=self.batch_norm or base["batch_norm"],
            finetune_from=self.finetune_from or base["finetune_from"],
        )


def _dropouts_for(arch: str, regress: str) -> tuple[str, ...]:
    if arch == "resnet50" or regress == "CB5":
        return ("00",)
    if regress == "FC1":
        return ("00", "10")  # FC² is not built
    return _DROPOUTS


def _scaled(c: int, width: float) -> int:
    return max(1, round(c * width))


# --------------------------------------------------------------------------------------------
# Layers
# --------------------------------------------------------------------------------------------


def _vgg_block(cin: int, channels: tuple[int, ...], batch_norm: bool) -> nn.Sequential:
    """(conv3×3 [+ BN] + ReLU) × len(channels), then max pooling 2×2 — torchvision's layout."""
    layers: list[nn.Module] = []
    for cout in channels:
        layers.append(nn.Conv2d(cin, cout, kernel_size=3, padding=1))
        if batch_norm:
            layers.append(nn.BatchNorm2d(cout))
        layers.append(nn.ReLU(inplace=True))
        cin = cout
    layers.append(nn.MaxPool2d(kernel_size=2, stride=2))
    return nn.Sequential(*layers)


def _fc(cin: int, cout: int, *, bn_before_relu: bool, dropout: float | None) -> nn.Sequential:
    """FCⁱ: Linear → (BatchNorm1d, the BNB variant) → ReLU → (Dropout)."""
    layers: OrderedDict[str, nn.Module] = OrderedDict(linear=nn.Linear(cin, cout))
    if bn_before_relu:
        layers["bn"] = nn.BatchNorm1d(cout)
    layers["relu"] = nn.ReLU()
    if dropout is not None:
        layers["dropout"] = nn.Dropout(dropout)
    return nn.Sequential(layers)


class Bottleneck(nn.Module):
    """ResNet-50's bottleneck: 1×1 → 3×3 (carrying the stride) → 1×1 (×4), plus the shortcut.

    The attribute names are torchvision's (``conv1``, ``bn1``, …, ``downsample.0``,
    ``downsample.1``), so its weights map one to one.
    """

    def __init__(self, cin: int, planes: int, stride: int = 1, project: bool = False) -> None:
        super().__init__()
        cout = planes * _EXPANSION
        self.conv1 = nn.Conv2d(cin, planes, kernel_size=1, bias=False)
        self.bn1 = nn.BatchNorm2d(planes)
        self.conv2 = nn.Conv2d(planes, planes, 3, stride=stride, padding=1, bias=False)
        self.bn2 = nn.BatchNorm2d(planes)
        self.conv3 = nn.Conv2d(planes, cout, kernel_size=1, bias=False)
        self.bn3 = nn.BatchNorm2d(cout)
        self.relu = nn.ReLU(inplace=True)
        self.downsample: nn.Module | None = None
        if project:
            self.downsample = nn.Sequential(
                nn.Conv2d(cin, cout, kernel_size=1, stride=stride, bias=False),
                nn.BatchNorm2d(cout),
            )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        identity = x if self.downsample is None else self.downsample(x)
        out = self.relu(self.bn1(self.conv1(x)))
        out = self.relu(self.bn2(self.conv2(out)))
        out = self.bn3(self.conv3(out))
        return self.relu(out + identity)


def _pool(kind: str) -> nn.Module:
    if kind == "flatten":
        return nn.Flatten()
    layer = nn.AdaptiveAvgPool2d(1) if kind == "gap" else nn.AdaptiveMaxPool2d(1)
    return nn.Sequential(layer, nn.Flatten())


# --------------------------------------------------------------------------------------------
# The network
# --------------------------------------------------------------------------------------------

_BLOCK_ORDER = ("cb1", "cb2", "cb3", "cb4", "cb5", "pool", "fc1", "fc2", "bn", "reg")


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
        w, size = cfg.width, cfg.input_size
        side = size // 32
        if cfg.arch == "vgg16":
            cin = cfg.in_channels
            for i, channels in enumerate(_VGG_BLOCKS, start=1):
                scaled = tuple(_scaled(c, w) for c in channels)
                self.add_module(f"cb{i}", _vgg_block(cin, scaled, cfg.conv_batch_norm))
                cin = scaled[-1]
            self.pool = _pool(cfg.pooling)
            dim = cin * side * side if cfg.pooling == "flatten" else cin
            if cfg.regress_from in ("FC1", "FC2"):
                fc = _scaled(_VGG_FC, w)
                drop1 = cfg.dropout_rate if cfg.dropout[0] == "1" else None
                self.fc1 = _fc(dim, fc, bn_before_relu=False, dropout=drop1)
                dim = fc
            if cfg.regress_from == "FC2":
                drop2 = cfg.dropout_rate if cfg.dropout[1] == "1" else None
                bnb = cfg.batch_norm == "BNB"
                self.fc2 = _fc(dim, dim, bn_before_relu=bnb, dropout=drop2)
        else:
            stem = _scaled(_RESNET_STEM, w)
            self.cb1 = nn.Sequential(
                OrderedDict(
                    conv=nn.Conv2d(cfg.in_channels, stem, 7, stride=2, padding=3, bias=False),
                    bn=nn.BatchNorm2d(stem),
                    relu=nn.ReLU(inplace=True),
                    maxpool=nn.MaxPool2d(kernel_size=3, stride=2, padding=1),
                )
            )
            cin = stem
            for i, (planes, n_blocks, stride) in enumerate(_RESNET_STAGES, start=2):
                p = _scaled(planes, w)
                stage = [Bottleneck(cin, p, stride, project=True)]
                stage += [Bottleneck(p * _EXPANSION, p) for _ in range(n_blocks - 1)]
                self.add_module(f"cb{i}", nn.Sequential(*stage))
                cin = p * _EXPANSION
            self.pool = _pool(cfg.pooling)
            dim = cin * side * side if cfg.pooling == "flatten" else cin
        self.feature_dim = dim
        self.bn = nn.BatchNorm1d(dim) if cfg.batch_norm == "BN" else nn.Identity()
        self.reg = nn.Linear(dim, cfg.output_dim)
        self._init_weights()

        # Blocks below finetune_from, in forward order; pool/bn/reg are always trained.
        upto = _BLOCK_ORDER.index(cfg.finetune_from.lower())
        self._frozen = tuple(
            name
            for name in self.blocks()
            if _BLOCK_ORDER.index(name) < upto and name not in ("pool", "bn", "reg")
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
            (name, getattr(self, name)) for name in _BLOCK_ORDER if hasattr(self, name)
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
        """:meth:`features` from the frozen blocks' output ``h``:
        ``features(x) == features_from_prefix(prefix_forward(x))``."""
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


# --------------------------------------------------------------------------------------------
# Inspection
# --------------------------------------------------------------------------------------------


def describe(net: RegressionNet):
    """One row per block: ``name``, ``output_shape``, ``parameters``, ``trainable``.

    ``output_shape`` is the shape of the block's output for one input image (batch dimension
    left out), computed by a forward pass of a zero image in eval mode (the net's mode is
    restored); ``trainable`` is False for the frozen blocks.
    """
    import pandas as pd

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


# --------------------------------------------------------------------------------------------
# torchvision's ImageNet weights (optional)
# --------------------------------------------------------------------------------------------


def _vgg_feature_offsets(conv_batch_norm: bool) -> list[int]:
    """Index in torchvision's ``features`` Sequential of the first layer of each CB."""
    per_conv = 3 if conv_batch_norm else 2  # conv [bn] relu
    offsets, i = [], 0
    for channels in _VGG_BLOCKS:
        offsets.append(i)
        i += per_conv * len(channels) + 1  # + max pooling
    return offsets


def torchvision_key_map(net: RegressionNet) -> dict[str, str]:
    """torchvision state-dict key → this net's key, for every tensor that comes from ImageNet.

    VGG-16 (``vgg16`` / ``vgg16_bn``): ``features.{k}.*`` → ``cb{i}.{k - offset_i}.*`` (our
    CB Sequentials keep torchvision's layer order), ``classifier.0.*`` → ``fc1.linear.*`` and
    ``classifier.3.*`` → ``fc2.linear.*`` when those layers are built. ResNet-50: ``conv1.*`` →
    ``cb1.conv.*``, ``bn1.*`` → ``cb1.bn.*``, ``layer{j}.*`` → ``cb{j+1}.*`` (same bottleneck
    attribute names).

    Not mapped, on purpose, so they keep their initialisation: the ImageNet classifier SM
    (``classifier.6.*``, ``fc.*``) that §6.2.1 removes; ``reg`` and ``bn`` (new layers of the
    regression head) and the BNB BatchNorm of ``fc2``; and ``classifier.0`` / ``classifier.3``
    when ``regress_from`` does not build FC¹ / FC².
    """
    cfg = net.config
    ours = [
        k
        for k in net.state_dict()
        if k.split(".", 1)[0] in {"cb1", "cb2", "cb3", "cb4", "cb5", "fc1", "fc2"}
    ]
    mapping: dict[str, str] = {}
    if cfg.arch == "vgg16":
        offsets = _vgg_feature_offsets(cfg.conv_batch_norm)
        for key in ours:
            block, rest = key.split(".", 1)
            if block.startswith("cb"):
                index, param = rest.split(".", 1)
                tv = f"features.{offsets[int(block[2]) - 1] + int(index)}.{param}"
            elif rest.startswith("linear."):
                tv = f"classifier.{0 if block == 'fc1' else 3}.{rest.removeprefix('linear.')}"
            else:  # fc2.bn.* of BNB: new layer
                continue
            mapping[tv] = key
    else:
        for key in ours:
            block, rest = key.split(".", 1)
            if block == "cb1":
                part, param = rest.split(".", 1)
                tv = f"{'conv1' if part == 'conv' else 'bn1'}.{param}"
            else:
                tv = f"layer{int(block[2]) - 1}.{rest}"
            mapping[tv] = key
    return mapping


def _weights_file(net: RegressionNet) -> Path | None:
    cfg = net.config
    name = "vgg16_bn" if cfg.arch == "vgg16" and cfg.conv_batch_norm else cfg.arch
    folder = Path(torch.hub.get_dir()) / "checkpoints"
    for filename in TORCHVISION_WEIGHT_FILES[name]:
        if (folder / filename).is_file():
            return folder / filename
    return None


def load_torchvision_weights(net: RegressionNet) -> bool:
    """Copy torchvision's ImageNet weights into ``net`` if their file is already on disk.

    Looks only in ``torch.hub.get_dir()/checkpoints`` for the standard file names of
    :data:`TORCHVISION_WEIGHT_FILES` (``vgg16-397923af.pth``, ``vgg16_bn-6c64b313.pth`` when
    ``conv_batch_norm``, ``resnet50-0676ba61.pth`` then ``resnet50-11ad3fa6.pth``), and never
    downloads; torchvision itself is not needed. The file is read with
    ``torch.load(path, map_location="cpu", weights_only=True)`` and copied by
    :func:`torchvision_key_map`; the tensors that it leaves out (SM, BN, REG, BNB) keep their
    initialisation. ``num_batches_tracked`` buffers, absent from some older files, are copied
    when present and otherwise left at 0. ``requires_grad`` and the train/eval modes are left
    as they are.

    Returns
    -------
    bool
        True if weights were copied, False (and ``net`` untouched) when no file is found.

    Raises
    ------
    ValueError
        If the net cannot hold the ImageNet weights: ``width`` ≠ 1.0 or ``in_channels`` ≠ 3;
        for VGG-16 with FC¹ built, ``input_size`` ≠ 224 or ``pooling`` ≠ "flatten" (FC¹
        expects the 7×7×512 flattened maps). The convolutions alone (ResNet-50, VGG-16 ρ(CB⁵))
        accept any input size. Also if the file lacks a needed tensor or has a wrong shape
        (then nothing is copied).
    """
    cfg = net.config
    if cfg.width != 1.0:
        raise ValueError(f"ImageNet weights need width=1.0, got width={cfg.width!r}")
    if cfg.in_channels != 3:
        raise ValueError(f"ImageNet weights need in_channels=3, got {cfg.in_channels!r}")
    if cfg.arch == "vgg16" and hasattr(net, "fc1"):
        if cfg.input_size != 224 or cfg.pooling != "flatten":
            raise ValueError(
                "ImageNet weights of VGG-16's FC1 expect the flattened 7x7x512 maps of a "
                "224x224 input: need input_size=224 and pooling='flatten', got "
                f"input_size={cfg.input_size!r}, pooling={cfg.pooling!r}"
            )
    path = _weights_file(net)
    if path is None:
        return False
    source = torch.load(path, map_location="cpu", weights_only=True)
    target = net.state_dict()
    pairs = []
    for tv_key, key in torchvision_key_map(net).items():
        if tv_key not in source:
            if tv_key.endswith("num_batches_tracked"):
                continue
            raise ValueError(f"{path.name} has no tensor {tv_key!r} (needed for {key!r})")
        if tuple(source[tv_key].shape) != tuple(target[key].shape):
            raise ValueError(
                f"{path.name}: {tv_key!r} has shape {tuple(source[tv_key].shape)}, "
                f"{key!r} needs {tuple(target[key].shape)}"
            )
        pairs.append((target[key], source[tv_key]))
    with torch.no_grad():
        for dst, src in pairs:
            dst.copy_(src)
    return True
