"""Controlled outliers of §5.4.4 (NGO, l-UGO, g-UGO) and McGill-like yaw labels (§5.4.3)."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.robust import outliers
from hri_workbench.robust.outliers import (
    GRANULARITY,
    OUTLIER_TYPES,
    corrupt,
    g_ugo,
    image_mask,
    l_ugo,
    n_corrupted,
    ngo,
    two_step_labels,
)

S = 224
KINDS = list(OUTLIER_TYPES)


def faces(n=50, j=5, size=S, seed=0):
    """Landmarks (n, j, 2) inside the image, away from its border."""
    return np.random.default_rng(seed).uniform(0.1 * size, 0.9 * size, size=(n, j, 2))


def moved(corrupted, original):
    return np.any(corrupted != original, axis=-1)


# --------------------------------------------------------------------------------------------
# counts, rate 0 and 1, input untouched


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("rate", [0.0, 0.1, 0.37, 0.5, 1.0])
def test_exact_number_corrupted(kind, rate):
    L = faces()
    N, J, _ = L.shape
    out, mask = corrupt(kind, L, rate, S, seed=1)
    assert out.shape == L.shape and out.dtype == np.float64
    assert mask.shape == (N, J) and mask.dtype == bool
    if kind == "g-UGO":  # image granularity: whole rows
        assert image_mask(mask).sum() == round(rate * N)
        assert np.all(mask.all(axis=1) == mask.any(axis=1))
        assert mask.sum() == round(rate * N) * J
    else:  # landmark granularity, regardless of the image
        assert mask.sum() == round(rate * N * J)
    # exactly the masked landmarks changed (a uniform or shifted draw equal to the truth has
    # probability 0)
    np.testing.assert_array_equal(moved(out, L), mask)


def test_landmark_kinds_pick_landmarks_regardless_of_the_image():
    # 30 % of the landmarks, not 30 % of the images: corrupted images have partial rows
    for fn in (ngo, l_ugo):
        _, mask = fn(faces(n=200), 0.3, S, seed=2)
        per_image = mask.sum(axis=1)
        assert np.any((per_image > 0) & (per_image < mask.shape[1]))
        assert image_mask(mask).sum() > 0.3 * len(mask)


@pytest.mark.parametrize("kind", KINDS)
def test_rate_zero_changes_nothing_and_rate_one_everything(kind):
    L = faces()
    out, mask = corrupt(kind, L, 0.0, S)
    np.testing.assert_array_equal(out, L)
    assert not mask.any()
    out, mask = corrupt(kind, L, 1.0, S)
    assert mask.all()
    assert moved(out, L).all()


@pytest.mark.parametrize("kind", KINDS)
def test_input_is_not_modified(kind):
    L = faces()
    before = L.copy()
    out, _ = corrupt(kind, L, 0.5, S)
    np.testing.assert_array_equal(L, before)
    assert not np.shares_memory(out, L)
    # integer pixel positions are accepted and returned as a new float array
    Li = np.round(L).astype(np.int64)
    out, mask = corrupt(kind, Li, 0.5, S)
    assert out.dtype == np.float64 and mask.any()
    np.testing.assert_array_equal(Li, np.round(before).astype(np.int64))
    # rate 0 also returns a copy
    out, _ = corrupt(kind, L, 0.0, S)
    assert not np.shares_memory(out, L)


def test_n_corrupted_and_image_mask():
    assert n_corrupted(0.3, 10) == 3
    assert n_corrupted(0.25, 10) == 2  # round(2.5): halves to even, like Python's round
    assert n_corrupted(0.35, 10) == round(0.35 * 10)
    assert n_corrupted(1.0, 0) == 0
    mask = np.array([[False, True], [False, False]])
    np.testing.assert_array_equal(image_mask(mask), [True, False])
    with pytest.raises(ValueError, match="mask must be a boolean array"):
        image_mask(np.zeros(3, dtype=bool))
    with pytest.raises(ValueError, match="n must be an integer"):
        n_corrupted(0.5, -1)


# --------------------------------------------------------------------------------------------
# the distributions


@pytest.mark.parametrize("size", [224, 112, 448])
def test_ngo_distances_have_the_scaled_mean(size):
    L = faces(n=2000, size=size)
    out, mask = ngo(L, 0.5, size, seed=3)
    d = np.linalg.norm(out - L, axis=-1)
    scale = size / 224
    assert d[mask].mean() == pytest.approx(25.0 * scale, rel=0.01)
    assert d[mask].std() == pytest.approx(2.0 * scale, rel=0.1)
    assert np.all(d[~mask] == 0.0)  # only the masked landmarks moved
    # the directions are uniform: their mean resultant is ~0 and both signs occur
    u = (out - L)[mask] / d[mask, None]
    assert np.linalg.norm(u.mean(axis=0)) < 0.05
    assert np.all(np.abs(u.mean(axis=0)) < 0.05)


def test_ngo_parameters():
    L = faces(n=1000)
    out, mask = ngo(L, 1.0, 100, seed=0, mean=10.0, std=0.0, reference_size=100)
    np.testing.assert_allclose(np.linalg.norm(out - L, axis=-1), 10.0)
    assert mask.all()


@pytest.mark.parametrize("kind", ["l-UGO", "g-UGO"])
def test_uniform_outliers_lie_in_the_image(kind):
    size = 96
    L = faces(n=1000, size=size)
    out, mask = corrupt(kind, L, 0.6, size, seed=4)
    pos = out[mask]
    assert np.all((pos >= 0) & (pos < size))
    # uniform over [0, S)²: mean S/2, variance S²/12 per coordinate, and the whole image
    np.testing.assert_allclose(pos.mean(axis=0), size / 2, rtol=0.03)
    np.testing.assert_allclose(pos.var(axis=0), size**2 / 12, rtol=0.06)
    assert pos.min() < 0.01 * size and pos.max() > 0.99 * size
    np.testing.assert_array_equal(out[~mask], L[~mask])


def test_g_ugo_rows_are_whole_images():
    L = faces(n=40, j=8)
    out, mask = g_ugo(L, 0.25, S, seed=0)
    rows = image_mask(mask)
    assert rows.sum() == 10
    assert moved(out, L)[rows].all() and not moved(out, L)[~rows].any()


# --------------------------------------------------------------------------------------------
# seeds


@pytest.mark.parametrize("kind", KINDS)
def test_same_seed_same_output(kind):
    L = faces()
    a, ma = corrupt(kind, L, 0.4, S, seed=11)
    b, mb = corrupt(kind, L, 0.4, S, seed=11)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(ma, mb)
    c, _ = corrupt(kind, L, 0.4, S, seed=12)
    assert not np.array_equal(a, c)
    # a Generator is used as is: same state, same output; it is advanced
    g1, g2 = np.random.default_rng(5), np.random.default_rng(5)
    x, _ = corrupt(kind, L, 0.4, S, seed=g1)
    y, _ = corrupt(kind, L, 0.4, S, seed=g2)
    np.testing.assert_array_equal(x, y)
    z, _ = corrupt(kind, L, 0.4, S, seed=g1)
    assert not np.array_equal(x, z)


def test_corrupt_dispatches_by_name():
    L = faces()
    for kind, fn in OUTLIER_TYPES.items():
        a, ma = corrupt(kind, L, 0.3, S, seed=2)
        b, mb = fn(L, 0.3, S, seed=2)
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(ma, mb)
    a, _ = corrupt("NGO", L, 0.3, S, seed=2, mean=5.0)
    b, _ = ngo(L, 0.3, S, seed=2, mean=5.0)
    np.testing.assert_array_equal(a, b)
    assert set(GRANULARITY) == set(OUTLIER_TYPES)
    with pytest.raises(ValueError, match=r"kind must be one of .*'NGO'.*got 'UGO'"):
        corrupt("UGO", L, 0.3, S)
    assert outliers.OUTLIER_TYPES["l-UGO"] is l_ugo


# --------------------------------------------------------------------------------------------
# errors


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("rate", [-0.1, 1.01, np.nan, True, "0.5"])
def test_bad_rate(kind, rate):
    with pytest.raises(ValueError, match=r"rate must be a real number in \[0, 1\]"):
        corrupt(kind, faces(), rate, S)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("shape", [(10, 5), (10, 5, 3), (10,), (2, 10, 5, 2)])
def test_bad_landmark_shape(kind, shape):
    with pytest.raises(ValueError, match=r"landmarks must have shape \(N, J, 2\).*got shape"):
        corrupt(kind, np.zeros(shape), 0.5, S)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("size", [0, -224, np.inf, np.nan])
def test_bad_image_size(kind, size):
    with pytest.raises(
        ValueError, match=r"image_size must be a (finite )?real number in \(0, inf\)"
    ):
        corrupt(kind, faces(), 0.5, size)


def test_other_bad_arguments():
    L = faces()
    bad = L.copy()
    bad[3, 1, 0] = np.nan
    with pytest.raises(ValueError, match=r"landmarks contain NaN.*image 3, landmark 1"):
        l_ugo(bad, 0.5, S)
    with pytest.raises(ValueError, match="std must be"):
        ngo(L, 0.5, S, std=-1.0)
    with pytest.raises(ValueError, match="reference_size must be"):
        ngo(L, 0.5, S, reference_size=0)
    with pytest.raises(ValueError, match="mean must be"):
        ngo(L, 0.5, S, mean=np.inf)


# --------------------------------------------------------------------------------------------
# McGill-like two-step labels


def yaws(n=3000, seed=0):
    return np.random.default_rng(seed).uniform(-90.0, 90.0, size=n)


@pytest.mark.parametrize("rate", [0.0, 0.05, 0.3, 1.0])
def test_two_step_labels_count_and_range(rate):
    t = yaws()
    before = t.copy()
    labels, mask = two_step_labels(t, rate, seed=1)
    np.testing.assert_array_equal(t, before)
    assert labels.shape == t.shape and mask.dtype == bool
    assert mask.sum() == round(rate * len(t))
    assert np.all((labels >= -90.0) & (labels <= 90.0))


def test_two_step_labels_errors():
    t = yaws()
    labels, mask = two_step_labels(t, 0.2, seed=2, noise_std=3.0, min_error=20.0)
    err = np.abs(labels - t)
    # step 1: small Gaussian noise (clipped at ±90°) on the right labels
    assert np.all(err[~mask] < 5 * 3.0)
    inside = ~mask & (np.abs(t) < 80)
    assert np.std((labels - t)[inside]) == pytest.approx(3.0, rel=0.1)
    # step 2: the wrong labels are at least min_error off, spread over the range
    assert np.all(err[mask] >= 20.0)
    assert labels[mask].min() < -80 and labels[mask].max() > 80
    # no noise at all: right labels are exact
    labels, mask = two_step_labels(t, 0.2, seed=2, noise_std=0.0)
    np.testing.assert_array_equal(labels[~mask], t[~mask])


def test_two_step_labels_at_the_boundaries_and_other_ranges():
    t = np.r_[np.full(500, -90.0), np.full(500, 90.0)]
    labels, mask = two_step_labels(t, 0.5, seed=0, noise_std=10.0)
    assert np.all((labels >= -90) & (labels <= 90))
    assert np.all(np.abs(labels - t)[mask] >= 20.0)
    t = np.random.default_rng(0).uniform(0, 360, 1000)
    labels, mask = two_step_labels(t, 0.3, seed=0, low=0.0, high=360.0, min_error=45.0)
    assert np.all((labels >= 0) & (labels <= 360))
    assert np.all(np.abs(labels - t)[mask] >= 45.0)


def test_two_step_labels_seed():
    t = yaws(200)
    a, ma = two_step_labels(t, 0.3, seed=4)
    b, mb = two_step_labels(t, 0.3, seed=4)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(ma, mb)
    c, _ = two_step_labels(t, 0.3, seed=np.random.default_rng(4))
    np.testing.assert_array_equal(a, c)  # an int and a Generator made from it agree


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"rate": 1.5}, r"rate must be a real number in \[0, 1\]"),
        ({"angles": np.zeros((10, 2))}, r"angles must be 1-D \(N,\)"),
        ({"angles": np.array([0.0, 95.0])}, r"angles must lie in \[low, high\] = \[-90, 90\]"),
        ({"angles": np.array([0.0, np.nan])}, "angles contain NaN"),
        ({"low": 10.0, "high": -10.0}, "low must be smaller than high"),
        ({"noise_std": -1.0}, "noise_std must be"),
        ({"min_error": 90.0}, r"min_error must be a real number in \[0, 90\)"),
        ({"high": np.inf}, "high must be a finite real number"),
    ],
)
def test_two_step_labels_bad_arguments(kwargs, match):
    args = {"angles": np.zeros(10), "rate": 0.3} | kwargs
    with pytest.raises(ValueError, match=match):
        two_step_labels(**args)
