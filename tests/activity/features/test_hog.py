"""HOG of person boxes (hri_workbench.activity.features.hog)."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.activity.features.hog import hog_features


def test_hog_dimension_and_determinism(make_sequence):
    seq = make_sequence()
    frames, boxes = [seq.frames[10]] * 3, seq.boxes[10]
    x = hog_features(frames, boxes)
    # 64 x 32 crop, 8 x 8 cells -> 8 x 4 cells, 7 x 3 blocks of 2 x 2 cells, 9 orientations
    assert x.shape == (3, 7 * 3 * 2 * 2 * 9)
    np.testing.assert_array_equal(x, hog_features(frames, boxes))
    assert not np.allclose(x[0], x[1])  # different boxes, different crops
    assert hog_features(frames[:1], boxes[:1], size=(128, 64)).shape == (1, 15 * 7 * 36)
    assert hog_features(frames[:1], boxes[:1], orientations=6).shape == (1, 7 * 3 * 4 * 6)
    assert hog_features([], np.zeros((0, 4))).shape == (0, 756)


def test_hog_rejects_absent_or_outside_boxes(make_sequence):
    seq = make_sequence()
    boxes = seq.boxes[10].copy()
    boxes[1] = np.nan
    with pytest.raises(ValueError, match=r"boxes\[1\] is not finite"):
        hog_features([seq.frames[10]] * 3, boxes)
    with pytest.raises(ValueError, match=r"boxes\[0\].*outside"):
        hog_features([seq.frames[10]], [[400, 10, 450, 60]])
    with pytest.raises(ValueError, match="same length"):
        hog_features([seq.frames[10]], seq.boxes[10])
