"""RegressionNet: the blocks each variant builds, fine-tuning depth (§6.5.3), inputs, describe."""

from __future__ import annotations

import pytest
import torch
from torch import nn

import hri_workbench as hw
from hri_workbench.regression import backbones as bb
from hri_workbench.regression.backbones import BackboneConfig, build_backbone

N = 2  # images per test batch


def _expected_feature_dim(v: dict, width: float, size: int) -> int:
    side = size // 32
    if v["arch"] == "vgg16":
        c5 = max(1, round(512 * width))
        if v["regress_from"] == "CB5":
            return c5 * side * side
        return max(1, round(4096 * width))
    c5 = max(1, round(512 * width)) * 4
    return c5 * side * side if v["pooling"] == "flatten" else c5


def test_every_variant_has_the_right_shapes(variant, small):
    torch.manual_seed(0)
    cfg = BackboneConfig(output_dim=3, **small, **variant)
    net = build_backbone(cfg)
    x = torch.randn(N, 3, 32, 32)
    assert net.feature_dim == _expected_feature_dim(variant, 0.125, 32)
    out = net(x)
    assert out.shape == (N, 3)
    assert net.features(x).shape == (N, net.feature_dim)
    net.eval()
    assert net(x).shape == (N, 3)
    # The blocks that the variant builds, in order.
    names = list(net.blocks())
    head = {"CB5": [], "FC1": ["fc1"], "FC2": ["fc1", "fc2"], "GAP": []}[variant["regress_from"]]
    assert names == ["cb1", "cb2", "cb3", "cb4", "cb5", "pool", *head, "bn", "reg"]
    # BN before REG, BNB inside FC2, dropout where the digits say.
    assert isinstance(net.bn, nn.BatchNorm1d) == (variant["batch_norm"] == "BN")
    if "fc2" in names:
        assert isinstance(getattr(net.fc2, "bn", None), nn.BatchNorm1d) == (
            variant["batch_norm"] == "BNB"
        )
    for digit, fc in zip(variant["dropout"], ("fc1", "fc2"), strict=True):
        if fc in names:
            has = any(isinstance(m, nn.Dropout) for m in getattr(net, fc).modules())
            assert has == (digit == "1")
    if variant["arch"] == "resnet50":
        assert not any(isinstance(m, nn.Dropout) for m in net.modules())


@pytest.mark.parametrize(
    ("width", "size"), [(0.125, 64), (0.25, 32), (0.2, 64)], ids=["w.125-64", "w.25-32", "w.2-64"]
)
@pytest.mark.parametrize("arch", bb.ARCHS)
def test_other_widths_and_sizes(arch, width, size):
    net = build_backbone(BackboneConfig(arch, output_dim=5, width=width, input_size=size))
    x = torch.randn(N, 3, size, size)
    assert net(x).shape == (N, 5)
    v = {"arch": arch, "regress_from": "FC2" if arch == "vgg16" else "GAP", "pooling": "gap"}
    assert net.feature_dim == _expected_feature_dim(v, width, size)


def test_baseline_dropout_rate_is_used(small):
    net = build_backbone(BackboneConfig(dropout="11", dropout_rate=0.3, **small))
    assert [m.p for m in net.modules() if isinstance(m, nn.Dropout)] == [0.3, 0.3]


FREEZE_CASES = [("vgg16", ft) for ft in ("CB1", "CB2", "CB3", "CB4", "CB5", "FC1")] + [
    ("resnet50", ft) for ft in ("CB1", "CB2", "CB3", "CB4", "CB5")
]


