"""Hand-written VGG-16 / ResNet-50 topologies and the chapter 6 variants (thesis §6.2.1, §6.5)."""

from __future__ import annotations

import dataclasses
import itertools

import pytest
import torch
from torch import nn

from hri_workbench.regression import backbones as bb
from hri_workbench.regression.backbones import BackboneConfig, build_backbone

SMALL = {"width": 0.125, "input_size": 32}
N = 2


@pytest.fixture(autouse=True, scope="module")
def _one_thread():
    # The networks here are tiny: one intra-op thread is faster and steadier on a busy machine.
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


# --------------------------------------------------------------------------------------------
# The valid variants, written out from the rules of §6.5 (independently of the module's checks)
# --------------------------------------------------------------------------------------------


def _valid_variants() -> list[dict]:
    out = []
    for rl in ("CB5", "FC1", "FC2"):
        poolings = ("flatten",) if rl == "CB5" else ("flatten", "gap", "gmp")
        bns = ("BN", "none", "BNB") if rl == "FC2" else ("BN", "none")
        dos = {"CB5": ("00",), "FC1": ("00", "10"), "FC2": ("00", "10", "01", "11")}[rl]
        for pl, bn, do in itertools.product(poolings, bns, dos):
            out.append(dict(arch="vgg16", regress_from=rl, pooling=pl, batch_norm=bn, dropout=do))
    for rl in ("CB5", "GAP"):
        poolings = ("flatten",) if rl == "CB5" else ("flatten", "gap", "gmp")
        for pl, bn in itertools.product(poolings, ("BN", "none")):
            out.append(
                dict(arch="resnet50", regress_from=rl, pooling=pl, batch_norm=bn, dropout="00")
            )
    return out


VALID = _valid_variants()


def _id(v: dict) -> str:
    return "-".join(str(v[k]) for k in ("arch", "regress_from", "pooling", "batch_norm", "dropout"))


def _expected_feature_dim(v: dict, width: float, size: int) -> int:
    side = size // 32
    if v["arch"] == "vgg16":
        c5 = max(1, round(512 * width))
        if v["regress_from"] == "CB5":
            return c5 * side * side
        return max(1, round(4096 * width))
    c5 = max(1, round(512 * width)) * 4
    return c5 * side * side if v["pooling"] == "flatten" else c5


@pytest.mark.parametrize("variant", VALID, ids=_id)
def test_every_variant_has_the_right_shapes(variant):
    torch.manual_seed(0)
    cfg = BackboneConfig(output_dim=3, **SMALL, **variant)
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


def test_explicit_values_are_accepted_exactly_when_valid():
    valid = {tuple(sorted(v.items())) for v in VALID}
    for arch, rl, pl, bn, do in itertools.product(
        bb.ARCHS,
        ("CB5", "FC1", "FC2", "GAP"),
        ("flatten", "gap", "gmp"),
        ("BN", "none", "BNB"),
        ("00", "10", "01", "11"),
    ):
        v = dict(arch=arch, regress_from=rl, pooling=pl, batch_norm=bn, dropout=do)
        if tuple(sorted(v.items())) in valid:
            BackboneConfig(**v)
        else:
            with pytest.raises(ValueError):
                BackboneConfig(**v)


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


def test_vgg_bn_variant_and_in_channels():
    net = build_backbone(BackboneConfig(conv_batch_norm=True, in_channels=1, **SMALL))
    n_bn2d = sum(isinstance(m, nn.BatchNorm2d) for m in net.modules())
    assert n_bn2d == 13
    assert net(torch.randn(N, 1, 32, 32)).shape == (N, 3)
    plain = build_backbone(BackboneConfig(**SMALL))
    assert not any(isinstance(m, nn.BatchNorm2d) for m in plain.modules())


# --------------------------------------------------------------------------------------------
# Defaults: the baselines of Table 6.1
# --------------------------------------------------------------------------------------------


