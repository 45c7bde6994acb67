"""Optional ImageNet weights: the key mapping, against torchvision's names and shapes."""

from __future__ import annotations

import dataclasses

import pytest
import torch

from hri_workbench.regression import backbones as bb
from hri_workbench.regression.backbones import BackboneConfig, build_backbone

N = 2  # images per test batch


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
