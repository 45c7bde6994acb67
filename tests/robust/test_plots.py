"""Chapter 5's figures (hri_workbench.robust.plots)."""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pandas as pd

from hri_workbench.robust import plots
from hri_workbench.robust.datasets import YawHeads


def test_figure_5_8_has_a_panel_per_outlier_type(figure_5_8_frame):
    fig = plots.plot_figure_5_8(figure_5_8_frame, ["l-UGO", "g-UGO"])
    left = [ax for ax in fig.axes if ax.get_ylabel() == "failure rate (%)"]
    assert [ax.get_title() for ax in left] == ["l-UGO", "g-UGO"]
    assert all(len(ax.lines) == 3 for ax in left)  # a failure-rate curve per method
    right = [ax for ax in fig.axes if ax.get_ylabel().startswith("precision")]
    assert all(len(ax.lines) == 4 for ax in right)  # precision and recall of the robust two


def test_residuals_are_split_by_the_outlier_mask():
    x = np.r_[np.zeros(30), np.full(5, 40.0)]
    ax = plots.plot_residuals(x, x > 20, xlabel="residual")
    inliers, outliers = ax.containers
    assert sum(p.get_height() for p in inliers) == 30 and sum(p.get_height() for p in outliers) == 5
    assert ax.get_yscale() == "log" and ax.get_xlabel() == "residual"


def test_rejected_labels_show_the_training_images_called_outliers(render_tiny_heads):
    heads = render_tiny_heads(12, seed=6, pose="yaw")
    called = np.zeros(6, dtype=bool)
    called[[1, 4]] = True
    fit = SimpleNamespace(
        result=SimpleNamespace(outliers=called),
        info={"train_rows": np.arange(6, 12)},
        train_residuals=np.arange(6.0)[:, None],
    )
    fig = plots.plot_rejected_labels(heads, fit)
    assert [ax.get_title().split("\n")[1] for ax in fig.axes] == ["res. 1°", "res. 4°"]
    assert fig.axes[0].get_title().startswith("true ")
    # McGill's yaw is a given label, not the truth
    mcgill = YawHeads(**{f.name: getattr(heads, f.name) for f in dataclasses.fields(heads)})
    fig = plots.plot_rejected_labels(mcgill, fit)
    assert fig.axes[0].get_title().startswith("label ")
    fit.result.outliers = np.zeros(6, dtype=bool)
    assert plots.plot_rejected_labels(heads, fit) is None


def test_figure_5_8_with_and_without_the_safeguards_one_above_the_other(figure_5_8_frame):
    safe = figure_5_8_frame[figure_5_8_frame["method"] == "DeepGUM"].assign(
        method="DeepGUM (safeguards)", failure_rate=99.0
    )
    frame = pd.concat([figure_5_8_frame, safe], ignore_index=True)
    fig = plots.plot_figure_5_8_safeguards(frame, ["l-UGO", "g-UGO"])
    left = [ax for ax in fig.axes if ax.get_ylabel() == "failure rate (%)"]
    assert len(left) == 4 and all(len(ax.lines) == 3 for ax in left)
    top, bottom = left[:2], left[2:]
    assert all("eq. 5.1" in ax.get_title() for ax in top)
    assert all("BIC" in ax.get_title() for ax in bottom)
    labels = [[line.get_label() for line in ax.lines] for ax in left]
    assert all("DeepGUM" in lab and "DeepGUM (safeguards)" not in lab for lab in labels[:2])
    assert all("DeepGUM (safeguards)" in lab and "DeepGUM" not in lab for lab in labels[2:])
    assert 99.0 in bottom[0].lines[-1].get_ydata() and 99.0 not in top[0].lines[-1].get_ydata()


def test_age_outliers_show_the_true_age_only_where_it_is_known(render_tiny_heads):
    from hri_workbench.data.cacd import AgeData

    heads = render_tiny_heads(6, seed=7)
    ages = np.array([20.0, 30, 40, 50, 60, 70])
    fit = SimpleNamespace(
        result=SimpleNamespace(weights=np.array([0.9, 0.1, 0.8, 0.3])),
        info={"train_rows": np.arange(4), "train_labels": np.array([20.0, 60, 40, 15])},
    )
    fig = plots.plot_age_outliers(heads, ages, fit)
    assert [ax.get_title() for ax in fig.axes] == [
        "label 60\ntrue 30, r 0.10",
        "label 15\ntrue 50, r 0.30",
    ]
    cacd = AgeData(
        images=heads.images, age=ages, identity=np.arange(6), part=np.full(6, "", dtype="<U5")
    )
    fig = plots.plot_age_outliers(cacd, ages, fit)
    assert [ax.get_title() for ax in fig.axes] == ["label 60\nr 0.10", "label 15\nr 0.30"]
