"""The runs of Fig. 5.8 and Table 5.4 (hri_workbench.robust.experiments), without training."""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
import torch

import hri_workbench as hw
from hri_workbench.regression.training import PrefixFeatures
from hri_workbench.robust import experiments as c5
from hri_workbench.robust.fits import RobustFit


@pytest.fixture(scope="module")
def faces(render_tiny_heads):
    return render_tiny_heads(60, n_identities=10, seed=5, pose="frontal")


class _FakeNet:
    """Stands for :class:`~.fits.Net`: the prefix features are the images' row numbers."""

    def prefix(self, images, mirror=True):
        return np.arange(len(images))


def _fake_fit_all(net_spec, train, val, test_inputs, sizes, seed, info, methods=c5._METHODS, **kw):
    """Each method predicts the labels it was given shifted by its own offset."""
    _, labels = train
    shapes = {  # DeepGUM's r at its granularity, Biweight's per component
        "L2": None,
        "Biweight": labels.shape,
        "DeepGUM": (len(labels), 5) if kw["granularity"] == "landmark" else (len(labels),),
    }
    out = []
    for offset, method in enumerate(("L2", "Biweight", "DeepGUM")):
        if method not in methods:
            continue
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


def _fake_fit_robust(calls):
    """A stand-in for ``fit_robust``: the fit's numbers depend on its method, labels and seed."""

    def fit_robust(method, net_spec, train, val, test_inputs, sizes, *, seed, info=None, **kw):
        calls.append((method, kw.get("granularity"), kw.get("l2_state") is not None))
        _, labels = train
        value = {"L2": 1.0, "Biweight": 2.0, "DeepGUM": 3.0}[method] + seed + labels.mean()
        landmark = kw.get("granularity") == "landmark"
        shape = {  # Biweight's outliers per component, DeepGUM's at its granularity
            "L2": None,
            "Biweight": labels.shape,
            "DeepGUM": (len(labels), labels.shape[1] // 2) if landmark else labels.shape[:1],
        }[method]
        outliers = None if shape is None else np.resize(labels.ravel() > 1.0, shape)
        result = SimpleNamespace(outliers=outliers, outer=[1])
        pred = np.full((len(test_inputs), labels.shape[1]), value)
        fit = RobustFit(method, pred, result, labels - value, 1.0, dict(info or {}))
        return fit, {"weights": value}

    return fit_robust


class _FakePrefixNet:
    """Stands for :class:`~.fits.Net` in Table 5.4: prefix features are the row numbers."""

    def prefix(self, images, mirror=True):
        rows = torch.arange(len(images), dtype=torch.float32)[:, None]
        return PrefixFeatures(rows, rows if mirror else None)


def _frames_equal(a, b):
    a, b = a.drop(columns="seconds"), b.drop(columns="seconds")
    assert a.columns.tolist() == b.columns.tolist()
    pd.testing.assert_frame_equal(a, b)


def test_fit_all_gives_the_same_fits_split_by_method(monkeypatch):
    calls = []
    monkeypatch.setattr(c5, "fit_robust", _fake_fit_robust(calls))
    rng = np.random.default_rng(0)
    data = (np.zeros((8, 1)), rng.normal(size=(8, 10)))
    args = (None, data, data, np.zeros((3, 1)), None, 4, {"type": "NGO"})
    together = c5._fit_all(*args, granularity="landmark")
    chain = c5._fit_all(*args, granularity="landmark", methods=("L2", "DeepGUM"))
    alone = c5._fit_all(*args, granularity="landmark", methods=("Biweight",))
    assert [f.method for f in chain + alone] == ["L2", "DeepGUM", "Biweight"]
    by_method = {f.method: f for f in chain + alone}
    for f in together:
        np.testing.assert_array_equal(by_method[f.method].predictions, f.predictions)
    assert calls[-3:] == [
        ("L2", "landmark", False),
        ("DeepGUM", "landmark", True),
        ("Biweight", "landmark", False),
    ]
    # DeepGUM alone still trains its L2 start, and returns only itself
    (gum,) = c5._fit_all(*args, granularity="landmark", methods=("DeepGUM",))
    assert gum.method == "DeepGUM" and calls[-2][0] == "L2"
    with pytest.raises(ValueError, match="methods must be some of"):
        c5._fit_all(*args, methods=("L1",))


def test_figure_5_8_and_table_5_4_give_the_rows_of_unsplit_jobs_in_their_order(faces, monkeypatch):
    """Each cell (fold) runs as two jobs started longest first; the rows come back as before."""
    monkeypatch.setenv("HRI_JOBS", "1")  # the fake fit_robust lives in this process only
    calls = []
    monkeypatch.setattr(c5, "fit_robust", _fake_fit_robust(calls))
    monkeypatch.setattr(c5, "_JOB_METHODS", (("L2", "Biweight", "DeepGUM"),))
    sizes = dataclasses.replace(hw.profile("ci").robust, rates=(0.0, 0.3))
    frame_one, fits_one = c5.run_figure_5_8(faces, _FakeNet(), sizes, progress=False)
    folds_one, _ = c5.run_table_5_4(faces, _FakePrefixNet(), sizes, progress=False)
    monkeypatch.undo()
    monkeypatch.setenv("HRI_JOBS", "1")
    monkeypatch.setattr(c5, "fit_robust", _fake_fit_robust(calls))
    folds_two, _ = c5.run_table_5_4(faces, _FakePrefixNet(), sizes, progress=False)
    _frames_equal(folds_one, folds_two)
    assert folds_two["method"].tolist() == ["L2", "Biweight", "DeepGUM"] * sizes.folds
    del calls[:]
    frame_two, fits_two = c5.run_figure_5_8(faces, _FakeNet(), sizes, progress=False)
    _frames_equal(frame_one, frame_two)
    assert frame_two["method"].tolist()[:3] == ["L2", "Biweight", "DeepGUM"]
    assert fits_one.keys() == fits_two.keys()
    # the rate-0 cells still train L2 and Biweight once, DeepGUM once per granularity
    n_types = len(sizes.outlier_types)
    assert [c[0] for c in calls].count("L2") == 1 + n_types
    assert [c[0] for c in calls].count("Biweight") == 1 + n_types
    assert [c[0] for c in calls].count("DeepGUM") == 2 + n_types  # at 0 %: landmark, image


def test_fit_all_trains_deepgum_with_the_safeguards_from_the_same_l2(monkeypatch):
    calls = []

    def fake_fit_robust(method, *args, l2_state=None, info=None, gum_safeguards=False, **kw):
        calls.append((method, l2_state, gum_safeguards))
        fit = RobustFit(method, np.zeros((1, 1)), None, np.zeros((1, 1)), 2.0, dict(info))
        return fit, {"from": method}

    monkeypatch.setattr(c5, "fit_robust", fake_fit_robust)
    args = (None, None, None, None, None, 0, {"type": "NGO"})
    fits = c5._fit_all(*args, granularity="landmark", methods=("L2", "DeepGUM", c5.SAFEGUARDED))
    assert [f.method for f in fits] == ["L2", "DeepGUM", c5.SAFEGUARDED]
    assert calls == [
        ("L2", None, False),
        ("DeepGUM", {"from": "L2"}, False),  # the thesis's mixture
        ("DeepGUM", {"from": "L2"}, True),  # the γ cap and the BIC check
    ]
    assert fits[2].info == {"type": "NGO"} and fits[2].info is not fits[1].info


@pytest.fixture
def fake_safeguarded_fits(monkeypatch):
    """``fit_robust`` replaced by :func:`_fake_fit_robust` (the safeguards ignored); its calls."""
    monkeypatch.setenv("HRI_JOBS", "1")  # the fake fit_robust lives in this process only
    calls = []
    fake = _fake_fit_robust(calls)

    def fit_robust(method, *args, gum_safeguards=False, **kw):
        return fake(method, *args, **kw)

    monkeypatch.setattr(c5, "fit_robust", fit_robust)
    return calls


def test_figure_5_8_with_safeguards_adds_a_row_per_cell(faces, fake_safeguarded_fits):
    sizes = dataclasses.replace(hw.profile("ci").robust, rates=(0.3,))
    frame, fits = c5.run_figure_5_8(faces, _FakeNet(), sizes, progress=False, safeguards=True)
    n_types = len(sizes.outlier_types)
    assert frame["method"].tolist() == ["L2", "Biweight", "DeepGUM", c5.SAFEGUARDED] * n_types
    assert (sizes.outlier_types[0], 0.3, c5.SAFEGUARDED) in fits
    assert frame.loc[frame["method"] == c5.SAFEGUARDED, "outer_iterations"].notna().all()
    plain, _ = c5.run_figure_5_8(faces, _FakeNet(), sizes, progress=False)
    assert c5.SAFEGUARDED not in set(plain["method"])


def test_figure_5_8_trains_the_safeguarded_deepgum_at_the_chosen_rates_only(
    faces, fake_safeguarded_fits
):
    sizes = dataclasses.replace(
        hw.profile("ci").robust, rates=(0.0, 0.3), outlier_types=("l-UGO", "NGO")
    )
    frame, _ = c5.run_figure_5_8(faces, _FakeNet(), sizes, progress=False, safeguards=(0.3,))
    guarded = frame[frame["method"] == c5.SAFEGUARDED]
    assert sorted(guarded["type"]) == ["NGO", "l-UGO"] and set(guarded["rate"]) == {0.3}
    assert len(frame[frame["method"] == "DeepGUM"]) == 4  # the thesis's DeepGUM everywhere
    everywhere, _ = c5.run_figure_5_8(faces, _FakeNet(), sizes, progress=False, safeguards=True)
    assert len(everywhere[everywhere["method"] == c5.SAFEGUARDED]) == 4
    with pytest.raises(ValueError, match=r"rates \[0.1\] are not among"):
        c5.run_figure_5_8(faces, _FakeNet(), sizes, progress=False, safeguards=(0.1,))


def test_clean_seeds_retrain_only_the_other_seeds_and_seed_0_is_figure_5_8s(
    faces, fake_safeguarded_fits
):
    calls = fake_safeguarded_fits
    sizes = dataclasses.replace(hw.profile("ci").robust, rates=(0.0, 0.3), clean_seeds=3)
    frame_5_8, fits_5_8 = c5.run_figure_5_8(faces, _FakeNet(), sizes, progress=False)
    fresh = c5.run_clean_seeds(faces, _FakeNet(), sizes, progress=False)
    assert fresh[["seed", "method"]].values.tolist() == [
        [s, m] for s in range(3) for m in ("L2", "Biweight")
    ]
    # seed 0 is Fig. 5.8's clean fit of the first type; the other seeds differ
    clean = frame_5_8[(frame_5_8["rate"] == 0) & (frame_5_8["type"] == sizes.outlier_types[0])]
    for method in ("L2", "Biweight"):
        ours = fresh[fresh["method"] == method]
        assert (
            ours["failure_rate"].iloc[0]
            == clean.loc[clean["method"] == method].iloc[0]["failure_rate"]
        )
    calls.clear()
    reused = c5.run_clean_seeds(faces, _FakeNet(), sizes, reuse=fits_5_8, progress=False)
    assert len(calls) == 2 * 2  # seeds 1 and 2 only
    cols = ["seed", "method", "failure_rate"]
    pd.testing.assert_frame_equal(reused[cols], fresh[cols])
