"""The M-network step: eq. 4.9 as a weighted L2 regression (§4.4)."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from hri_workbench.regression.deep_ir import inverse_regression_loss, network_targets
from hri_workbench.regression.training import weighted_l2


@pytest.mark.parametrize("diagonal", [False, True])
def test_eq_4_9_is_a_weighted_l2_up_to_a_constant(diagonal):
    rng = np.random.default_rng(0)
    N, K, D, L = 7, 3, 5, 2
    mu = rng.dirichlet(np.ones(K), size=N)
    lam = rng.uniform(0.5, 3.0, size=(K, D) if diagonal else K)
    A, b, y = rng.normal(size=(K, D, L)), rng.normal(size=(K, D)), rng.normal(size=(N, L))
    targets, weights = network_targets(y, mu, A, b, lam)
    assert weights.shape == ((N, D) if diagonal else (N,))

    def both(phi_np):
        phi = torch.tensor(phi_np, dtype=torch.float64, requires_grad=True)
        direct = inverse_regression_loss(phi, y, mu, A, b, lam)
        (g_direct,) = torch.autograd.grad(direct, phi)
        phi2 = phi.detach().clone().requires_grad_(True)
        w = torch.as_tensor(weights)
        w = w[:, None] if w.ndim == 1 else w
        reduced = (w * (phi2 - torch.as_tensor(targets)) ** 2).sum()
        (g_reduced,) = torch.autograd.grad(reduced, phi2)
        return float(direct.detach()), float(reduced.detach()), g_direct, g_reduced

    d1, r1, gd, gr = both(rng.normal(size=(N, D)))
    torch.testing.assert_close(gd, gr, rtol=1e-10, atol=1e-10)
    d2, r2, _, _ = both(rng.normal(size=(N, D)) * 3)
    assert d1 - r1 == pytest.approx(d2 - r2, rel=1e-10)  # the gap does not depend on φ
    # training.fit's loss with these weights is the same objective divided by N·D
    phi = torch.as_tensor(rng.normal(size=(N, D)))
    w = torch.as_tensor(weights)
    value = weighted_l2(phi, torch.as_tensor(targets), w) * N * D
    expected = ((w[:, None] if w.ndim == 1 else w) * (phi - torch.as_tensor(targets)) ** 2).sum()
    torch.testing.assert_close(value, expected)
