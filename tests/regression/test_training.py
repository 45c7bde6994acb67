"""The training loop of hri_workbench.regression.training, on tiny models and 8×8 images."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import torch
import torch.nn.functional as F
from torch import nn

from hri_workbench.regression import training as tr
from hri_workbench.regression.training import (
    OPTIMIZERS,
    TrainConfig,
    evaluate_mse,
    fit,
    images_to_tensor,
    predict,
    weighted_l2,
)

QUIET = TrainConfig(progress=False, lr=1e-2, batch_size=32, max_epochs=5)


def make_images(n: int, seed: int) -> np.ndarray:
    """uint8 (n, 8, 8, 3): a random brightness per image and channel, plus pixel noise."""
    rng = np.random.default_rng(seed)
    base = rng.uniform(40, 215, size=(n, 1, 1, 3))
    noise = rng.normal(0, 20, size=(n, 8, 8, 3))
    return np.clip(base + noise, 0, 255).astype(np.uint8)


def learnable(n: int = 256, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Targets a linear function of the channel means of the (normalised) image."""
    images = make_images(n, seed)
    means = images_to_tensor(images).mean(dim=(2, 3)).numpy()
    targets = np.stack([means[:, 0], means[:, 1] - means[:, 2]], axis=1).astype(np.float32)
    return images, targets


def tiny_model(seed: int = 0, d: int = 2) -> nn.Sequential:
    torch.manual_seed(seed)
    return nn.Sequential(nn.Conv2d(3, 4, 3), nn.Flatten(), nn.Linear(4 * 6 * 6, d))


def params(model: nn.Module) -> list[torch.Tensor]:
    return [p.detach().clone() for p in model.parameters()]


# --- weighted_l2 -----------------------------------------------------------------------------


def test_unit_weights_give_exactly_mse_loss():
    torch.manual_seed(0)
    pred, target = torch.randn(129, 3), torch.randn(129, 3)
    expected = F.mse_loss(pred, target)
    assert torch.equal(weighted_l2(pred, target), expected)
    assert torch.equal(weighted_l2(pred, target, torch.ones(129)), expected)
    assert torch.equal(weighted_l2(pred, target, torch.ones(129, 3)), expected)


def test_per_sample_weights_equal_per_component_weights_repeated():
    torch.manual_seed(1)
    pred, target, w = torch.randn(50, 4), torch.randn(50, 4), torch.rand(50)
    assert torch.equal(
        weighted_l2(pred, target, w), weighted_l2(pred, target, w[:, None].expand(50, 4))
    )
    manual = (w[:, None] * (pred - target) ** 2).sum() / (50 * 4)
    torch.testing.assert_close(weighted_l2(pred, target, w), manual)


def test_zero_weight_removes_a_sample():
    torch.manual_seed(2)
    n, k = 20, 7
    x, y = torch.randn(n, 5), torch.randn(n, 2)
    model = nn.Linear(5, 2)

    def grads(loss):
        model.zero_grad()
        loss.backward()
        return [p.grad.clone() for p in model.parameters()]

    w = torch.ones(n)
    w[k] = 0.0
    with_zero = grads(weighted_l2(model(x), y, w))
    keep = torch.arange(n) != k
    dropped = grads(weighted_l2(model(x[keep]), y[keep]))
    # Both are means over their own N·D: the zero-weighted one divides by N instead of N − 1.
    for g0, g1 in zip(with_zero, dropped, strict=True):
        torch.testing.assert_close(g0 * n / (n - 1), g1)


def test_weighted_l2_shape_errors_name_the_shapes():
    with pytest.raises(ValueError, match=r"\(4, 2\).*\(4, 3\)"):
        weighted_l2(torch.zeros(4, 2), torch.zeros(4, 3))
    with pytest.raises(ValueError, match=r"\(3,\)"):
        weighted_l2(torch.zeros(4, 2), torch.zeros(4, 2), torch.ones(3))


# --- images_to_tensor ------------------------------------------------------------------------


def test_images_to_tensor_layout_and_scale():
    images = np.zeros((2, 3, 5, 3), dtype=np.uint8)
    images[0, 1, 4, 2] = 255
    x = images_to_tensor(images)
    assert x.dtype == torch.float32 and x.shape == (2, 3, 3, 5)
    assert x[0, 2, 1, 4] == pytest.approx(2.0) and x[1].max() == pytest.approx(-2.0)
    assert float(images_to_tensor(np.full((1, 1, 1, 1), 128, np.uint8))) == pytest.approx(
        (128 / 255 - tr.PIXEL_MEAN) / tr.PIXEL_STD, abs=1e-6
    )
    prepared = torch.randn(2, 3, 4, 4)
    assert images_to_tensor(prepared) is prepared


@pytest.mark.parametrize(
    ("bad", "match"),
    [
        (np.zeros((2, 4, 4, 3), np.float32), "float32"),
        (np.zeros((4, 4, 3), np.uint8), r"\(4, 4, 3\)"),
        (torch.zeros(2, 3, 4, 4, dtype=torch.uint8), "torch.uint8"),
        ([[0, 1]], "list"),
    ],
)
def test_images_to_tensor_rejects(bad, match):
    with pytest.raises(ValueError, match=match):
        images_to_tensor(bad)


