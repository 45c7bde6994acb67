"""uint8 images into the network's float input (training.images)."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from hri_workbench.regression import training as tr
from hri_workbench.regression.training import images_to_tensor


def test_images_to_tensor_layout_and_scale():
    images = np.zeros((2, 3, 5, 3), dtype=np.uint8)
    images[0, 1, 4, 2] = 255
    x = images_to_tensor(images)
    assert x.dtype == torch.float32 and x.shape == (2, 3, 3, 5)
    assert x[0, 2, 1, 4] == pytest.approx(2.0) and x[1].max() == pytest.approx(-2.0)
    assert float(images_to_tensor(np.full((1, 1, 1, 1), 128, np.uint8))) == pytest.approx(
        (128 / 255 - tr.PIXEL_MEAN) / tr.PIXEL_STD, abs=1e-6
    )
    prepared = torch.randn(2, 3, 4, 4)
    assert images_to_tensor(prepared) is prepared


@pytest.mark.parametrize(
    ("bad", "match"),
    [
        (np.zeros((2, 4, 4, 3), np.float32), "float32"),
        (np.zeros((4, 4, 3), np.uint8), r"\(4, 4, 3\)"),
        (torch.zeros(2, 3, 4, 4, dtype=torch.uint8), "torch.uint8"),
        ([[0, 1]], "list"),
    ],
)
def test_images_to_tensor_rejects(bad, match):
    with pytest.raises(ValueError, match=match):
        images_to_tensor(bad)
