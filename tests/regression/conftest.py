"""Fixtures shared by the test files of the regression core."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.regression.backbones import BackboneConfig


@pytest.fixture(scope="session")
def random_images():
    """``random_images(n, seed)``: uint8 noise images (n, 32, 32, 3)."""

    def images(n: int, seed: int) -> np.ndarray:
        return np.random.default_rng(seed).integers(0, 256, (n, 32, 32, 3), dtype=np.uint8)

    return images


@pytest.fixture(scope="session")
def tiny_plain_backbone() -> BackboneConfig:
    """VGG-16 at 1/8 width for 32-pixel inputs *without* BatchNorm in its convolutions (the
    root conftest's ``tiny_backbone`` has them)."""
    return BackboneConfig(arch="vgg16", width=0.125, input_size=32)