@pytest.mark.parametrize(("arch", "ft"), FREEZE_CASES, ids=[f"{a}-{f}" for a, f in FREEZE_CASES])
def test_freezing(arch, ft, small):
    torch.manual_seed(0)
    # BN before REG and dropout "11" make the eval/train modes observable.
    extra = {"dropout": "11"} if arch == "vgg16" else {}
    net = build_backbone(
        BackboneConfig(
            arch, finetune_from=ft, batch_norm="BN", conv_batch_norm=False, **small, **extra
        )
    )
    order = list(net.blocks())
    expected_frozen = order[: order.index(ft.lower())]
    expected_frozen = [b for b in expected_frozen if b != "pool"]  # pooling is always trained
    assert expected_frozen == [f"cb{i}" for i in range(1, int(ft[2]) if ft[:2] == "CB" else 6)]
    assert net.frozen_blocks() == expected_frozen
    for name, block in net.blocks().items():
        flags = {p.requires_grad for p in block.parameters()}
        if name in expected_frozen:
            assert flags == {False}, name
        else:
            assert flags <= {True}, name
    trainable = {id(p) for p in net.trainable_parameters()}
    assert trainable == {id(p) for p in net.parameters() if p.requires_grad}
    assert all(id(p) in trainable for p in net.reg.parameters())
    assert all(id(p) in trainable for p in net.bn.parameters())

    net.eval()
    net.train()
    for name, block in net.blocks().items():
        modes = {m.training for m in block.modules()}
        assert modes == ({False} if name in expected_frozen else {True}), name
    assert net.training

    x = torch.randn(4, 3, 32, 32)
    net(x).pow(2).sum().backward()
    for name, block in net.blocks().items():
        for p in block.parameters():
            if name in expected_frozen:
                assert p.grad is None, name
            else:
                assert p.grad is not None, name


def test_frozen_batch_norm_statistics_do_not_move(small):
    net = build_backbone(BackboneConfig("resnet50", finetune_from="CB3", **small))
    before = {k: v.clone() for k, v in net.cb1.state_dict().items()}
    after_cb3 = net.cb3[0].bn1.running_mean.clone()
    net.train()
    net(torch.randn(4, 3, 32, 32))
    for k, v in net.cb1.state_dict().items():
        assert torch.equal(v, before[k]), k
    assert not torch.equal(net.cb3[0].bn1.running_mean, after_cb3)  # trained block moves


def test_cb1_trains_everything(small):
    net = build_backbone(BackboneConfig("vgg16", finetune_from="CB1", **small))
    assert net.frozen_blocks() == []
    assert len(net.trainable_parameters()) == len(list(net.parameters()))


@pytest.mark.parametrize(
    "shape", [(2, 3, 64, 64), (2, 1, 32, 32), (3, 32, 32), (2, 3, 32, 64)], ids=str
)
def test_wrong_input_shape(shape, small):
    net = build_backbone(BackboneConfig("resnet50", **small))
    with pytest.raises(ValueError) as info:
        net(torch.zeros(shape))
    assert "(N, 3, 32, 32)" in str(info.value) and str(tuple(shape)) in str(info.value)
    with pytest.raises(ValueError):
        net.features(torch.zeros(shape))


def test_integer_input_is_refused(small):
    net = build_backbone(BackboneConfig(**small))
    with pytest.raises(TypeError, match="floating"):
        net(torch.zeros(2, 3, 32, 32, dtype=torch.uint8))


def test_describe_real_size_resnet_on_meta():
    with torch.device("meta"):
        net = build_backbone(BackboneConfig("resnet50", output_dim=1000, batch_norm="none"))
    df = bb.describe(net)
    assert list(df["name"]) == ["cb1", "cb2", "cb3", "cb4", "cb5", "pool", "bn", "reg"]
    assert list(df["output_shape"])[:6] == [
        (64, 56, 56),
        (256, 56, 56),
        (512, 28, 28),
        (1024, 14, 14),
        (2048, 7, 7),
        (2048,),
    ]
    assert df["parameters"].sum() == 25_557_032
    assert list(df["trainable"]) == [False, False, True, True, True, True, True, True]


def test_describe_small_vgg(n_params):
    net = build_backbone(BackboneConfig("vgg16", input_size=64, width=0.125))
    net.eval()
    df = bb.describe(net)
    assert list(df.columns) == ["name", "output_shape", "parameters", "trainable"]
    assert list(df["output_shape"]) == [
        (8, 32, 32),
        (16, 16, 16),
        (32, 8, 8),
        (64, 4, 4),
        (64, 2, 2),
        (256,),
        (512,),
        (512,),
        (512,),
        (3,),
    ]
    assert df["parameters"].sum() == n_params(net)
    assert df.loc[df["name"] == "pool", "parameters"].item() == 0
    assert not net.training  # mode restored


def test_lazy_import_from_the_package():
    assert hw.regression.backbones.build_backbone is build_backbone