def test_defaults_are_the_table_6_1_baselines():
    vgg = BackboneConfig("vgg16").resolved()
    assert (vgg.batch_norm, vgg.finetune_from, vgg.dropout, vgg.regress_from, vgg.pooling) == (
        "BN",
        "CB5",
        "10",
        "FC2",
        "flatten",
    )
    res = BackboneConfig("resnet50").resolved()
    assert (res.batch_norm, res.finetune_from, res.dropout, res.regress_from, res.pooling) == (
        "none",
        "CB3",
        "00",
        "GAP",
        "gap",
    )
    assert BackboneConfig().arch == "vgg16" and BackboneConfig().input_size == 224
    assert BackboneConfig().dropout_rate == 0.5
    # None adapts to the layers that regress_from builds, so one choice can vary at a time.
    base = BackboneConfig("vgg16")
    assert dataclasses.replace(base, regress_from="CB5").resolved().dropout == "00"
    assert dataclasses.replace(base, regress_from="FC1").resolved().dropout == "10"
    res_cb5 = dataclasses.replace(BackboneConfig("resnet50"), regress_from="CB5").resolved()
    assert res_cb5.pooling == "flatten"
    assert BackboneConfig("vgg16").resolved().resolved() == BackboneConfig("vgg16").resolved()


def test_baseline_dropout_rate_is_used():
    net = build_backbone(BackboneConfig(dropout="11", dropout_rate=0.3, **SMALL))
    assert [m.p for m in net.modules() if isinstance(m, nn.Dropout)] == [0.3, 0.3]


# --------------------------------------------------------------------------------------------
# Fine-tuning depth (§6.5.3)
# --------------------------------------------------------------------------------------------

FREEZE_CASES = [("vgg16", ft) for ft in ("CB1", "CB2", "CB3", "CB4", "CB5", "FC1")] + [
    ("resnet50", ft) for ft in ("CB1", "CB2", "CB3", "CB4", "CB5")
]


@pytest.mark.parametrize(("arch", "ft"), FREEZE_CASES, ids=[f"{a}-{f}" for a, f in FREEZE_CASES])
def test_freezing(arch, ft):
    torch.manual_seed(0)
    # BN before REG and dropout "11" make the eval/train modes observable.
    extra = {"dropout": "11"} if arch == "vgg16" else {}
    net = build_backbone(
        BackboneConfig(
            arch, finetune_from=ft, batch_norm="BN", conv_batch_norm=False, **SMALL, **extra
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


def test_frozen_batch_norm_statistics_do_not_move():
    net = build_backbone(BackboneConfig("resnet50", finetune_from="CB3", **SMALL))
    before = {k: v.clone() for k, v in net.cb1.state_dict().items()}
    after_cb3 = net.cb3[0].bn1.running_mean.clone()
    net.train()
    net(torch.randn(4, 3, 32, 32))
    for k, v in net.cb1.state_dict().items():
        assert torch.equal(v, before[k]), k
    assert not torch.equal(net.cb3[0].bn1.running_mean, after_cb3)  # trained block moves


def test_cb1_trains_everything():
    net = build_backbone(BackboneConfig("vgg16", finetune_from="CB1", **SMALL))
    assert net.frozen_blocks() == []
    assert len(net.trainable_parameters()) == len(list(net.parameters()))


# --------------------------------------------------------------------------------------------
# Invalid configurations and inputs
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"arch": "resnet50", "dropout": "11"}, "dropout"),
        ({"arch": "resnet50", "dropout": "10"}, "dropout"),
        ({"arch": "resnet50", "batch_norm": "BNB"}, "batch_norm"),
        ({"arch": "resnet50", "regress_from": "FC1"}, "regress_from"),
        ({"arch": "resnet50", "regress_from": "FC2"}, "regress_from"),
        ({"arch": "resnet50", "finetune_from": "FC1"}, "finetune_from"),
        ({"arch": "resnet50", "conv_batch_norm": True}, "conv_batch_norm"),
        ({"arch": "resnet50", "regress_from": "CB5", "pooling": "gap"}, "pooling"),
        ({"arch": "vgg16", "regress_from": "GAP"}, "regress_from"),
        ({"arch": "vgg16", "regress_from": "FC1", "batch_norm": "BNB"}, "batch_norm"),
        ({"arch": "vgg16", "regress_from": "CB5", "batch_norm": "BNB"}, "batch_norm"),
        ({"arch": "vgg16", "regress_from": "FC1", "dropout": "01"}, "dropout"),
        ({"arch": "vgg16", "regress_from": "CB5", "dropout": "10"}, "dropout"),
        ({"arch": "vgg16", "regress_from": "CB5", "pooling": "gmp"}, "pooling"),
        ({"arch": "vgg16", "regress_from": "CB5", "finetune_from": "FC1"}, "finetune_from"),
        ({"arch": "vgg16", "finetune_from": "FC2"}, "finetune_from"),
        ({"arch": "vgg16", "dropout": "2"}, "dropout"),
        ({"arch": "vgg16", "pooling": "avg"}, "pooling"),
        ({"arch": "vgg16", "batch_norm": "bn"}, "batch_norm"),
        ({"arch": "vgg19"}, "arch"),
        ({"input_size": 50}, "input_size"),
        ({"input_size": 16}, "input_size"),
        ({"input_size": 224.0}, "input_size"),
        ({"output_dim": 0}, "output_dim"),
        ({"output_dim": True}, "output_dim"),
        ({"in_channels": 0}, "in_channels"),
        ({"width": 0}, "width"),
        ({"width": -0.5}, "width"),
        ({"width": float("nan")}, "width"),
        ({"dropout_rate": 1.0}, "dropout_rate"),
        ({"conv_batch_norm": 1}, "conv_batch_norm"),
    ],
    ids=lambda v: v if isinstance(v, str) else "-".join(f"{k}={v[k]}" for k in v),
)
def test_invalid_configs_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field) as info:
        BackboneConfig(**kwargs)
    bad = next(iter(v for k, v in kwargs.items() if k == field))
    assert repr(bad) in str(info.value)


