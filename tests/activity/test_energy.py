"""Energy of a labelling and its inference (hri_workbench.activity.energy): eq. 2.1-2.3, 2.7."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.activity import energy as E


def random_frame(rng, n, m, d1=3, d2=2):
    phi1 = rng.random((n, d1))
    phi2 = rng.random((n, n, d2))
    phi2[np.arange(n), np.arange(n)] = 0.0
    return phi1, phi2


def test_phi3_counts_distinct_activities():
    np.testing.assert_array_equal(E.phi3([0, 2, 2, 4], 6), [0, 0, 1, 0, 0, 0])
    assert E.n_distinct([0, 2, 2, 4]) == 3
    with pytest.raises(ValueError, match="i_max"):
        E.phi3([0, 1, 2], 2)


def direct_energy(w1, w2, w3, phi1, phi2, A, mask=None):
    """Eq. 2.3 evaluated term by term."""
    n = len(A)
    total = sum(w1[A[i]] @ phi1[i] for i in range(n))
    for i in range(n):
        for j in range(n):
            if i != j and A[i] == A[j] and (mask is None or mask[i, j]):
                total += w2[A[i]] @ phi2[i, j]
    if w3 is not None:
        total += w3[len(set(A.tolist())) - 1]
    return total


@pytest.mark.parametrize("use_mask", [False, True])
@pytest.mark.parametrize("regulariser", [True, False])
def test_joint_feature_energy_equals_eq_2_3(use_mask, regulariser):
    rng = np.random.default_rng(6)
    n, m, d1, d2, i_max = 5, 3, 4, 2, 4
    phi1, phi2 = random_frame(rng, n, m, d1, d2)
    w1, w2, w3 = rng.normal(size=(m, d1)), rng.normal(size=(m, d2)), rng.normal(size=i_max)
    w = np.r_[w1.ravel(), w2.ravel(), w3 if regulariser else []]
    mask = rng.random((n, n)) < 0.6 if use_mask else None
    for _ in range(20):
        A = rng.integers(0, m, n)
        expected = direct_energy(w1, w2, w3 if regulariser else None, phi1, phi2, A, mask)
        got = E.energy(w, phi1, phi2, A, m, i_max, mask=mask, regulariser=regulariser)
        np.testing.assert_allclose(got, expected, rtol=1e-12)
        pots = E.potentials(w, phi1, phi2, m, i_max, mask=mask, regulariser=regulariser)
        np.testing.assert_allclose(E.score_labellings(A[None], *pots)[0], expected, rtol=1e-12)


def test_joint_feature_errors_name_the_bad_argument():
    phi1 = np.zeros((3, 2))
    with pytest.raises(ValueError, match="phi2"):
        E.joint_feature(phi1, np.zeros((3, 2, 2)), [0, 0, 0], 2, 2)
    with pytest.raises(ValueError, match="A must have shape"):
        E.joint_feature(phi1, None, [0, 0], 2, 2)
    with pytest.raises(ValueError, match="w has shape"):
        E.potentials(np.zeros(3), phi1, None, 2, 2)


def random_potentials(rng, n, m):
    unary = rng.normal(size=(n, m))
    pair = rng.normal(size=(n, n, m))
    pair = pair + pair.transpose(1, 0, 2)
    pair[np.arange(n), np.arange(n)] = 0.0
    return unary, pair, 2.0 * rng.normal(size=m)


def test_exact_inference_is_the_maximum_of_the_energy():
    rng = np.random.default_rng(7)
    n, m = 4, 3
    pots = random_potentials(rng, n, m)
    A, score = E.infer_exact(*pots)
    all_scores = E.score_labellings(np.indices((m,) * n).reshape(n, -1).T, *pots)
    np.testing.assert_allclose(score, all_scores.max())
    np.testing.assert_allclose(E.score_labellings(A[None], *pots)[0], score)


def test_icm_agrees_with_enumeration_on_random_small_scenes():
    rng = np.random.default_rng(8)
    agree, trials = 0, 300
    for k in range(trials):
        pots = random_potentials(rng, int(rng.integers(2, 6)), 5)
        _, exact = E.infer_exact(*pots)
        A, approx = E.infer_icm(*pots, restarts=8, seed=k)
        np.testing.assert_allclose(E.score_labellings(A[None], *pots)[0], approx)
        assert approx <= exact + 1e-9
        agree += approx >= exact - 1e-9
    assert agree / trials >= 0.99


@pytest.mark.parametrize("method", ["exact", "icm"])
def test_loss_augmented_inference_is_consistent(method):
    rng = np.random.default_rng(9)
    run = E.infer_exact if method == "exact" else E.infer_icm
    for _ in range(50):
        n = int(rng.integers(2, 6))
        pots = random_potentials(rng, n, 4)
        truth = rng.integers(0, 4, n)
        A, score = run(*pots, truth=truth)
        energy_A = E.score_labellings(A[None], *pots)[0]
        np.testing.assert_allclose(score, energy_A + E.hamming_loss(truth, A))
        assert score >= E.score_labellings(truth[None], *pots)[0] - 1e-9  # Δ(truth, truth) = 0
    # a huge loss weight pushes every label away from the truth
    unary = np.zeros((3, 2))
    A, _ = E.infer_exact(unary, truth=np.array([0, 1, 0]))
    np.testing.assert_array_equal(A, [1, 0, 1])


def test_single_activity_prior_restricts_to_uniform_labellings():
    rng = np.random.default_rng(10)
    pots = random_potentials(rng, 4, 3)
    A, score = E.infer(*pots, single_activity=True)
    assert len(set(A.tolist())) == 1
    uniform = np.repeat(np.arange(3)[:, None], 4, axis=1)
    np.testing.assert_allclose(score, E.score_labellings(uniform, *pots).max())
