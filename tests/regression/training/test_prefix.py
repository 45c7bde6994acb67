"""The frozen prefix computed once (training.prefix_features) changes the speed, not the result."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch

from hri_workbench.data.faces import pose_mirror_targets
from hri_workbench.regression.backbones import BackboneConfig, build_backbone
from hri_workbench.regression.training import (
    PrefixFeatures,
    TrainConfig,
    fit,
    images_to_tensor,
    predict,
    prefix_features,
)


def net(seed: int = 0, finetune_from: str = "CB4", arch: str = "vgg16"):
    torch.manual_seed(seed)
    cfg = BackboneConfig(
        arch=arch, width=0.0625, input_size=32, output_dim=3, finetune_from=finetune_from
    )
    return build_backbone(cfg)


def targets(n: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).normal(size=(n, 3)).astype(np.float32)


@pytest.mark.parametrize("arch", ["vgg16", "resnet50"])
def test_forward_from_prefix_equals_forward(arch):
    m = net(arch=arch, finetune_from="CB3").eval()
    x = torch.randn(5, 3, 32, 32)
    with torch.no_grad():
        h = m.prefix_forward(x)
        torch.testing.assert_close(m.forward_from_prefix(h), m(x))
        torch.testing.assert_close(m.features_from_prefix(h), m.features(x))
    assert m.has_frozen_prefix and not net(finetune_from="CB1").has_frozen_prefix


def test_prefix_features_shapes_mirror_and_budget(random_images):
    m = net()
    X = random_images(10, 0)
    pre = prefix_features(m, X, mirror=True, batch_size=4)
    assert len(pre) == 10 and pre.mirrored.shape == pre.features.shape
    flipped = torch.from_numpy(X[:, :, ::-1].copy())
    with torch.no_grad():
        torch.testing.assert_close(
            pre.mirrored, m.prefix_forward(images_to_tensor(flipped.numpy()))
        )
    assert prefix_features(m, X, max_bytes=pre.nbytes // 2 - 1) is None  # over the budget
    assert prefix_features(net(finetune_from="CB1"), X) is None  # nothing frozen


def _relative_error(a: torch.Tensor, b: torch.Tensor) -> float:
    """‖a − b‖ / ‖b‖ in float64 (0 when both are 0)."""
    a, b = a.detach().double(), b.detach().double()
    scale = float(torch.linalg.vector_norm(b))
    error = float(torch.linalg.vector_norm(a - b))
    return error / scale if scale else error


@pytest.mark.parametrize("mirror", [False, True])
def test_fit_on_cached_prefix_gives_the_same_model(mirror, random_images):
    # The cached path computes the frozen blocks once for the whole set, the plain path once per
    # mini-batch: convolutions over another batch size round differently in float32 (the last
    # bit, ~1e-7 relative), so the two paths are equal up to rounding, not bit for bit. What
    # must agree is the model they train: every tensor, the validation losses and the
    # predictions to 1e-4 relative (norm-wise), three orders of magnitude above what nine Adam
    # steps make of float32 rounding, and far below any real difference between the paths (a
    # wrong or stale prefix changes the losses in their first digits). An element-wise
    # tolerance on the weights was fragile: elements near 0 differed by 1e-5 on other CPUs.
    X, y, Xv, yv = random_images(48, 1), targets(48, 1), random_images(16, 2), targets(16, 2)
    cfg = TrainConfig(batch_size=16, max_epochs=3, patience=2, mirror=mirror, progress=False)
    runs = {}
    for mb in (0.0, 64.0):
        m = net(seed=3)
        hist = fit(
            m,
            (X, y),
            (Xv, yv),
            dataclasses.replace(cfg, prefix_cache_mb=mb),
            mirror_targets=pose_mirror_targets if mirror else None,
        )
        runs[mb] = (m, hist)
    (a, ha), (b, hb) = runs[0.0], runs[64.0]
    assert not ha.prefix_cached and hb.prefix_cached
    assert len(ha.epochs) == len(hb.epochs) and ha.best_epoch == hb.best_epoch
    np.testing.assert_allclose(
        [e["val_loss"] for e in ha.epochs], [e["val_loss"] for e in hb.epochs], rtol=1e-4
    )
    for (name, pa), pb in zip(a.state_dict().items(), b.state_dict().values(), strict=True):
        if not pa.is_floating_point():  # BN's batch counters
            assert torch.equal(pa, pb), name
            continue
        assert _relative_error(pa, pb) < 1e-4, name
    pred_a, pred_b = predict(a, Xv), predict(b, Xv)
    assert _relative_error(torch.from_numpy(pred_a), torch.from_numpy(pred_b)) < 1e-4


def test_predict_accepts_prefix_features_and_mirroring_needs_them_mirrored(random_images):
    m = net().eval()
    X = random_images(6, 4)
    pre = prefix_features(m, X)
    np.testing.assert_allclose(predict(m, pre), predict(m, X), rtol=1e-5, atol=1e-6)
    with pytest.raises(ValueError, match="mirrored"):
        fit(
            m,
            (pre, targets(6, 0)),
            None,
            TrainConfig(mirror=True, max_epochs=1, progress=False),
            mirror_targets=pose_mirror_targets,
        )
    with pytest.raises(ValueError, match="shape"):
        PrefixFeatures(torch.zeros(3, 2), torch.zeros(2, 2))
    with pytest.raises(ValueError, match="prefix_cache_mb"):
        TrainConfig(prefix_cache_mb=-1)
