"""The runs of Fig. 5.8 and Table 5.4 (hri_workbench.robust.experiments), without training."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

import hri_workbench as hw
from hri_workbench.robust import experiments as c5
from hri_workbench.robust.fits import RobustFit


@pytest.fixture(scope="module")
def faces(render_tiny_heads):
    return render_tiny_heads(60, n_identities=10, seed=5, pose="frontal")


class _FakeNet:
    """Stands for :class:`~.fits.Net`: the prefix features are the images' row numbers."""

    def prefix(self, images, mirror=True):
        return np.arange(len(images))


def _fake_fit_all(net_spec, train, val, test_inputs, sizes, seed, info, **kw):
    """Each method predicts the labels it was given shifted by its own offset."""
    _, labels = train
    shapes = {  # DeepGUM's r at its granularity, Biweight's per component
        "L2": None,
        "Biweight": labels.shape,
        "DeepGUM": (len(labels), 5) if kw["granularity"] == "landmark" else (len(labels),),
    }
    out = []
    for offset, method in enumerate(("L2", "Biweight", "DeepGUM")):
        shape = shapes[method]
        outliers = None if shape is None else np.zeros(shape, dtype=bool)
        result = SimpleNamespace(outliers=outliers, outer=[1, 2])
        predictions = np.full((len(test_inputs), labels.shape[1]), float(offset))
        fit = RobustFit(method, predictions, result, np.full(labels.shape, -1.0), 1.0, dict(info))
        out.append(fit)
    return out


def test_figure_5_8_corrupts_training_labels_and_scores_on_clean_test_labels(faces, monkeypatch):
    monkeypatch.setattr(c5, "_fit_all", _fake_fit_all)
    sizes = hw.profile("ci").robust
    frame, fits = c5.run_figure_5_8(faces, _FakeNet(), sizes, progress=False)
    assert len(frame) == 3 * len(sizes.outlier_types) * len(sizes.rates)
    assert frame["method"].tolist()[:3] == ["L2", "Biweight", "DeepGUM"]
    assert frame.loc[frame["method"] == "L2", "precision"].isna().all()
    assert frame.loc[frame["method"] == "DeepGUM", "outer_iterations"].eq(2).all()
    train, _, test = c5.figure_5_8_split(faces, seed=0)
    fit = fits[(sizes.outlier_types[0], sizes.rates[0], "L2")]
    assert fit.info["train_labels"].shape == (len(train), 10)
    assert not np.allclose(fit.info["train_labels"], train.landmark_targets)  # corrupted
    expected = np.linalg.norm(-test.landmarks, axis=2).mean(axis=1)  # L2 predicts (0, 0)
    np.testing.assert_allclose(fit.info["errors"], expected, rtol=1e-6)


def test_residual_mixture_uses_the_networks_own_predictions(faces):
    train = c5.figure_5_8_split(faces, seed=0)[0]
    rng = np.random.default_rng(0)
    predictions = train.landmark_targets + rng.normal(0, 0.5, (len(train), 10))
    corrupted = train.landmark_targets + rng.uniform(-20, 20, (len(train), 10))
    fit = RobustFit("L2", None, None, corrupted - predictions, 1.0, {"train_labels": corrupted})
    residuals, r, _ = c5.residual_mixture(fit, train, "l-UGO", 0.0)
    # at rate 0 the labels are clean: the residuals are the network's errors on them
    np.testing.assert_allclose(residuals, train.landmark_targets - predictions, atol=1e-5)
    assert r.shape == (len(train),) and np.all((r >= 0) & (r <= 1))
    _, r_image, _ = c5.residual_mixture(fit, train, "g-UGO", 0.5)
    assert r_image.shape == (len(train),)


def test_fit_all_trains_clean_labels_once_per_method_and_granularity(monkeypatch):
    calls = []

    def fake_fit_robust(method, *args, granularity="image", l2_state=None, info=None, **kw):
        calls.append((method, granularity))
        fit = RobustFit(method, np.zeros((1, 1)), None, np.zeros((1, 1)), 2.0, dict(info))
        return fit, {"from": method}

    monkeypatch.setattr(c5, "fit_robust", fake_fit_robust)
    clean = {}
    args = (None, None, None, None, None, 0)
    first = c5._fit_all(*args, {"type": "l-UGO"}, reuse=clean, granularity="landmark")
    second = c5._fit_all(*args, {"type": "g-UGO"}, reuse=clean, granularity="image")
    third = c5._fit_all(*args, {"type": "NGO"}, reuse=clean, granularity="landmark")
    assert calls == [
        ("L2", "landmark"),
        ("Biweight", "landmark"),
        ("DeepGUM", "landmark"),
        ("DeepGUM", "image"),
    ]
    assert [f.info["type"] for f in third] == ["NGO"] * 3  # the copies carry their own cell
    assert first[0].info["type"] == "l-UGO"  # ... and leave the first ones alone
    assert [f.seconds for f in second] == [2.0, 2.0, 4.0]  # DeepGUM counts its L2 start once
    assert [f.seconds for f in third] == [2.0, 2.0, 4.0]
    # without reuse every call trains all three
    c5._fit_all(*args, {}, granularity="image")
    assert len(calls) == 7
