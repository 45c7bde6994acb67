"""TrainConfig, the thesis's common baselines (§5.4), and the optimisers it names."""

from __future__ import annotations

import dataclasses
import math

import pytest
import torch

from hri_workbench.regression.training import OPTIMIZERS, TrainConfig, fit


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


@pytest.mark.parametrize("name", OPTIMIZERS)
def test_each_optimizer_runs_one_epoch(name, learnable, tiny_model, params, quiet):
    model = tiny_model()
    before = params(model)
    h = fit(model, learnable(64), config=dataclasses.replace(quiet, optimizer=name, max_epochs=1))
    assert len(h.epochs) == 1 and math.isfinite(h.epochs[0]["train_loss"])
    assert not all(torch.equal(a, b) for a, b in zip(before, params(model), strict=True))
