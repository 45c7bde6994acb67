"""Augmentation by horizontal mirroring (§5.4) in the training loop."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch

from hri_workbench.regression.training import fit, images_to_tensor, weighted_l2


def test_mirroring_flips_about_half_and_moves_targets_and_weights(
    make_images, tiny_model, quiet, recorder
):
    n = 400
    images = make_images(n, seed=1)
    targets = np.stack([np.arange(n), np.zeros(n)], axis=1).astype(np.float32)
    weights = np.stack([np.arange(n), np.arange(n) + 0.5], axis=1).astype(np.float32)
    seen_by_mirror, seen_by_loss = [], []

    def mirror_targets(t):
        seen_by_mirror.append(t.shape[0])
        t[:, 1] = 1.0  # flag the flipped rows
        return t

    def loss(pred, target, w):
        seen_by_loss.append((target.clone(), w.clone()))
        return weighted_l2(pred, torch.zeros_like(pred))

    model = recorder(tiny_model())
    config = dataclasses.replace(quiet, max_epochs=1, mirror=True, lr=1e-6)
    fit(
        model,
        (images, targets),
        config=config,
        loss=loss,
        sample_weights=weights,
        mirror_targets=mirror_targets,
        mirror_weights=lambda w: w.flip(1),
    )
    x = torch.cat(model.inputs)
    t = torch.cat([t for t, _ in seen_by_loss])
    w = torch.cat([w for _, w in seen_by_loss])
    idx, flipped = t[:, 0].long(), t[:, 1] == 1
    assert sorted(idx.tolist()) == list(range(n))  # one epoch sees every sample once
    assert 0.4 < flipped.float().mean() < 0.6
    assert sum(seen_by_mirror) == int(flipped.sum())
    expected = images_to_tensor(images[idx.numpy()])
    expected[flipped] = expected[flipped].flip(-1)
    assert torch.equal(x, expected)
    assert not torch.equal(x[flipped], images_to_tensor(images[idx[flipped].numpy()]))
    # the weights travelled with their samples, and the flipped ones were permuted
    torch.testing.assert_close(w[~flipped], torch.as_tensor(weights)[idx[~flipped]])
    torch.testing.assert_close(w[flipped], torch.as_tensor(weights)[idx[flipped]].flip(1))


def test_no_mirroring_by_default(make_images, tiny_model, quiet, recorder):
    images = make_images(64, seed=2)
    model = recorder(tiny_model())
    targets = np.arange(64, dtype=np.float32)[:, None].repeat(2, axis=1)
    seen = []
    fit(
        model,
        (images, targets),
        config=dataclasses.replace(quiet, max_epochs=1),
        loss=lambda p, t, w: seen.append(t[:, 0].long()) or weighted_l2(p, t),
    )
    assert torch.equal(torch.cat(model.inputs), images_to_tensor(images[torch.cat(seen).numpy()]))


def test_mirror_without_mirror_targets_raises(learnable, tiny_model, quiet):
    with pytest.raises(ValueError, match="mirror_targets"):
        fit(tiny_model(), learnable(), config=dataclasses.replace(quiet, mirror=True))
