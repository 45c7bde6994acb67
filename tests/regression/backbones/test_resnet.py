"""ResNet-50 written by hand: torchvision's topology (parameter counts, stages)."""

from __future__ import annotations

import torch

from hri_workbench.regression.backbones import BackboneConfig, build_backbone


def test_resnet50_has_torchvision_parameter_count(n_params):
    with torch.device("meta"):
        net = build_backbone(BackboneConfig("resnet50", output_dim=1000, batch_norm="none"))
    assert n_params(net) == 25_557_032
    assert net.feature_dim == 2048
    assert [len(getattr(net, f"cb{i}")) for i in range(2, 6)] == [3, 4, 6, 3]
