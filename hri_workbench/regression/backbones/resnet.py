"""ResNet-50 v1.5 (stride on the 3×3 convolution of a bottleneck) as torchvision's, at any width.

Its stem CB¹ and residual stages CB²…CB⁵ (:func:`resnet50_convolutions`), made of
:class:`Bottleneck` blocks; the network around them is :class:`~.network.RegressionNet`.
"""

from __future__ import annotations

from collections import OrderedDict

import torch
from torch import nn

from .config import BackboneConfig, scaled

__all__ = ["EXPANSION", "RESNET_STAGES", "RESNET_STEM", "Bottleneck", "resnet50_convolutions"]

#: ResNet-50's stem width, then (bottleneck width, number of blocks, stride) of CB²…CB⁵.
RESNET_STEM = 64
RESNET_STAGES: tuple[tuple[int, int, int], ...] = (
    (64, 3, 1),
    (128, 4, 2),
    (256, 6, 2),
    (512, 3, 2),
)
#: A bottleneck's output has this many times its width in channels.
EXPANSION = 4


class Bottleneck(nn.Module):
    """ResNet-50's bottleneck: 1×1 → 3×3 (carrying the stride) → 1×1 (×4), plus the shortcut.

    The attribute names are torchvision's (``conv1``, ``bn1``, …, ``downsample.0``,
    ``downsample.1``), so its weights map one to one.
    """

    def __init__(self, cin: int, planes: int, stride: int = 1, project: bool = False) -> None:
        super().__init__()
        cout = planes * EXPANSION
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
        """ReLU(F(x) + shortcut(x)), the shortcut projecting when the shape changes."""
        identity = x if self.downsample is None else self.downsample(x)
        out = self.relu(self.bn1(self.conv1(x)))
        out = self.relu(self.bn2(self.conv2(out)))
        out = self.bn3(self.conv3(out))
        return self.relu(out + identity)


def resnet50_convolutions(cfg: BackboneConfig) -> tuple[OrderedDict[str, nn.Module], int]:
    """The stem and the residual stages (``cb1`` … ``cb5``) of a resolved config.

    Returns the blocks and the channels of CB⁵'s output (4 × its bottleneck width).
    """
    stem = scaled(RESNET_STEM, cfg.width)
    blocks: OrderedDict[str, nn.Module] = OrderedDict()
    blocks["cb1"] = nn.Sequential(
        OrderedDict(
            conv=nn.Conv2d(cfg.in_channels, stem, 7, stride=2, padding=3, bias=False),
            bn=nn.BatchNorm2d(stem),
            relu=nn.ReLU(inplace=True),
            maxpool=nn.MaxPool2d(kernel_size=3, stride=2, padding=1),
        )
    )
    cin = stem
    for i, (planes, n_blocks, stride) in enumerate(RESNET_STAGES, start=2):
        p = scaled(planes, cfg.width)
        stage = [Bottleneck(cin, p, stride, project=True)]
        stage += [Bottleneck(p * EXPANSION, p) for _ in range(n_blocks - 1)]
        blocks[f"cb{i}"] = nn.Sequential(*stage)
        cin = p * EXPANSION
    return blocks, cin