def test_invalid_value_message_lists_the_allowed_values():
    with pytest.raises(ValueError) as info:
        BackboneConfig("resnet50", regress_from="FC1")
    msg = str(info.value)
    assert "'CB5'" in msg and "'GAP'" in msg and "'FC1'" in msg


@pytest.mark.parametrize(
    "shape", [(2, 3, 64, 64), (2, 1, 32, 32), (3, 32, 32), (2, 3, 32, 64)], ids=str
)
def test_wrong_input_shape(shape):
    net = build_backbone(BackboneConfig("resnet50", **SMALL))
    with pytest.raises(ValueError) as info:
        net(torch.zeros(shape))
    assert "(N, 3, 32, 32)" in str(info.value) and str(tuple(shape)) in str(info.value)
    with pytest.raises(ValueError):
        net.features(torch.zeros(shape))


def test_integer_input_is_refused():
    net = build_backbone(BackboneConfig(**SMALL))
    with pytest.raises(TypeError, match="floating"):
        net(torch.zeros(2, 3, 32, 32, dtype=torch.uint8))


# --------------------------------------------------------------------------------------------
# Real-size topologies: torchvision's parameter counts (built on the meta device)
# --------------------------------------------------------------------------------------------


def _n_params(net: nn.Module) -> int:
    return sum(p.numel() for p in net.parameters())


def test_vgg16_has_torchvision_parameter_count():
    with torch.device("meta"):
        net = build_backbone(
            BackboneConfig("vgg16", output_dim=1000, regress_from="FC2", batch_norm="none")
        )
    assert next(net.parameters()).is_meta
    assert _n_params(net) == 138_357_544
    assert net.fc1.linear.in_features == 7 * 7 * 512 and net.feature_dim == 4096
    with torch.device("meta"):
        bn = build_backbone(BackboneConfig("vgg16", output_dim=1000, conv_batch_norm=True))
    # torchvision's vgg16_bn (138,365,992) plus the BatchNorm1d before REG (2 x 4096).
    assert _n_params(bn) == 138_365_992 + 2 * 4096


def test_resnet50_has_torchvision_parameter_count():
    with torch.device("meta"):
        net = build_backbone(BackboneConfig("resnet50", output_dim=1000, batch_norm="none"))
    assert _n_params(net) == 25_557_032
    assert net.feature_dim == 2048
    assert [len(getattr(net, f"cb{i}")) for i in range(2, 6)] == [3, 4, 6, 3]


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


def test_describe_small_vgg():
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
    assert df["parameters"].sum() == _n_params(net)
    assert df.loc[df["name"] == "pool", "parameters"].item() == 0
    assert not net.training  # mode restored


# --------------------------------------------------------------------------------------------
# Optional ImageNet weights: the key mapping, against torchvision's names and shapes
# --------------------------------------------------------------------------------------------


def _tv_bn(prefix: str, c: int) -> dict[str, tuple[int, ...]]:
    return {
        f"{prefix}.weight": (c,),
        f"{prefix}.bias": (c,),
        f"{prefix}.running_mean": (c,),
        f"{prefix}.running_var": (c,),
        f"{prefix}.num_batches_tracked": (),
    }