# --- TrainConfig -----------------------------------------------------------------------------


def test_config_defaults_are_the_thesis_values():
    c = TrainConfig()
    assert (c.optimizer, c.lr, c.batch_size, c.patience) == ("adam", 1e-4, 128, 5)
    assert c.lr_decay is None and c.mirror is False


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("lr", 0.0),
        ("batch_size", 0),
        ("max_epochs", 2.5),
        ("patience", 0),
        ("momentum", 1.0),
        ("weight_decay", -1.0),
        ("lr_decay", 1.5),
        ("lr_decay_every", 0),
        ("mirror", 1),
        ("seed", -1),
    ],
)
def test_config_rejects_bad_values(field, value):
    with pytest.raises(ValueError, match=field):
        TrainConfig(**{field: value})


def test_unknown_optimizer_is_named():
    with pytest.raises(ValueError, match="lbfgs"):
        TrainConfig(optimizer="lbfgs")


# --- fit -------------------------------------------------------------------------------------


def test_training_loss_decreases():
    model = tiny_model()
    h = fit(model, learnable(), config=dataclasses.replace(QUIET, max_epochs=10))
    losses = [e["train_loss"] for e in h.epochs]
    assert len(losses) == 10 and losses[-1] < 0.3 * losses[0]
    assert all(math.isnan(e["val_loss"]) for e in h.epochs)
    assert h.best_epoch == 10 and not h.stopped_early and h.total_seconds > 0
    assert not model.training


def test_early_stopping_restores_the_best_epoch():
    rng = np.random.default_rng(5)
    val = (make_images(128, seed=9), rng.normal(0, 3, size=(128, 2)).astype(np.float32))
    model = tiny_model()
    config = dataclasses.replace(QUIET, max_epochs=40, patience=2)
    h = fit(model, learnable(), val, config)
    val_losses = [e["val_loss"] for e in h.epochs]
    assert h.stopped_early and len(h.epochs) < config.max_epochs
    assert h.best_epoch == int(np.argmin(val_losses)) + 1 < len(h.epochs)  # a real restore
    assert evaluate_mse(model, val, batch_size=config.batch_size) == min(val_losses)
    assert h.best_val_loss == min(val_losses)
    # ... and it is the unweighted MSE, as predict + numpy compute it
    assert np.mean((predict(model, val[0]) - val[1]) ** 2) == pytest.approx(min(val_losses))


def test_same_seed_same_history_and_weights():
    data = learnable()
    weights = np.random.default_rng(3).uniform(0, 1, size=256)
    config = dataclasses.replace(QUIET, max_epochs=3, mirror=True)
    runs = []
    for _ in range(2):
        model = tiny_model(seed=4)
        h = fit(
            model,
            data,
            (data[0][:64], data[1][:64]),
            config,
            sample_weights=weights,
            mirror_targets=lambda t: -t,
        )
        keys = ("epoch", "train_loss", "val_loss", "lr")
        runs.append(([{k: e[k] for k in keys} for e in h.epochs], params(model)))
    assert runs[0][0] == runs[1][0]
    assert all(torch.equal(a, b) for a, b in zip(runs[0][1], runs[1][1], strict=True))


def test_frozen_parameters_do_not_change():
    model = tiny_model()
    for p in model[0].parameters():
        p.requires_grad_(False)
    before = params(model)
    fit(model, learnable(), config=dataclasses.replace(QUIET, max_epochs=2, weight_decay=0.1))
    after = params(model)
    assert torch.equal(before[0], after[0]) and torch.equal(before[1], after[1])
    assert not torch.equal(before[2], after[2])


def test_no_trainable_parameter_raises():
    model = tiny_model().requires_grad_(False)
    with pytest.raises(ValueError, match="requires_grad"):
        fit(model, learnable(), config=QUIET)


class Recorder(nn.Module):
    """Wraps a model and records the inputs it sees in train mode."""

    def __init__(self, inner: nn.Module):
        super().__init__()
        self.inner, self.inputs = inner, []

    def forward(self, x):
        if self.training:
            self.inputs.append(x.detach().clone())
        return self.inner(x)


def test_mirroring_flips_about_half_and_moves_targets_and_weights():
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

    model = Recorder(tiny_model())
    config = dataclasses.replace(QUIET, max_epochs=1, mirror=True, lr=1e-6)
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


def test_no_mirroring_by_default():
    images = make_images(64, seed=2)
    model = Recorder(tiny_model())
    targets = np.arange(64, dtype=np.float32)[:, None].repeat(2, axis=1)
    seen = []
    fit(
        model,
        (images, targets),
        config=dataclasses.replace(QUIET, max_epochs=1),
        loss=lambda p, t, w: seen.append(t[:, 0].long()) or weighted_l2(p, t),
    )
    assert torch.equal(torch.cat(model.inputs), images_to_tensor(images[torch.cat(seen).numpy()]))


