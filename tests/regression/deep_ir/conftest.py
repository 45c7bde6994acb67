"""Tiny rendered heads and settings for the tests of deep inverse regression."""

from __future__ import annotations

import pytest

from hri_workbench.regression.deep_ir import DeepIRConfig
from hri_workbench.regression.training import TrainConfig


@pytest.fixture(scope="session")
def tiny_step() -> TrainConfig:
    """One epoch of mini-batches of 16 per M-network step."""
    return TrainConfig(max_epochs=1, batch_size=16, progress=False)


@pytest.fixture(scope="session")
def tiny_config(tiny_step):
    """``tiny_config(**kw)``: a DeepIRConfig for tiny data (K = 2, 16-d projection, 1 outer
    iteration), with ``kw`` replacing its fields."""

    def config(**kw) -> DeepIRConfig:
        base = dict(
            n_components=2,
            proj_dim=16,
            em_iterations=30,
            frozen_e_steps=1,
            max_outer=1,
            patience=2,
            network=tiny_step,
            progress=False,
        )
        return DeepIRConfig(**{**base, **kw})

    return config


@pytest.fixture(scope="module")
def heads(render_tiny_heads):
    """56 training and 24 validation heads (images, poses), 32 pixels, 6 people, seed 4."""
    data = render_tiny_heads(80, n_identities=6, image_size=32, seed=4)
    return data.images[:56], data.pose[:56], data.images[56:], data.pose[56:]