def _tv_vgg16_shapes(batch_norm: bool) -> dict[str, tuple[int, ...]]:
    """Keys and shapes of torchvision's vgg16 / vgg16_bn state dict (written out by hand)."""
    cfg = [64, 64, "M", 128, 128, "M", 256, 256, 256, "M", 512, 512, 512, "M", 512, 512, 512, "M"]
    shapes: dict[str, tuple[int, ...]] = {}
    i, cin = 0, 3
    for v in cfg:
        if v == "M":
            i += 1
            continue
        shapes[f"features.{i}.weight"] = (v, cin, 3, 3)
        shapes[f"features.{i}.bias"] = (v,)
        if batch_norm:
            shapes.update(_tv_bn(f"features.{i + 1}", v))
            i += 3
        else:
            i += 2
        cin = v
    for idx, (o, n) in {0: (4096, 25088), 3: (4096, 4096), 6: (1000, 4096)}.items():
        shapes[f"classifier.{idx}.weight"] = (o, n)
        shapes[f"classifier.{idx}.bias"] = (o,)
    return shapes


def _tv_resnet50_shapes() -> dict[str, tuple[int, ...]]:
    """Keys and shapes of torchvision's resnet50 state dict (written out by hand)."""
    shapes: dict[str, tuple[int, ...]] = {"conv1.weight": (64, 3, 7, 7), **_tv_bn("bn1", 64)}
    cin = 64
    for layer, (planes, blocks) in enumerate([(64, 3), (128, 4), (256, 6), (512, 3)], start=1):
        for b in range(blocks):
            p = f"layer{layer}.{b}"
            shapes[f"{p}.conv1.weight"] = (planes, cin, 1, 1)
            shapes.update(_tv_bn(f"{p}.bn1", planes))
            shapes[f"{p}.conv2.weight"] = (planes, planes, 3, 3)
            shapes.update(_tv_bn(f"{p}.bn2", planes))
            shapes[f"{p}.conv3.weight"] = (planes * 4, planes, 1, 1)
            shapes.update(_tv_bn(f"{p}.bn3", planes * 4))
            if b == 0:
                shapes[f"{p}.downsample.0.weight"] = (planes * 4, cin, 1, 1)
                shapes.update(_tv_bn(f"{p}.downsample.1", planes * 4))
            cin = planes * 4
    shapes["fc.weight"] = (1000, 2048)
    shapes["fc.bias"] = (1000,)
    return shapes


def _check_mapping(net, tv_shapes, unmapped_tv_prefixes):
    mapping = bb.torchvision_key_map(net)
    ours = net.state_dict()
    assert len(set(mapping.values())) == len(mapping)
    for tv_key, key in mapping.items():
        assert tv_key in tv_shapes, tv_key
        assert tuple(ours[key].shape) == tv_shapes[tv_key], (tv_key, key)
    # Every torchvision tensor is used, except the documented ones.
    left = {k for k in tv_shapes if k not in mapping}
    assert all(k.startswith(unmapped_tv_prefixes) for k in left), sorted(left)[:5]
    # Every tensor of ours is covered, except the new regression head (and BNB's BatchNorm).
    not_covered = {k for k in ours if k not in set(mapping.values())}
    assert all(k.startswith(("bn.", "reg.", "fc2.bn.")) for k in not_covered), not_covered


@pytest.mark.parametrize("conv_bn", [False, True], ids=["vgg16", "vgg16_bn"])
@pytest.mark.parametrize("rl", ["FC2", "FC1", "CB5"])
def test_vgg_key_map_matches_torchvision(conv_bn, rl):
    with torch.device("meta"):
        net = build_backbone(BackboneConfig("vgg16", conv_batch_norm=conv_bn, regress_from=rl))
    unmapped = {"FC2": ("classifier.6.",), "FC1": ("classifier.3.", "classifier.6.")}
    unmapped["CB5"] = ("classifier.",)
    _check_mapping(net, _tv_vgg16_shapes(conv_bn), unmapped[rl])


def test_resnet_key_map_matches_torchvision():
    with torch.device("meta"):
        net = build_backbone(BackboneConfig("resnet50", batch_norm="BN", regress_from="CB5"))
    _check_mapping(net, _tv_resnet50_shapes(), ("fc.",))


@pytest.fixture
def hub_dir(tmp_path, monkeypatch):
    monkeypatch.setattr(torch.hub, "get_dir", lambda: str(tmp_path))
    (tmp_path / "checkpoints").mkdir()
    return tmp_path / "checkpoints"


