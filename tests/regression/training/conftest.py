"""Tiny models and 8×8 images for the tests of the training loop (shared by this folder's files)."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from torch import nn

from hri_workbench.regression.training import TrainConfig, images_to_tensor


@pytest.fixture
def quiet() -> TrainConfig:
    """A quick configuration: no progress bar, lr 10⁻², mini-batches of 32, 5 epochs."""
    return TrainConfig(progress=False, lr=1e-2, batch_size=32, max_epochs=5)


@pytest.fixture(scope="session")
def make_images():
    """``make_images(n, seed)``: uint8 (n, 8, 8, 3), a random brightness per image and channel,
    plus pixel noise."""

    def make(n: int, seed: int) -> np.ndarray:
        rng = np.random.default_rng(seed)
        base = rng.uniform(40, 215, size=(n, 1, 1, 3))
        noise = rng.normal(0, 20, size=(n, 8, 8, 3))
        return np.clip(base + noise, 0, 255).astype(np.uint8)

    return make


@pytest.fixture(scope="session")
def learnable(make_images):
    """``learnable(n=256, seed=0)``: images and targets a linear function of the channel means
    of the (normalised) image."""

    def data(n: int = 256, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
        images = make_images(n, seed)
        means = images_to_tensor(images).mean(dim=(2, 3)).numpy()
        targets = np.stack([means[:, 0], means[:, 1] - means[:, 2]], axis=1).astype(np.float32)
        return images, targets

    return data


@pytest.fixture(scope="session")
def tiny_model():
    """``tiny_model(seed=0, d=2)``: a convolution and a linear layer, seeded."""

    def model(seed: int = 0, d: int = 2) -> nn.Sequential:
        torch.manual_seed(seed)
        return nn.Sequential(nn.Conv2d(3, 4, 3), nn.Flatten(), nn.Linear(4 * 6 * 6, d))

    return model


@pytest.fixture(scope="session")
def params():
    """``params(model)``: copies of the model's parameters."""

    def copies(model: nn.Module) -> list[torch.Tensor]:
        return [p.detach().clone() for p in model.parameters()]

    return copies


class _Recorder(nn.Module):
    """Wraps a model and records the inputs it sees in train mode."""

    def __init__(self, inner: nn.Module):
        super().__init__()
        self.inner, self.inputs = inner, []

    def forward(self, x):
        if self.training:
            self.inputs.append(x.detach().clone())
        return self.inner(x)


@pytest.fixture(scope="session")
def recorder():
    """``recorder(model)``: the model, recording the inputs it sees in train mode (``.inputs``)."""
    return _Recorder
