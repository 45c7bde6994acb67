"""Chapter 5's experiments on real-style input (hri_workbench.robust.datasets), without training:
no simulated corruption where the real set's labels are already noisy, the real set's split, its
score, and rows that name the data set."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import torch

import hri_workbench as hw
from hri_workbench.data.cacd import AgeData
from hri_workbench.data.fld import FashionLandmarkData
from hri_workbench.regression.training import PrefixFeatures
from hri_workbench.robust import datasets, outliers
from hri_workbench.robust import experiments as c5
from hri_workbench.robust.fits import RobustFit


class _FakePrefixNet:
    """Stands for :class:`~.fits.Net`: prefix features are the row numbers."""

    image_size = 16

    def prefix(self, images, mirror=True):
        rows = torch.arange(len(images), dtype=torch.float32)[:, None]
        return PrefixFeatures(rows, rows if mirror else None)


def _fake_fit_all(seen):
    """Records each job's labels; each method predicts its own constant (0, 1, 2)."""

    def fit_all(net_spec, train, val, test_inputs, sizes, seed, info, methods=c5._METHODS, **kw):
        seen.append({"train": np.array(train[1]), "val": np.array(val[1]), "info": info, **kw})
        labels = train[1]
        n_test = len(test_inputs.features) if hasattr(test_inputs, "features") else len(test_inputs)
        out = []
        for offset, method in enumerate(("L2", "Biweight", "DeepGUM")):
            if method not in methods:
                continue
            shape = {"L2": None, "Biweight": labels.shape}.get(method, labels.shape[:1])
            if method == "DeepGUM" and kw["granularity"] == "landmark":
                shape = (len(labels), labels.shape[1] // 2)
            res = SimpleNamespace(
                outliers=None if shape is None else np.zeros(shape, bool), outer=[1]
            )
            pred = np.full((n_test, labels.shape[1]), float(offset))
            out.append(RobustFit(method, pred, res, labels * 0, 1.0, dict(info)))
        return out

    return fit_all


@pytest.fixture(scope="module")
def tiny_heads(render_tiny_heads):
    return render_tiny_heads(40, n_identities=8, image_size=32, seed=2, pose="frontal")


def test_figure_5_8_on_lfw_net_corrupts_the_training_list_and_tests_on_the_test_list(
    tiny_heads, monkeypatch
):
    seen = []
    monkeypatch.setattr(c5, "_fit_all", _fake_fit_all(seen))
    # the last two people: [166]'s test list
    part = np.where(tiny_heads.identity >= 6, "test", "train")
    faces = datasets.LandmarkFaces(**tiny_heads.to_arrays(), part=part)
    assert datasets.real_dataset(faces) == "lfw_net"
    train, val, test = c5.figure_5_8_split(faces, seed=0)
    assert sorted(np.unique(test.identity)) == [6, 7] and set(test.part) == {"test"}
    assert len(np.unique(val.identity)) == round(c5.FIGURE_5_8_VAL_SHARE * 6)
    assert not set(train.identity) & set(val.identity)
    sizes = hw.profile("ci").robust
    frame, fits = c5.run_figure_5_8(faces, _FakePrefixNet(), sizes, progress=False)
    assert (frame["dataset"] == "lfw_net").all()
    # the synthetic outliers, exactly as on the rendered faces (cell i's seed)
    cells = [(t, r) for t in sizes.outlier_types for r in sizes.rates]
    i = next(i for i, (_, r) in enumerate(cells) if r > 0)
    kind, rate = cells[i]
    expected, _ = outliers.corrupt(kind, train.landmarks, rate, train.image_size, seed=10 * i)
    labels = fits[(kind, rate, "L2")].info["train_labels"]
    np.testing.assert_allclose(labels, expected.reshape(len(train), -1))
    assert not np.allclose(labels, train.landmark_targets)
    # scored on the clean test list: L2 predicts (0, 0)
    errors = fits[(kind, rate, "L2")].info["errors"]
    np.testing.assert_allclose(errors, np.linalg.norm(test.landmarks, axis=2).mean(axis=1))


def test_table_5_4_on_mcgill_takes_the_labels_as_given_and_folds_by_video(tiny_heads, monkeypatch):
    seen = []
    monkeypatch.setattr(c5, "_fit_all", _fake_fit_all(seen))
    heads = datasets.YawHeads(**tiny_heads.to_arrays())  # identity: the video
    given = heads.pose[:, 1].astype(np.float64)
    sizes = hw.profile("ci").robust
    frame, fits = c5.run_table_5_4(heads, _FakePrefixNet(), sizes, progress=False)
    assert (frame["dataset"] == "mcgill").all() and frame["precision"].isna().all()
    videos = []
    for fold in range(sizes.folds):
        fit = fits[(fold, "L2")]
        tr, te = fit.info["train_rows"], fit.info["test_rows"]
        assert not set(heads.identity[tr]) & set(heads.identity[te])  # by video
        # whole videos in the test fold
        assert set(np.flatnonzero(np.isin(heads.identity, heads.identity[te]))) == set(te)
        videos += list(np.unique(heads.identity[te]))
        # the errors are against the given labels: L2 predicts 0
        np.testing.assert_allclose(fit.info["errors"], np.abs(given[te]))
        assert not fit.info["train_outliers"].any()
    assert sorted(videos) == sorted(np.unique(heads.identity))
    for job in seen:  # no simulated corruption: every training label is the given one
        assert np.isin(job["train"][:, 0], given).all() and np.isin(job["val"][:, 0], given).all()
    for job in (j for j in seen if j["info"]["fold"] == 0):
        np.testing.assert_array_equal(job["train"][:, 0], given[fits[(0, "L2")].info["train_rows"]])
    # asked for, the simulated two-step labelling still applies on the same heads
    seen.clear()
    c5.run_table_5_4(heads, _FakePrefixNet(), sizes, progress=False, labels="simulated")
    assert not all(np.isin(job["train"][:, 0], given).all() for job in seen)
    with pytest.raises(ValueError, match="labels must be one of"):
        c5.run_table_5_4(heads, _FakePrefixNet(), sizes, progress=False, labels="clean")


def _fld_subset(n_per_part, k, seed):
    rng = np.random.default_rng(seed)
    n = 3 * n_per_part
    visibility = rng.integers(0, 3, size=(n, k)).astype(np.int8)
    return FashionLandmarkData(
        images=rng.integers(0, 255, size=(n, 16, 16, 3), dtype=np.uint8),
        landmarks=rng.uniform(0, 16, size=(n, k, 2)).astype(np.float32),
        visibility=visibility,
        part=np.repeat(["train", "val", "test"], n_per_part),
    )


def test_tables_5_1_5_2_on_fld_use_its_split_and_crowd_labels_and_score_non_truncated(monkeypatch):
    seen = []
    monkeypatch.setattr(c5, "_fit_all", _fake_fit_all(seen))
    bodies = {
        "upper": _fld_subset(4, 6, 0),
        "full": _fld_subset(3, 8, 1),
        "lower": _fld_subset(5, 4, 2),
    }
    assert datasets.real_dataset(bodies) == "fld"
    sizes = hw.profile("ci").robust
    frame, fits, tests = c5.run_tables_5_1_5_2(
        bodies, lambda d: _FakePrefixNet(), sizes, progress=False
    )
    assert (frame["dataset"] == "fld").all() and frame["precision"].isna().all()
    for job in seen:
        subset = job["info"]["task"].split("/")[1]
        data = bodies[subset]
        # FLD's own labels, as given, on its official split
        np.testing.assert_array_equal(
            job["train"],
            data.landmarks[data.part == "train"].reshape(-1, 2 * data.landmarks.shape[1]),
        )
        np.testing.assert_array_equal(
            job["val"], data.landmarks[data.part == "val"].reshape(-1, 2 * data.landmarks.shape[1])
        )
    upper = bodies["upper"]
    test = upper[np.flatnonzero(upper.part == "test")]
    np.testing.assert_array_equal(tests["upper"].landmarks, test.landmarks)
    # scored: visible and occluded landmarks; truncated ones are NaN and left out
    err = np.linalg.norm(test.landmarks, axis=2)  # L2 predicts (0, 0)
    keep = test.visibility != 2
    got = fits["upper"]["L2"].info["errors"]
    assert np.isnan(got[~keep]).all()
    np.testing.assert_allclose(got[keep], err[keep], rtol=1e-6)
    row = frame[(frame["subset"] == "upper") & (frame["method"] == "L2")].iloc[0]
    np.testing.assert_allclose(row["Avg."], err[keep].mean(), rtol=1e-6)
    np.testing.assert_allclose(row["LC"], err[keep[:, 0], 0].mean(), rtol=1e-6)
    curves = c5.failure_curves(fits["upper"], [0.0, 1e6])
    l2 = curves[curves["method"] == "L2"]["failure_rate"].tolist()
    assert l2 == [100.0 * (err[keep] > 0).mean(), 0.0]
    small = dict(bodies, upper=_fld_subset(2, 6, 3)[np.arange(4)])  # no test image
    with pytest.raises(ValueError, match="must give train, val and test"):
        c5.run_fashion(small, "upper", lambda d: _FakePrefixNet(), sizes, progress=False)


def _cacd(part):
    n = 30
    rng = np.random.default_rng(4)
    identity = np.repeat(np.arange(10), 3).astype(np.int32)
    return AgeData(
        images=rng.integers(0, 255, size=(n, 16, 16, 3), dtype=np.uint8),
        age=rng.integers(15, 70, size=n).astype(np.float32),
        identity=identity,
        part=np.asarray(part, dtype="<U5"),
    )


def test_table_5_3_on_cacd_takes_the_web_ages_as_given_with_its_split(monkeypatch):
    seen = []
    monkeypatch.setattr(c5, "_fit_all", _fake_fit_all(seen))
    sizes = hw.profile("ci").robust
    part = np.repeat(["train"] * 6 + ["val"] * 2 + ["test"] * 2, 3)
    data = _cacd(part)
    ages = data.age.astype(np.float64)
    frame, fits = c5.run_table_5_3(data, ages, _FakePrefixNet(), sizes, progress=False)
    assert (frame["dataset"] == "cacd").all() and frame["precision"].isna().all()
    info = fits["L2"].info
    np.testing.assert_array_equal(info["train_rows"], np.flatnonzero(part == "train"))
    np.testing.assert_array_equal(info["test_rows"], np.flatnonzero(part == "test"))
    np.testing.assert_array_equal(seen[0]["train"][:, 0], ages[part == "train"])  # not corrupted
    np.testing.assert_array_equal(seen[0]["val"][:, 0], ages[part == "val"])
    np.testing.assert_allclose(info["errors"], ages[part == "test"])  # L2 predicts 0
    assert not info["train_outliers"].any()
    # no split file: split by celebrity, as on the rendered heads
    data = _cacd([""] * 30)
    frame, fits = c5.run_table_5_3(data, ages, _FakePrefixNet(), sizes, progress=False)
    tr, te = fits["L2"].info["train_rows"], fits["L2"].info["test_rows"]
    assert not set(data.identity[tr]) & set(data.identity[te])
    np.testing.assert_array_equal(seen[-1]["train"][:, 0], ages[tr])


def test_the_synthetic_choice_renders_what_the_notebook_rendered_before():
    """The synthetic analogues: the same calls (sizes, seeds) as notebook 05's cells had."""
    choice = hw.data.choose("lfw_net", "synthetic")
    assert not choice.real and datasets.real_dataset(choice) is None
    R = SimpleNamespace(image_size=32)
    S = SimpleNamespace(
        landmark_images=6, landmark_identities=3, yaw_images=6, yaw_identities=3,
        age_images=6, age_people=3, age_years=2,
    )  # fmt: skip
    faces = datasets.landmark_faces(choice, R, S, progress=False)
    before = hw.data.faces.crop_faces(
        hw.data.faces.render_heads(
            6, n_identities=3, pose="frontal", image_size=64, seed=5, progress=False
        ),
        size=32,
    )
    assert type(faces) is type(before) and datasets.real_dataset(faces) is None
    np.testing.assert_array_equal(faces.images, before.images)
    np.testing.assert_array_equal(faces.landmarks, before.landmarks)
    heads = datasets.yaw_heads(hw.data.choose("mcgill", "synthetic"), R, S, progress=False)
    before = hw.data.faces.render_heads(
        6, n_identities=3, pose="yaw", image_size=32, seed=6, progress=False
    )
    np.testing.assert_array_equal(heads.pose, before.pose)
    aged, ages = datasets.aged_heads(hw.data.choose("cacd", "synthetic"), R, S, progress=False)
    before, before_ages = hw.data.faces.render_aged_heads(
        6, n_people=3, years=2, image_size=32, seed=8, progress=False
    )
    np.testing.assert_array_equal(aged.images, before.images)
    np.testing.assert_array_equal(ages, before_ages)
    with pytest.raises(ValueError, match="real data set is 'mcgill', not 'cacd'"):
        datasets.yaw_heads(SimpleNamespace(real=True, name="cacd"), R, S)
