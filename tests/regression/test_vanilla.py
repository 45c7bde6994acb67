"""Pretraining on rendered identities and the vanilla deep regressor (VGG-FCL-FT, §4.5)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch

import hri_workbench as hw
from hri_workbench.regression import pretraining
from hri_workbench.regression.backbones import BackboneConfig, build_backbone
from hri_workbench.regression.pretraining import PretrainConfig, load_pretrained
from hri_workbench.regression.training import TrainConfig
from hri_workbench.regression.vanilla import DeepRegressor, mean_pose_baseline

TINY = BackboneConfig(arch="vgg16", width=0.125, input_size=32)
TINY_PRETEXT = PretrainConfig(n_images=48, n_identities=4, epochs=1, batch_size=16)


@pytest.fixture(scope="module")
def heads():
    return hw.data.faces.render_heads(
        60, n_identities=6, image_size=32, seed=2, n_workers=1, progress=False, use_cache=False
    )


def test_pretraining_runs_is_cached_and_loads_the_trunk_only(monkeypatch):
    first = pretraining.pretrain_classification(TINY, TINY_PRETEXT, image_size=32, progress=False)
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
    second = pretraining.pretrain_classification(TINY, TINY_PRETEXT, image_size=32, progress=False)
    assert second.path == first.path
    for k, v in first.state_dict.items():
        assert torch.equal(second.state_dict[k], v)

    net = build_backbone(TINY)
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


def test_pretrained_weights_of_another_network_are_refused():
    state = {"cb1.0.weight": torch.zeros(1, 1, 1, 1)}
    with pytest.raises(ValueError, match="none of the pretrained tensors"):
        load_pretrained(build_backbone(TINY), state)


def test_deep_regressor_fits_and_predicts_in_target_units(heads):
    reg = DeepRegressor(
        TINY,
        TrainConfig(max_epochs=2, batch_size=16, progress=False, mirror=True),
        mirror_targets=hw.data.faces.pose_mirror_targets,
    )
    reg.fit(heads.images[:40], heads.pose[:40], heads.images[40:], heads.pose[40:])
    pred = reg.predict(heads.images[40:])
    assert pred.shape == (20, 3) and np.isfinite(pred).all()
    np.testing.assert_allclose(reg.target_mean_, heads.pose[:40].mean(0), rtol=1e-5)
    assert len(reg.history_.epochs) == 2
    assert reg.features(heads.images[:3]).shape == (3, reg.net_.feature_dim)


def test_mirroring_of_standardised_targets_is_the_mirroring_of_the_angles(heads, monkeypatch):
    seen = {}
    from hri_workbench.regression import vanilla

    def spy_fit(net, train, val, config, sample_weights=None, mirror_targets=None):
        seen["mirror"], seen["targets"] = mirror_targets, train[1]
        return None

    monkeypatch.setattr(vanilla, "fit", spy_fit)
    reg = DeepRegressor(
        TINY, TrainConfig(progress=False), mirror_targets=hw.data.faces.pose_mirror_targets
    )
    reg.fit(heads.images, heads.pose)
    z = torch.as_tensor(seen["targets"][:5])
    mirrored = seen["mirror"](z).numpy() * reg.target_scale_ + reg.target_mean_
    expected = hw.data.faces.mirror_pose(heads.pose[:5])
    np.testing.assert_allclose(mirrored, expected, atol=1e-3)


def test_deep_regressor_input_errors(heads):
    reg = DeepRegressor(TINY)
    with pytest.raises(RuntimeError, match="not fitted"):
        reg.predict(heads.images)
    with pytest.raises(ValueError, match="uint8 images"):
        reg.fit(heads.images.astype(float), heads.pose)
    with pytest.raises(ValueError, match=r"y must have shape \(60, D\)"):
        reg.fit(heads.images, heads.pose[:10])


def test_mean_pose_baseline_predicts_the_frontal_pose():
    base = mean_pose_baseline().fit(np.zeros((4, 1)), np.ones((4, 3)))
    assert np.array_equal(base.predict(np.zeros((2, 1))), np.zeros((2, 3)))


def test_the_same_seed_gives_the_same_network_whatever_ran_before(heads):
    def fitted_weights():
        reg = DeepRegressor(TINY, TrainConfig(max_epochs=1, batch_size=16, progress=False))
        reg.fit(heads.images[:40], heads.pose[:40])
        return [p.detach().clone() for p in reg.net_.parameters()]

    first = fitted_weights()
    torch.rand(17)  # the global generator moves on; the estimator must not depend on it
    np.random.rand(3)  # noqa: NPY002
    second = fitted_weights()
    assert all(torch.equal(a, b) for a, b in zip(first, second, strict=True))
