"""Fixtures of the chapter-4 tests: tiny rendered heads, a tiny network, one thread, results."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import torch
from threadpoolctl import threadpool_limits

from hri_workbench.inverse.methods import FitResult
from hri_workbench.regression.backbones import build_backbone


@pytest.fixture(scope="module")
def one_thread():
    """One BLAS and torch thread while a module runs.

    Tiny problems on 2 shared cores: with 2 threads OpenBLAS's SVD (in PCA) and torch's kernels
    were measured 100x+ slower than with one (busy-waiting threads).
    """
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    with threadpool_limits(limits=1):
        yield
    torch.set_num_threads(n)


@pytest.fixture(scope="module")
def heads(render_tiny_heads):
    """120 heads of 10 people, 32 px: the experiments' data."""
    return render_tiny_heads(120, n_identities=10, seed=3)


@pytest.fixture(scope="module")
def heads64(render_tiny_heads):
    """120 heads of 6 people, 64 px: the p-HOG's own size."""
    return render_tiny_heads(120, image_size=64, seed=3)


@pytest.fixture(scope="module")
def heads32(render_tiny_heads):
    """120 heads of 6 people, 32 px: the tiny network's input size."""
    return render_tiny_heads(120, seed=4)


@pytest.fixture(scope="module")
def tiny_net(tiny_backbone):
    """A freshly initialised (seed 0) network of the tiny backbone."""
    torch.manual_seed(0)
    return build_backbone(tiny_backbone)


@pytest.fixture
def fit_result():
    """A function ``(method, run, n, value) -> FitResult`` of ``n`` test images, every error and
    MAE equal to ``value``: results without fitting anything."""

    def make(method: str, run: int, n: int, value: float) -> FitResult:
        errors = np.full(n, value)
        mae = pd.Series({"pitch": value, "yaw": value, "roll": value, "mean": value})
        return FitResult(method, np.zeros((n, 3)), errors, mae, 1.0, info={"run": run})

    return make
