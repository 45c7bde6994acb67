"""Chapter 5's figures (hri_workbench.robust.plots)."""

from __future__ import annotations

from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")

import numpy as np

from hri_workbench.robust import plots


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
    fit.result.outliers = np.zeros(6, dtype=bool)
    assert plots.plot_rejected_labels(heads, fit) is None
