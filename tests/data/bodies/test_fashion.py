"""FLD-like garment landmarks on the rendered humanoids (hri_workbench.data.bodies.fashion)."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from hri_workbench.data.bodies import fashion
from hri_workbench.data.bodies.skeleton import LSP_JOINTS


def _joint(joints, name):
    return joints[:, LSP_JOINTS.index(name)]


def test_garment_landmarks_follow_the_joints(small_bodies):
    j = small_bodies.joints.astype(np.float64)
    pts = fashion.fashion_landmarks(j)
    names = fashion.FASHION_LANDMARKS
    assert pts.shape == (len(j), 8, 2)
    np.testing.assert_allclose(pts[:, names.index("LS")], _joint(j, "left_wrist"))
    np.testing.assert_allclose(pts[:, names.index("RT")], _joint(j, "right_ankle"))
    # the collar lies between the shoulder and the neck, nearer the shoulder
    shoulder, neck = _joint(j, "left_shoulder"), _joint(j, "neck")
    lc = pts[:, names.index("LC")]
    d_shoulder = np.linalg.norm(lc - shoulder, axis=1)
    d_neck = np.linalg.norm(lc - neck, axis=1)
    assert np.all(d_shoulder <= d_neck + 1e-9)
    # the hems lie outside the hip joints
    hips = np.linalg.norm(_joint(j, "left_hip") - _joint(j, "right_hip"), axis=1)
    hems = np.linalg.norm(pts[:, names.index("LH")] - pts[:, names.index("RH")], axis=1)
    assert np.all(hems >= hips - 1e-9)


def test_joints_of_the_wrong_shape_are_refused():
    with pytest.raises(ValueError, match=r"\(N, 14, 2\)"):
        fashion.fashion_landmarks(np.zeros((3, 13, 2)))


@pytest.mark.parametrize("subset", ["upper", "lower", "full"])
def test_a_subset_is_cut_to_its_garments(small_bodies, subset):
    data = fashion.fashion_subset(small_bodies, subset, size=32)
    assert data.names == fashion.FASHION_SUBSETS[subset]
    assert data.images.shape == (len(small_bodies), 32, 32, 3)
    assert data.landmarks.shape == (len(small_bodies), len(data.names), 2)
    # every landmark is inside its crop, away from the border by the margin
    assert np.all((data.landmarks > 0) & (data.landmarks < 32))
    part = data[np.array([0, 2])]
    assert len(part) == 2 and part.names == data.names


def test_mirroring_swaps_left_and_right_and_twice_is_nothing():
    names = fashion.FASHION_SUBSETS["lower"]  # LH RH LT RT
    order = fashion._mirror_order(names)
    assert order == [1, 0, 3, 2]
    mirror = fashion.FashionMirror(order, 10.0)
    y = np.arange(8, dtype=float)[None]
    once = mirror(y)
    np.testing.assert_allclose(once[0, :2], [10.0 - 2, 3])  # LH takes RH's place, x mirrored
    np.testing.assert_allclose(mirror(once), y)
    t = torch.as_tensor(y)
    np.testing.assert_allclose(mirror(t).numpy(), once)
    weights = fashion.FashionMirror(order, None)(y)
    np.testing.assert_allclose(weights[0, :4], [2, 3, 0, 1])


def test_crowd_noise_misplaces_and_swaps_exact_shares():
    rng = np.random.default_rng(0)
    n, names = 200, fashion.FASHION_SUBSETS["upper"]
    clean = rng.uniform(10, 54, size=(n, len(names), 2))
    noisy, mask = fashion.crowd_noise(clean, names, 64, misplaced=0.1, swapped=0.0, seed=1)
    moved = np.linalg.norm(noisy - clean, axis=2) > 1e-9
    assert moved.sum() == round(0.1 * n * len(names))
    np.testing.assert_array_equal(moved, mask)
    before = clean.copy()
    fashion.crowd_noise(clean, names, 64, 0.1, 0.05)
    np.testing.assert_array_equal(clean, before)  # the input is left alone
    swapped, _ = fashion.crowd_noise(clean, names, 64, misplaced=0.0, swapped=0.05, seed=2)
    rows = np.flatnonzero(np.any(swapped != clean, axis=(1, 2)))
    assert len(rows) == round(0.05 * n)
    np.testing.assert_allclose(swapped[rows], clean[rows][:, fashion._mirror_order(names)])
    with pytest.raises(ValueError, match="landmarks must have shape"):
        fashion.crowd_noise(clean[:, :4], names, 64, 0.1, 0.1)