def test_mirror_without_mirror_targets_raises():
    with pytest.raises(ValueError, match="mirror_targets"):
        fit(tiny_model(), learnable(), config=dataclasses.replace(QUIET, mirror=True))


@pytest.mark.parametrize("name", OPTIMIZERS)
def test_each_optimizer_runs_one_epoch(name):
    model = tiny_model()
    before = params(model)
    h = fit(model, learnable(64), config=dataclasses.replace(QUIET, optimizer=name, max_epochs=1))
    assert len(h.epochs) == 1 and math.isfinite(h.epochs[0]["train_loss"])
    assert not all(torch.equal(a, b) for a, b in zip(before, params(model), strict=True))


def test_lr_decay_and_epoch_hook():
    calls = []
    model = tiny_model()
    config = dataclasses.replace(QUIET, lr=0.01, lr_decay=0.5, lr_decay_every=2, optimizer="sgd")
    h = fit(
        model,
        learnable(64),
        config=config,
        on_epoch_start=lambda epoch, m: calls.append((epoch, m is model)),
    )
    assert [e["lr"] for e in h.epochs] == pytest.approx([0.01, 0.01, 0.005, 0.005, 0.0025])
    assert calls == [(e, True) for e in range(1, 6)]


def test_custom_loss_receives_the_weights():
    seen = []
    images, targets = learnable(64)

    def loss(pred, target, w):
        seen.append(w)
        return weighted_l2(pred, target, w)

    fit(tiny_model(), (images, targets), config=QUIET, loss=loss, sample_weights=np.ones(64))
    assert len(seen) == 5 * 2 and all(w.shape == (32,) for w in seen)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"sample_weights": np.ones(10)}, r"\(10,\)"),
        ({"sample_weights": -np.ones(64)}, "non-negative"),
        ({"loss": lambda p, t, w: (p - t) ** 2}, "scalar"),
    ],
)
def test_fit_rejects_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        fit(tiny_model(), learnable(64), config=QUIET, **kwargs)


def test_fit_rejects_bad_data():
    images, targets = learnable(64)
    with pytest.raises(ValueError, match=r"\(63, 2\)"):
        fit(tiny_model(), (images, targets[:63]), config=QUIET)
    with pytest.raises(ValueError, match="reshape"):
        fit(tiny_model(d=1), (images, targets[:, 0]), config=QUIET)
    with pytest.raises(ValueError, match="pair"):
        fit(tiny_model(), images, config=QUIET)


def test_float_tensor_input_is_used_as_is():
    images, targets = learnable(64)
    x = images_to_tensor(images)
    h1 = fit(m1 := tiny_model(), (images, targets), config=QUIET)
    h2 = fit(m2 := tiny_model(), (x, torch.as_tensor(targets)), config=QUIET)
    assert [e["train_loss"] for e in h1.epochs] == [e["train_loss"] for e in h2.epochs]
    assert all(torch.equal(a, b) for a, b in zip(params(m1), params(m2), strict=True))


def test_predict_and_history_frame_and_plot():
    images, targets = learnable(70)
    model = tiny_model()
    h = fit(model, (images, targets), (images, targets), QUIET)
    model.train()
    pred = predict(model, images, batch_size=16)
    assert model.training  # mode restored
    model.eval()
    with torch.no_grad():
        expected = model(images_to_tensor(images)).numpy()
    assert pred.shape == (70, 2) and pred.dtype == np.float32
    np.testing.assert_allclose(pred, expected, rtol=1e-5, atol=1e-6)

    frame = h.to_frame()
    assert list(frame.columns) == ["train_loss", "val_loss", "lr", "seconds", "samples_per_second"]
    assert frame.index.name == "epoch" and len(frame) == len(h.epochs)
    assert (frame["samples_per_second"] > 0).all()

    from matplotlib.figure import Figure

    ax = h.plot(Figure().add_subplot())
    assert len(ax.lines) == 3  # train, validation, kept weights


def test_non_finite_loss_raises_before_the_step():
    model = tiny_model()
    before = params(model)
    with pytest.raises(FloatingPointError, match="epoch 1"):
        fit(model, learnable(64), config=QUIET, loss=lambda p, t, w: weighted_l2(p, t) * math.inf)
    assert all(torch.equal(a, b) for a, b in zip(before, params(model), strict=True))


def test_a_last_batch_of_one_sample_joins_the_one_before():
    import torch.nn as nn

    from hri_workbench.regression.training import TrainConfig, fit

    torch.manual_seed(0)
    model = nn.Sequential(nn.Flatten(), nn.Linear(3 * 4 * 4, 4), nn.BatchNorm1d(4), nn.Linear(4, 1))
    images = torch.randn(9, 3, 4, 4)  # batches of 4: 4, 4 and a lonely 1
    history = fit(
        model,
        (images, torch.randn(9, 1)),
        config=TrainConfig(batch_size=4, max_epochs=2, progress=False),
    )
    assert len(history.epochs) == 2
