"""The HOG pyramid (p-HOG) of HOG-SVR and HOG-IR (hri_workbench.inverse.hog, §4.5)."""

from __future__ import annotations

import numpy as np
import pytest
from skimage.color import rgb2gray
from skimage.feature import hog
from skimage.transform import resize
from sklearn.base import clone

from hri_workbench.inverse.hog import HOGPyramid

pytestmark = pytest.mark.usefixtures("one_thread")


def _formula(side, levels, o, ppc, cpb):
    total = 0
    for f in levels:
        s = side if f == 1 else round(side / f)
        n = s // ppc - cpb + 1
        total += max(0, n) ** 2
    return o * cpb * cpb * total


@pytest.mark.parametrize(
    ("side", "expected"),
    [(64, 8 * 4 * (7**2 + 3**2 + 1**2)), (32, 8 * 4 * (3**2 + 1**2))],
)
def test_default_pyramid_dimension_follows_the_formula(side, expected, heads64, heads32):
    images = (heads64 if side == 64 else heads32).images[:5]
    pyr = HOGPyramid().fit(images)
    feats = pyr.transform(images)
    assert expected == _formula(side, (1, 2, 4), 8, 8, 2)
    assert pyr.n_features_out_ == expected == HOGPyramid.output_dim((side, side))
    assert feats.shape == (5, expected) and feats.dtype == np.float32
    if side == 64:
        assert expected == 1888  # the thesis's p-HOG dimension (§4.5)
        assert pyr.skipped_levels_ == []
    else:
        assert pyr.skipped_levels_ == [4.0]  # 8 px: no 2x2 block of 8-px cells


@pytest.mark.parametrize("side", [64, 32])
def test_other_layouts_follow_the_formula(side, heads64, heads32):
    images = (heads64 if side == 64 else heads32).images[:3]
    pyr = HOGPyramid(levels=(1, 2), orientations=9, pixels_per_cell=4, cells_per_block=(3, 3))
    feats = pyr.fit_transform(images)
    assert feats.shape == (3, _formula(side, (1, 2), 9, 4, 3))


def test_pyramid_equals_hand_stacked_skimage_hog(heads64):
    images = heads64.images[:4]
    feats = HOGPyramid().fit(images).transform(images)
    grey = rgb2gray(images[2])
    kw = dict(orientations=8, pixels_per_cell=(8, 8), cells_per_block=(2, 2), block_norm="L2-Hys")
    levels = [grey, resize(grey, (32, 32), anti_aliasing=True)]
    levels.append(resize(grey, (16, 16), anti_aliasing=True))
    expected = np.concatenate([hog(level, **kw) for level in levels]).astype(np.float32)
    np.testing.assert_array_equal(feats[2], expected)


def test_pyramid_validates_its_inputs(heads64, heads32):
    images = heads64.images[:3]
    with pytest.raises(ValueError, match="uint8"):
        HOGPyramid().fit(images.astype(np.float32))
    with pytest.raises(ValueError, match="uint8"):
        HOGPyramid().fit(images[0])
    with pytest.raises(ValueError, match="RGB"):
        HOGPyramid().fit(images[..., :1])
    pyr = HOGPyramid().fit(images)
    with pytest.raises(ValueError, match="uint8"):
        pyr.transform(images.astype(np.float64))
    with pytest.raises(ValueError, match=r"fitted on \(64, 64, 3\)"):
        pyr.transform(heads32.images[:2])
    with pytest.raises(ValueError, match="no level"):
        HOGPyramid(levels=(8,)).fit(heads32.images[:2])
    with pytest.raises(ValueError, match="levels"):
        HOGPyramid(levels=(0.5,)).fit(images)
    with pytest.raises(ValueError, match="pixels_per_cell"):
        HOGPyramid(pixels_per_cell=0).fit(images)
    with pytest.raises(Exception, match="not fitted"):
        HOGPyramid().transform(images)


def test_parameters_are_stored_as_given_and_a_clone_refits_alike(heads32):
    # scikit-learn's contract, which our constructor and fit must keep: the constructor stores
    # its arguments untouched, fit leaves them alone, and a clone is unfitted
    images = heads32.images[:4]
    pyr = HOGPyramid(levels=[1, 2], orientations=9, pixels_per_cell=4, progress=False)
    feats = pyr.fit_transform(images)
    assert pyr.get_params()["levels"] == [1, 2] and pyr.pixels_per_cell == 4
    copy = clone(pyr)
    assert not hasattr(copy, "n_features_out_")
    np.testing.assert_array_equal(copy.fit_transform(images), feats)
