"""One network of chapter 6 as data: :class:`BackboneConfig`, its choices, Table 6.1's baselines."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ...validation import check_choice, check_int, check_real

__all__ = ["ARCHS", "BLOCK_ORDER", "BackboneConfig", "scaled"]

ARCHS: tuple[str, ...] = ("vgg16", "resnet50")

#: The blocks of a :class:`~.network.RegressionNet` in forward order, with the names of §6.2.1
#: (a network builds those its variant needs).
BLOCK_ORDER = ("cb1", "cb2", "cb3", "cb4", "cb5", "pool", "fc1", "fc2", "bn", "reg")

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
        check_choice(self.arch, "arch", ARCHS)
        self._check_sizes()
        self._check_variant()

    def _check_sizes(self) -> None:
        """The numbers: output and input sizes, channels, width, dropout rate."""
        for name in ("output_dim", "in_channels"):
            check_int(getattr(self, name), name, low=1)
        check_int(self.input_size, "input_size", low=32)
        if self.input_size % 32:
            raise ValueError(
                f"input_size must be at least 32 and divisible by 32 (five 2x poolings), "
                f"got {self.input_size!r}"
            )
        check_real(self.width, "width", low=0, low_open=True)
        check_real(self.dropout_rate, "dropout_rate", low=0, high=1, high_open=True)
        if not isinstance(self.conv_batch_norm, bool):
            raise ValueError(f"conv_batch_norm must be True or False, got {self.conv_batch_norm!r}")
        if self.conv_batch_norm and self.arch != "vgg16":
            raise ValueError(
                "conv_batch_norm=True is valid for arch='vgg16' only (ResNet-50 always has its "
                f"BatchNorm2d layers), got arch={self.arch!r}"
            )

    def _check_variant(self) -> None:
        """The §6.5 choices, each against what the arch and the regressed layer build."""
        arch = self.arch
        if self.regress_from is not None:
            check_choice(self.regress_from, f"regress_from for arch={arch!r}", _REGRESS_FROM[arch])
        regress = self.regress_from or _BASELINE[arch]["regress_from"]
        context = f"for arch={arch!r} and regress_from={regress!r}"
        if self.pooling is not None:
            allowed = ("flatten",) if regress == "CB5" else _POOLINGS
            check_choice(self.pooling, f"pooling {context}", allowed)
        if self.batch_norm is not None:
            allowed = _BATCH_NORMS if (arch, regress) == ("vgg16", "FC2") else ("BN", "none")
            check_choice(self.batch_norm, f"batch_norm {context}", allowed)
        if self.dropout is not None:
            check_choice(self.dropout, "dropout", _DROPOUTS)
            check_choice(self.dropout, f"dropout {context}", _dropouts_for(arch, regress))
        if self.finetune_from is not None:
            # FC¹ is not built for VGG-16's ρ(CB⁵)
            allowed = _CB if (arch, regress) == ("vgg16", "CB5") else _FINETUNE_FROM[arch]
            check_choice(self.finetune_from, f"finetune_from {context}", allowed)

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


def scaled(c: int, width: float) -> int:
    """A channel count (or FC size) ``c`` at ``width``: ``max(1, round(c * width))``."""
    return max(1, round(c * width))


def _dropouts_for(arch: str, regress: str) -> tuple[str, ...]:
    if arch == "resnet50" or regress == "CB5":
        return ("00",)
    if regress == "FC1":
        return ("00", "10")  # FC² is not built
    return _DROPOUTS
