"""VGG-16 written by hand: torchvision's topology (parameter counts), with BN after convolutions."""

from __future__ import annotations

import torch
from torch import nn

from hri_workbench.regression.backbones import BackboneConfig, build_backbone

N = 2  # images per test batch


def test_vgg_bn_variant_and_in_channels(small):
    net = build_backbone(BackboneConfig(conv_batch_norm=True, in_channels=1, **small))
    n_bn2d = sum(isinstance(m, nn.BatchNorm2d) for m in net.modules())
    assert n_bn2d == 13
    assert net(torch.randn(N, 1, 32, 32)).shape == (N, 3)
    plain = build_backbone(BackboneConfig(**small))
    assert not any(isinstance(m, nn.BatchNorm2d) for m in plain.modules())


def test_vgg16_has_torchvision_parameter_count(n_params):
    with torch.device("meta"):
        net = build_backbone(
            BackboneConfig("vgg16", output_dim=1000, regress_from="FC2", batch_norm="none")
        )
    assert next(net.parameters()).is_meta
    assert n_params(net) == 138_357_544
    assert net.fc1.linear.in_features == 7 * 7 * 512 and net.feature_dim == 4096
    with torch.device("meta"):
        bn = build_backbone(BackboneConfig("vgg16", output_dim=1000, conv_batch_norm=True))
    # torchvision's vgg16_bn (138,365,992) plus the BatchNorm1d before REG (2 x 4096).
    assert n_params(bn) == 138_365_992 + 2 * 4096
