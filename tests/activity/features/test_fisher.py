"""Improved Fisher vectors (hri_workbench.activity.features.fisher)."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.exceptions import NotFittedError

from hri_workbench.activity.features.fisher import FisherVectorEncoder


def _sets(rng, n_sets, mean, d=12):
    return [rng.normal(mean, 1.0, size=(rng.integers(20, 60), d)) for _ in range(n_sets)]


def test_fisher_vector_dimension_and_normalisation():
    rng = np.random.default_rng(0)
    sets = _sets(rng, 30, 0.0) + _sets(rng, 30, 1.5)
    enc = FisherVectorEncoder(n_components=5, random_state=0).fit(sets)
    assert enc.pca_.n_components_ == 6  # half of d = 12
    fv = enc.transform([*sets[:4], np.zeros((0, 12))])
    assert fv.shape == (5, 2 * 5 * 6) and enc.n_features_out_ == 60
    np.testing.assert_allclose(np.linalg.norm(fv[:4], axis=1), 1.0)
    np.testing.assert_array_equal(fv[4], 0.0)  # the empty set
    assert FisherVectorEncoder(3, pca_fraction=0.25, random_state=0).fit(sets).n_features_out_ == 18
    with pytest.raises(ValueError, match=r"sets\[1\] has 11 features, expected 12"):
        enc.transform([sets[0], sets[1][:, :11]])
    with pytest.raises(NotFittedError):
        FisherVectorEncoder(3).transform(sets)


@pytest.mark.parametrize("kind", ["shifted mean", "same mean, bimodal"])
def test_fisher_vectors_separate_two_descriptor_distributions(kind):
    rng = np.random.default_rng(1)
    a = _sets(rng, 20, 0.0, d=8)
    if kind == "shifted mean":
        b = _sets(rng, 20, 1.0, d=8)
    else:  # the same mean and nearly the same variance: two modes in the first dimensions
        b = _sets(rng, 20, 0.0, d=8)
        for s in b:
            s[: len(s) // 2, :2] += 3.0
            s[len(s) // 2 :, :2] -= 3.0
    enc = FisherVectorEncoder(n_components=4, random_state=0).fit(a[:10] + b[:10])
    fa, fb = enc.transform(a[10:]), enc.transform(b[10:])
    within = min((fa @ fa.T).mean(), (fb @ fb.T).mean())
    between = (fa @ fb.T).mean()
    assert within > between + 0.2
    # the nearest class mean of the training vectors classifies every held-out set
    ma, mb = enc.transform(a[:10]).mean(0), enc.transform(b[:10]).mean(0)
    assert np.all(fa @ ma > fa @ mb) and np.all(fb @ mb > fb @ ma)


def test_raw_fisher_vector_matches_the_textbook_formula():
    rng = np.random.default_rng(2)
    sets = _sets(rng, 8, 0.0, d=6)
    enc = FisherVectorEncoder(n_components=3, normalize=False, random_state=0).fit(sets)
    got = enc.transform(sets[:2])
    w, mu, var = enc.gmm_.weights_, enc.gmm_.means_, enc.gmm_.covariances_
    for s, fv in zip(sets[:2], got, strict=True):
        x = enc.pca_.transform(s)
        g_mu, g_sig = [], []
        for k in range(3):
            gk = np.array(
                [w[k] * np.exp(-0.5 * (((xn - mu[k]) ** 2) / var[k]).sum())
                 / np.sqrt(np.prod(2 * np.pi * var[k])) for xn in x]
            )  # fmt: skip
            norm = sum(
                w[j]
                * np.exp(-0.5 * (((x - mu[j]) ** 2) / var[j]).sum(1))
                / np.sqrt(np.prod(2 * np.pi * var[j]))
                for j in range(3)
            )
            gk = gk / norm
            g_mu.append(
                (gk[:, None] * (x - mu[k]) / np.sqrt(var[k])).sum(0) / (len(x) * np.sqrt(w[k]))
            )
            g_sig.append(
                (gk[:, None] * ((x - mu[k]) ** 2 / var[k] - 1)).sum(0)
                / (len(x) * np.sqrt(2 * w[k]))
            )
        np.testing.assert_allclose(fv, np.concatenate(g_mu + g_sig), rtol=1e-6, atol=1e-9)
    # and the improved vector is its power- and L2-normalised version
    enc.set_params(normalize=True)
    z = np.sign(got) * np.sqrt(np.abs(got))
    np.testing.assert_allclose(
        enc.transform(sets[:2]), z / np.linalg.norm(z, axis=1, keepdims=True)
    )