def _synthetic(shapes: dict[str, tuple[int, ...]], skip=()) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(1)
    out = {}
    for k, s in shapes.items():
        if k.startswith(skip):
            continue
        if k.endswith("num_batches_tracked"):
            out[k] = torch.tensor(7)
        elif k.endswith("running_var"):
            out[k] = torch.rand(s, generator=g) + 0.5
        else:
            out[k] = torch.randn(s, generator=g)
    return out


def test_load_returns_false_without_a_file(hub_dir):
    net = build_backbone(BackboneConfig("resnet50", width=1.0, input_size=32))
    before = net.cb1.conv.weight.clone()
    assert bb.load_torchvision_weights(net) is False
    assert torch.equal(net.cb1.conv.weight, before)


def test_load_resnet50_copies_every_tensor(hub_dir):
    state = _synthetic(_tv_resnet50_shapes())
    torch.save(state, hub_dir / "resnet50-11ad3fa6.pth")
    net = build_backbone(BackboneConfig("resnet50", input_size=32, batch_norm="BN"))
    reg_before = net.reg.weight.clone()
    assert bb.load_torchvision_weights(net) is True
    ours = net.state_dict()
    for tv_key, key in bb.torchvision_key_map(net).items():
        assert torch.equal(ours[key], state[tv_key]), key
    assert torch.equal(net.cb3[2].bn2.running_var, state["layer2.2.bn2.running_var"])
    assert torch.equal(net.reg.weight, reg_before)  # REG is not ImageNet's fc
    # Freezing is left alone.
    assert not net.cb1.conv.weight.requires_grad and net.cb3[0].conv1.weight.requires_grad
    assert net(torch.randn(N, 3, 32, 32)).shape == (N, 3)


def test_load_vgg_convolutions_and_missing_tensors(hub_dir):
    # ρ(CB5) needs only the convolutions, at any input size; the file may omit the classifier
    # (a real file's 400 MB FC1 is not needed here) and old files may omit num_batches_tracked.
    state = _synthetic(_tv_vgg16_shapes(batch_norm=True), skip=("classifier.",))
    state = {k: v for k, v in state.items() if not k.endswith("num_batches_tracked")}
    torch.save(state, hub_dir / "vgg16_bn-6c64b313.pth")
    cfg = BackboneConfig("vgg16", regress_from="CB5", conv_batch_norm=True, input_size=32)
    net = build_backbone(cfg)
    # The plain-VGG file is absent: not found.
    assert (
        bb.load_torchvision_weights(build_backbone(dataclasses.replace(cfg, conv_batch_norm=False)))
        is False
    )
    assert bb.load_torchvision_weights(net) is True
    assert torch.equal(net.cb1[0].weight, state["features.0.weight"])
    assert torch.equal(net.cb5[7].running_mean, state["features.41.running_mean"])  # 3rd BN of CB5
    assert torch.equal(net.cb3[6].weight, state["features.20.weight"])
    # A file that lacks a needed tensor raises, naming it, and copies nothing.
    fresh = build_backbone(cfg)
    del state["features.40.weight"]
    torch.save(state, hub_dir / "vgg16_bn-6c64b313.pth")
    before = fresh.cb1[0].weight.clone()
    with pytest.raises(ValueError, match=r"features\.40\.weight"):
        bb.load_torchvision_weights(fresh)
    assert torch.equal(fresh.cb1[0].weight, before)
    # A wrong shape raises too.
    state["features.40.weight"] = torch.zeros(512, 512, 1, 1)
    torch.save(state, hub_dir / "vgg16_bn-6c64b313.pth")
    with pytest.raises(ValueError, match="shape"):
        bb.load_torchvision_weights(fresh)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"arch": "resnet50", "width": 0.5},
        {"arch": "vgg16", "width": 0.125, "input_size": 32},
        {"arch": "vgg16", "input_size": 256},
        {"arch": "vgg16", "pooling": "gap"},
        {"arch": "resnet50", "in_channels": 1},
    ],
    ids=["resnet-width", "vgg-width", "vgg-size", "vgg-gap", "channels"],
)
def test_load_refuses_nets_that_cannot_hold_imagenet_weights(kwargs, hub_dir):
    with torch.device("meta"):
        net = build_backbone(BackboneConfig(**kwargs))
    with pytest.raises(ValueError):
        bb.load_torchvision_weights(net)


def test_lazy_import_from_the_package():
    import hri_workbench as hw

    assert hw.regression.backbones.build_backbone is build_backbone
