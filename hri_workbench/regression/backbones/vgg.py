"""VGG-16 ("model D" of Simonyan & Zisserman), layer for layer as torchvision's, at any width.

Its convolution blocks CB¹…CB⁵ (:func:`vgg16_convolutions`) and fully connected layers FC¹,
FC² (:func:`vgg16_fully_connected`); the network around them is
:class:`~.network.RegressionNet`.
"""

from __future__ import annotations

from collections import OrderedDict

from torch import nn

from .config import BackboneConfig, scaled

__all__ = ["VGG_BLOCKS", "VGG_FC", "vgg16_convolutions", "vgg16_fully_connected"]

#: Channels of the convolutions of CB¹…CB⁵ in VGG-16 (model D of Simonyan & Zisserman).
VGG_BLOCKS: tuple[tuple[int, ...], ...] = (
    (64, 64),
    (128, 128),
    (256, 256, 256),
    (512, 512, 512),
    (512, 512, 512),
)
#: Size of FC¹ and FC².
VGG_FC = 4096


def vgg16_convolutions(cfg: BackboneConfig) -> tuple[OrderedDict[str, nn.Module], int]:
    """CB¹…CB⁵ (``cb1`` … ``cb5``) of a resolved config, and the channels of CB⁵'s output."""
    blocks: OrderedDict[str, nn.Module] = OrderedDict()
    cin = cfg.in_channels
    for i, channels in enumerate(VGG_BLOCKS, start=1):
        widths = tuple(scaled(c, cfg.width) for c in channels)
        blocks[f"cb{i}"] = _vgg_block(cin, widths, cfg.conv_batch_norm)
        cin = widths[-1]
    return blocks, cin


def vgg16_fully_connected(cfg: BackboneConfig, dim: int) -> tuple[OrderedDict[str, nn.Module], int]:
    """FC¹ and FC² (``fc1``, ``fc2``) as far as ``regress_from`` reaches, on ``dim`` inputs.

    Returns the layers (none for ρ(CB⁵)) and the size of their output. Dropout follows the digits
    of ``cfg.dropout``; the BNB variant puts a BatchNorm1d inside FC².
    """
    layers: OrderedDict[str, nn.Module] = OrderedDict()
    if cfg.regress_from in ("FC1", "FC2"):
        fc = scaled(VGG_FC, cfg.width)
        drop1 = cfg.dropout_rate if cfg.dropout[0] == "1" else None
        layers["fc1"] = _fc(dim, fc, bn_before_relu=False, dropout=drop1)
        dim = fc
    if cfg.regress_from == "FC2":
        drop2 = cfg.dropout_rate if cfg.dropout[1] == "1" else None
        bnb = cfg.batch_norm == "BNB"
        layers["fc2"] = _fc(dim, dim, bn_before_relu=bnb, dropout=drop2)
    return layers, dim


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
