"""One robust regressor trained once (hri_workbench.robust.fits): what its outliers mean."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import torch

from hri_workbench.data.faces import mirror_landmarks
from hri_workbench.regression.training import PrefixFeatures
from hri_workbench.robust import fits


def _fit(method, outliers, n=3, d=4):
    result = SimpleNamespace(outliers=outliers)
    return fits.RobustFit(method, np.zeros((n, d)), result, np.zeros((n, d)), 1.0)


def test_l2_calls_nothing_an_outlier():
    assert fits.detection_masks(_fit("L2", None), "image") is None


def test_biweight_components_make_landmarks_and_images_outliers():
    beyond = np.array(
        [[True, False, False, False], [True, True, True, False], [False] * 4]
    )  # (N, D) components of 2 landmarks
    fit = _fit("Biweight", beyond)
    np.testing.assert_array_equal(
        fits.detection_masks(fit, "landmark"), [[True, False], [True, True], [False, False]]
    )
    # an image when more than half of its components are beyond c
    np.testing.assert_array_equal(fits.detection_masks(fit, "image"), [False, True, False])


def test_deepgum_masks_are_spread_or_pooled_to_the_granularity_asked():
    per_image = _fit("DeepGUM", np.array([True, False, True]))
    np.testing.assert_array_equal(
        fits.detection_masks(per_image, "landmark"), [[True, True], [False, False], [True, True]]
    )
    np.testing.assert_array_equal(fits.detection_masks(per_image, "image"), [True, False, True])
    per_landmark = _fit("DeepGUM", np.array([[True, True], [True, False], [False, False]]))
    np.testing.assert_array_equal(fits.detection_masks(per_landmark, "image"), [True, False, False])


def test_landmark_mirror_weights_swap_left_and_right():
    w = np.arange(20, dtype=float).reshape(2, 10)  # 2 components × 5 landmarks × (x, y)
    out = fits.landmark_mirror_weights(w)
    pairs = out.reshape(2, 5, 2)
    np.testing.assert_array_equal(pairs[:, 0], w.reshape(2, 5, 2)[:, 1])  # eyes swap
    np.testing.assert_array_equal(pairs[:, 2], w.reshape(2, 5, 2)[:, 2])  # the nose stays
    np.testing.assert_array_equal(fits.landmark_mirror_weights(out), w)


def test_subset_takes_the_same_rows_of_the_mirrored_features():
    pre = PrefixFeatures(torch.arange(10.0).reshape(5, 2), -torch.arange(10.0).reshape(5, 2))
    part = fits.subset(pre, [3, 0])
    assert part.features.tolist() == [[6.0, 7.0], [0.0, 1.0]]
    assert part.mirrored.tolist() == [[-6.0, -7.0], [-0.0, -1.0]]
    assert fits.subset(PrefixFeatures(pre.features), [1]).mirrored is None


def test_landmark_mirror_weights_follow_mirror_landmarks():
    w = np.arange(20, dtype=float).reshape(2, 10)
    # the weights follow their landmarks exactly as mirror_landmarks moves them
    moved = mirror_landmarks(w.reshape(2, 5, 2), width=0.0).reshape(2, 10)
    np.testing.assert_array_equal(np.abs(moved), fits.landmark_mirror_weights(w))
