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


@pytest.mark.parametrize(
    ("name", "reference"),
    [
        ("adam", lambda ps, c: torch.optim.Adam(ps, lr=c.lr, foreach=False)),
        (
            "sgd",
            lambda ps, c: torch.optim.SGD(
                ps, lr=c.lr, momentum=c.momentum, nesterov=c.nesterov, foreach=False
            ),
        ),
    ],
)
def test_fused_adam_and_sgd_follow_torchs_per_tensor_update(name, reference):
    from hri_workbench.regression.training import build_optimizer

    sgd = {"momentum": 0.9, "nesterov": True} if name == "sgd" else {}
    config = TrainConfig(optimizer=name, lr=1e-2, **sgd)
    torch.manual_seed(0)
    start = [torch.randn(7, 5), torch.randn(5)]
    grads = [[torch.randn_like(t) for t in start] for _ in range(20)]
    weights = {}
    for kind in ("built", "reference"):
        params = [torch.nn.Parameter(t.clone()) for t in start]
        opt = build_optimizer(params, config) if kind == "built" else reference(params, config)
        if kind == "built":
            assert opt.defaults["fused"] is True
        for step in grads:
            for p, g in zip(params, step, strict=True):
                p.grad = g.clone()
            opt.step()
        weights[kind] = [p.detach() for p in params]
    for built, ref in zip(weights["built"], weights["reference"], strict=True):
        torch.testing.assert_close(built, ref, rtol=1e-5, atol=1e-6)
    assert not torch.allclose(weights["built"][0], start[0], atol=1e-3)  # the steps moved it


def test_integer_parameters_are_not_fused():
    from hri_workbench.regression.training.config import _fusable

    assert _fusable([torch.nn.Parameter(torch.zeros(3))])
    assert not _fusable([torch.zeros(3, dtype=torch.int64)])
    assert not _fusable([])
