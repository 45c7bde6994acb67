"""The training loop ``fit`` and inference in mini-batches, on tiny models and 8×8 images."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import torch
from torch import nn

from hri_workbench.regression.training import (
    TrainConfig,
    fit,
    images_to_tensor,
    predict,
    weighted_l2,
)


def test_training_loss_decreases(learnable, tiny_model, quiet):
    model = tiny_model()
    h = fit(model, learnable(), config=dataclasses.replace(quiet, max_epochs=10))
    losses = [e["train_loss"] for e in h.epochs]
    assert len(losses) == 10 and losses[-1] < 0.3 * losses[0]
    assert all(math.isnan(e["val_loss"]) for e in h.epochs)
    assert h.best_epoch == 10 and not h.stopped_early and h.total_seconds > 0
    assert not model.training


def test_same_seed_same_history_and_weights(learnable, tiny_model, params, quiet):
    data = learnable()
    weights = np.random.default_rng(3).uniform(0, 1, size=256)
    config = dataclasses.replace(quiet, max_epochs=3, mirror=True)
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


def test_frozen_parameters_do_not_change(learnable, tiny_model, params, quiet):
    model = tiny_model()
    for p in model[0].parameters():
        p.requires_grad_(False)
    before = params(model)
    fit(model, learnable(), config=dataclasses.replace(quiet, max_epochs=2, weight_decay=0.1))
    after = params(model)
    assert torch.equal(before[0], after[0]) and torch.equal(before[1], after[1])
    assert not torch.equal(before[2], after[2])


def test_no_trainable_parameter_raises(learnable, tiny_model, quiet):
    model = tiny_model().requires_grad_(False)
    with pytest.raises(ValueError, match="requires_grad"):
        fit(model, learnable(), config=quiet)


def test_lr_decay_and_epoch_hook(learnable, tiny_model, quiet):
    calls = []
    model = tiny_model()
    config = dataclasses.replace(quiet, lr=0.01, lr_decay=0.5, lr_decay_every=2, optimizer="sgd")
    h = fit(
        model,
        learnable(64),
        config=config,
        on_epoch_start=lambda epoch, m: calls.append((epoch, m is model)),
    )
    assert [e["lr"] for e in h.epochs] == pytest.approx([0.01, 0.01, 0.005, 0.005, 0.0025])
    assert calls == [(e, True) for e in range(1, 6)]


def test_custom_loss_receives_the_weights(learnable, tiny_model, quiet):
    seen = []
    images, targets = learnable(64)

    def loss(pred, target, w):
        seen.append(w)
        return weighted_l2(pred, target, w)

    fit(tiny_model(), (images, targets), config=quiet, loss=loss, sample_weights=np.ones(64))
    assert len(seen) == 5 * 2 and all(w.shape == (32,) for w in seen)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"sample_weights": np.ones(10)}, r"\(10,\)"),
        ({"sample_weights": -np.ones(64)}, "non-negative"),
        ({"loss": lambda p, t, w: (p - t) ** 2}, "scalar"),
    ],
)
def test_fit_rejects_bad_arguments(kwargs, match, learnable, tiny_model, quiet):
    with pytest.raises(ValueError, match=match):
        fit(tiny_model(), learnable(64), config=quiet, **kwargs)


def test_fit_rejects_bad_data(learnable, tiny_model, quiet):
    images, targets = learnable(64)
    with pytest.raises(ValueError, match=r"\(63, 2\)"):
        fit(tiny_model(), (images, targets[:63]), config=quiet)
    with pytest.raises(ValueError, match="reshape"):
        fit(tiny_model(d=1), (images, targets[:, 0]), config=quiet)
    with pytest.raises(ValueError, match="pair"):
        fit(tiny_model(), images, config=quiet)


def test_float_tensor_input_is_used_as_is(learnable, tiny_model, params, quiet):
    images, targets = learnable(64)
    x = images_to_tensor(images)
    h1 = fit(m1 := tiny_model(), (images, targets), config=quiet)
    h2 = fit(m2 := tiny_model(), (x, torch.as_tensor(targets)), config=quiet)
    assert [e["train_loss"] for e in h1.epochs] == [e["train_loss"] for e in h2.epochs]
    assert all(torch.equal(a, b) for a, b in zip(params(m1), params(m2), strict=True))


def test_predict_in_eval_mode_restores_the_mode(learnable, tiny_model, quiet):
    images, targets = learnable(70)
    model = tiny_model()
    fit(model, (images, targets), (images, targets), quiet)
    model.train()
    pred = predict(model, images, batch_size=16)
    assert model.training  # mode restored
    model.eval()
    with torch.no_grad():
        expected = model(images_to_tensor(images)).numpy()
    assert pred.shape == (70, 2) and pred.dtype == np.float32
    np.testing.assert_allclose(pred, expected, rtol=1e-5, atol=1e-6)


def test_non_finite_loss_raises_before_the_step(learnable, tiny_model, params, quiet):
    model = tiny_model()
    before = params(model)
    with pytest.raises(FloatingPointError, match="epoch 1"):
        fit(model, learnable(64), config=quiet, loss=lambda p, t, w: weighted_l2(p, t) * math.inf)
    assert all(torch.equal(a, b) for a, b in zip(before, params(model), strict=True))


def test_a_last_batch_of_one_sample_joins_the_one_before():
    torch.manual_seed(0)
    model = nn.Sequential(nn.Flatten(), nn.Linear(3 * 4 * 4, 4), nn.BatchNorm1d(4), nn.Linear(4, 1))
    images = torch.randn(9, 3, 4, 4)  # batches of 4: 4, 4 and a lonely 1
    sizes = []
    history = fit(
        model,
        (images, torch.randn(9, 1)),
        config=TrainConfig(batch_size=4, max_epochs=2, progress=False),
        loss=lambda p, t, w: sizes.append(len(t)) or weighted_l2(p, t),
    )
    assert len(history.epochs) == 2
    assert sizes == [4, 5, 4, 5]  # (a batch of one would break BatchNorm in train mode)
