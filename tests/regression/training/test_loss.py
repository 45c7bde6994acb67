"""The weighted L2 loss of the training loop (DeepGUM's rₙ, eq. 5.8; §5.3.1)."""

from __future__ import annotations

import pytest
import torch
import torch.nn.functional as F
from torch import nn

from hri_workbench.regression.training import weighted_l2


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
