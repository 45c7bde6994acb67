"""Tukey's biweight on MAD-scaled residuals, chapter 5's Biweight baseline (ref. [9])."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from hri_workbench.regression import biweight as bw


def test_biweight_is_l2_near_zero_and_flat_beyond_c():
    u = np.linspace(-0.05, 0.05, 11)
    np.testing.assert_allclose(bw.tukey_biweight(u), u**2 / 2, rtol=1e-3, atol=1e-12)
    far = np.array([bw.BIWEIGHT_C, 5.0, 50.0, -1e3])
    np.testing.assert_allclose(bw.tukey_biweight(far), bw.BIWEIGHT_C**2 / 6)
    # the torch version agrees and its gradient vanishes beyond c
    t = torch.tensor([0.5, 2.0, 6.0, -9.0], requires_grad=True)
    bw.tukey_biweight(t).sum().backward()
    np.testing.assert_allclose(
        bw.tukey_biweight(t.detach()).numpy(), bw.tukey_biweight(t.detach().numpy()), rtol=1e-5
    )
    assert t.grad[2] == 0 and t.grad[3] == 0 and t.grad[0] > 0


def test_mad_scale_estimates_the_gaussian_std_and_guards_zero():
    rng = np.random.default_rng(0)
    r = rng.normal(0, [1.0, 3.0], size=(20000, 2))
    np.testing.assert_allclose(bw.mad_scale(r), [1.0, 3.0], rtol=0.03)
    assert bw.mad_scale(np.zeros((5, 1)))[0] == 1.0
    with pytest.raises(ValueError, match="shape"):
        bw.mad_scale(np.zeros(5))
