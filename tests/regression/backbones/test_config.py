"""BackboneConfig: the §6.5 choices, their checks and Table 6.1's baselines."""

from __future__ import annotations

import dataclasses
import itertools

import pytest

from hri_workbench.regression import backbones as bb
from hri_workbench.regression.backbones import BackboneConfig


def test_explicit_values_are_accepted_exactly_when_valid(valid_variants):
    valid = {tuple(sorted(v.items())) for v in valid_variants}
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
