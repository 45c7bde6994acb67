"""Tables 5.1–5.3 and Fig. 5.3 (hri_workbench.robust.experiments), without training; the
accuracy-against-cost grid (hri_workbench.robust.accuracy) on the ci profile."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
import torch

import hri_workbench as hw
from hri_workbench.data.bodies import fashion
from hri_workbench.regression.training import PrefixFeatures
from hri_workbench.robust import accuracy, outliers, tables, thesis
from hri_workbench.robust import experiments as c5
from hri_workbench.robust.fits import RobustFit


class _FakePrefixNet:
    """Stands for :class:`~.fits.Net`: prefix features are the row numbers."""

    image_size = 32

    def prefix(self, images, mirror=True):
        rows = torch.arange(len(images), dtype=torch.float32)[:, None]
        return PrefixFeatures(rows, rows if mirror else None)


def _fake_fit_all(seen):
    def fit_all(net_spec, train, val, test_inputs, sizes, seed, info, methods=c5._METHODS, **kw):
        """Each method predicts the mean of its training labels plus its own offset."""
        seen.append({"train": train[1], "val": val[1], **kw})
        _, labels = train
        out = []
        for offset, method in enumerate(("L2", "Biweight", "DeepGUM")):
            if method in methods:
                shape = {"L2": None, "Biweight": labels.shape}.get(method, labels.shape[:1])
                if method == "DeepGUM" and kw["granularity"] == "landmark":
                    shape = (len(labels), labels.shape[1] // 2)
                res = SimpleNamespace(outliers=None if shape is None else np.zeros(shape, bool))
                pred = np.tile(labels.mean(axis=0) + offset, (len(test_inputs.features), 1))
                out.append(RobustFit(method, pred, res, labels * 0, 1.0, dict(info)))
        return out

    return fit_all


def test_table_5_3_corrupts_only_the_training_ages(render_tiny_heads, monkeypatch):
    heads = render_tiny_heads(60, n_identities=20, seed=3)
    ages = np.linspace(20, 50, len(heads))
    seen = []
    monkeypatch.setattr(c5, "_fit_all", _fake_fit_all(seen))
    sizes = hw.profile("ci").robust
    frame, fits = c5.run_table_5_3(heads, ages, _FakePrefixNet(), sizes, progress=False)
    assert frame["method"].tolist() == ["L2", "Biweight", "DeepGUM"]
    tr, te = fits["L2"].info["train_rows"], fits["L2"].info["test_rows"]
    assert not set(heads.identity[tr]) & set(heads.identity[te])  # by person
    mask = fits["L2"].info["train_outliers"]
    assert mask.sum() == round(sizes.age_outlier_rate * len(tr))
    assert np.all(np.abs(seen[0]["train"][mask, 0] - ages[tr][mask]) >= 10)
    # the validation labels are the true ages: CACD's are cleaned by hand
    va = np.setdiff1d(np.arange(len(heads)), np.concatenate([tr, te]))
    np.testing.assert_allclose(np.sort(seen[0]["val"][:, 0]), np.sort(ages[va]))
    l2 = fits["L2"]
    np.testing.assert_allclose(frame.loc[0, "MAE"], np.abs(l2.predictions[:, 0] - ages[te]).mean())
    with pytest.raises(ValueError, match="ages must have shape"):
        c5.run_table_5_3(heads, ages[:-1], _FakePrefixNet(), sizes, progress=False)


def test_fashion_scores_each_landmark_on_clean_test_labels(small_bodies_for_fashion, monkeypatch):
    seen = []
    monkeypatch.setattr(c5, "_fit_all", _fake_fit_all(seen))
    sizes = hw.profile("ci").robust
    frame, fits, test = c5.run_fashion(
        small_bodies_for_fashion, "lower", lambda d: _FakePrefixNet(), sizes, progress=False
    )
    names = fashion.FASHION_SUBSETS["lower"]
    assert list(frame.columns[2:7]) == [*names, "Avg."]
    err = fits["L2"].info["errors"]
    assert err.shape == (len(test), len(names))
    np.testing.assert_allclose(frame.loc[0, "LH"], err[:, 0].mean())
    assert seen[0]["granularity"] == "landmark"
    curves = c5.failure_curves(fits, [0, 1, 5, 1000])
    for _, part in curves.groupby("method"):
        assert np.all(np.diff(part["failure_rate"]) <= 0)
        assert part["failure_rate"].iloc[-1] == 0


def test_tables_5_1_5_2_batch_all_subsets_and_equal_run_fashion(
    small_bodies_for_fashion, monkeypatch
):
    monkeypatch.setattr(c5, "_fit_all", _fake_fit_all([]))
    batches = []
    real_run_jobs = c5.run_jobs

    def counting_run_jobs(fn, jobs, **kw):
        batches.append(len(jobs))
        return real_run_jobs(fn, jobs, **kw)

    monkeypatch.setattr(c5, "run_jobs", counting_run_jobs)
    sizes = hw.profile("ci").robust
    net_for = lambda d: _FakePrefixNet()  # noqa: E731
    frame, fits, tests = c5.run_tables_5_1_5_2(
        small_bodies_for_fashion, net_for, sizes, subsets=("lower", "upper"), progress=False
    )
    assert batches == [4]  # both subsets' two jobs in one batch
    assert frame["subset"].tolist() == ["lower"] * 3 + ["upper"] * 3
    for subset in ("lower", "upper"):
        one, one_fits, one_test = c5.run_fashion(
            small_bodies_for_fashion, subset, net_for, sizes, progress=False
        )
        mine = frame[frame["subset"] == subset].reset_index(drop=True)
        assert mine.drop(columns=one.columns).isna().all().all()  # other subsets' landmarks
        pd.testing.assert_frame_equal(mine[one.columns], one)
        for method, fit in one_fits.items():
            np.testing.assert_array_equal(fits[subset][method].predictions, fit.predictions)
        np.testing.assert_array_equal(tests[subset].landmarks, one_test.landmarks)
    with pytest.raises(ValueError, match="subsets must be some of"):
        c5.run_tables_5_1_5_2(small_bodies_for_fashion, net_for, sizes, subsets=("shoes",))


@pytest.fixture(scope="module")
def small_bodies_for_fashion():
    return hw.data.bodies.render_bodies(
        40, n_identities=10, image_size=64, n_workers=1, progress=False, use_cache=False
    )


def test_web_age_labels_are_far_off_for_the_chosen_share():
    ages = np.linspace(14, 62, 500)
    labels, mask = outliers.web_age_labels(ages, 0.2, seed=0)
    assert mask.sum() == 100
    assert np.all(np.abs(labels[mask] - ages[mask]) >= 10)
    assert np.all((labels >= 14) & (labels <= 62))


def test_beside_thesis_marks_the_rows_not_built():
    ours = pd.DataFrame({"method": ["L2", "Biweight", "DeepGUM"], "MAE": [6.0, 5.5, 5.0]})
    table = tables.beside_thesis(ours, thesis.THESIS_TABLE_5_3)
    assert table.loc["Dex", ("this run", "MAE")] == "not built here"
    assert table.loc["DeepGUM", ("thesis", "MAE")] == 5.08


def test_fashion_and_age_claims():
    rows = []
    for subset in ("upper", "lower"):
        for m, avg in (("L2", 10.0), ("Biweight", 12.0), ("DeepGUM", 9.0)):
            rows.append({"subset": subset, "method": m, "Avg.": avg})
    age = pd.DataFrame({"method": ["L2", "Biweight", "DeepGUM"], "MAE": [6.0, 7.0, 5.0]})
    claims = thesis.fashion_and_age_claims(pd.DataFrame(rows), age)
    assert len(claims) == 2 * 2 + 3
    assert [c.holds for c in claims] == [True, True, True, True, True, False, True]


def test_cost_points_are_checked():
    with pytest.raises(ValueError, match="n_train"):
        accuracy.CostPoint(n_train=0)
    with pytest.raises(ValueError, match="image_size"):
        accuracy.CostPoint(image_size=70)
    assert accuracy.grid("ci")[0].axis == "base"
    assert len(accuracy.grid("full")) > len(accuracy.grid("class")) > len(accuracy.grid("ci"))


def test_one_point_of_the_accuracy_grid_trains_l2_and_times_it():
    prof = hw.profile("ci")
    row = accuracy.run_point(
        accuracy.CostPoint("n_train", n_train=0.5), prof.regression, prof.robust
    )
    assert set(accuracy.COLUMNS) <= set(row)
    assert 0 <= row["failure_rate"] <= 100
    assert row["cpu_seconds"] > 0 and row["epochs"] <= prof.robust.max_epochs
    assert row["finetune_from"] == "CB5" and row["n_train"] == 0.5


def test_accuracy_faces_above_112_pixels_render_at_the_renderers_largest_side():
    # the full grid's 128-pixel point asked render_heads for 256-pixel heads and failed after
    # the other points had trained for 45 minutes
    faces = accuracy._faces(3, 2, 128)
    assert faces.images.shape == (3, 128, 128, 3) and faces.image_size == 128
    assert np.isfinite(faces.landmarks).all()
