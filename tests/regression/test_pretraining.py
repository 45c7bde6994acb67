"""Classification pretraining on rendered identities, our stand-in for ImageNet (§4.5)."""

from __future__ import annotations

import dataclasses

import pytest
import torch

import hri_workbench as hw
from hri_workbench.regression import pretraining
from hri_workbench.regression.backbones import build_backbone
from hri_workbench.regression.pretraining import PretrainConfig, load_pretrained

TINY_PRETEXT = PretrainConfig(n_images=48, n_identities=4, epochs=1, batch_size=16)


def test_pretraining_runs_is_cached_and_loads_the_trunk_only(monkeypatch, tiny_plain_backbone):
    first = pretraining.pretrain_classification(
        tiny_plain_backbone, TINY_PRETEXT, image_size=32, progress=False
    )
    assert list(first.history.columns) == [
        "epoch",
        "loss",
        "train_accuracy",
        "val_accuracy",
        "seconds",
    ]
    assert 0.0 <= first.accuracy <= 1.0
    assert not any(k.startswith(("reg.", "bn.")) for k in first.state_dict)

    monkeypatch.setattr(pretraining, "render_heads", lambda *a, **k: pytest.fail("not cached"))
    second = pretraining.pretrain_classification(
        tiny_plain_backbone, TINY_PRETEXT, image_size=32, progress=False
    )
    assert second.path == first.path
    for k, v in first.state_dict.items():
        assert torch.equal(second.state_dict[k], v)

    net = build_backbone(tiny_plain_backbone)
    reg_before = net.reg.weight.clone()
    taken = load_pretrained(net, first.state_dict)
    assert taken and all(not k.startswith(("reg.", "bn.")) for k in taken)
    assert torch.equal(net.cb1[0].weight, first.state_dict["cb1.0.weight"])
    assert torch.equal(net.reg.weight, reg_before)


def test_pretrained_backbone_follows_the_regression_sizes():
    sizes = dataclasses.replace(
        hw.profile("ci").regression,
        image_size=32,
        pretrain_images=48,
        pretrain_identities=4,
        pretrain_epochs=1,
    )
    backbone, result = pretraining.pretrained_backbone(sizes, progress=False)
    assert (backbone.arch, backbone.width) == (sizes.arch, sizes.width)
    assert backbone.conv_batch_norm == sizes.conv_batch_norm
    pretext = PretrainConfig(n_images=48, n_identities=4, epochs=1)
    again = pretraining.pretrain_classification(backbone, pretext, image_size=32, progress=False)
    assert again.path == result.path  # the same cached pretraining


def test_pretrained_weights_of_another_network_are_refused(tiny_plain_backbone):
    state = {"cb1.0.weight": torch.zeros(1, 1, 1, 1)}
    with pytest.raises(ValueError, match="none of the pretrained tensors"):
        load_pretrained(build_backbone(tiny_plain_backbone), state)
