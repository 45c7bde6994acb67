"""Chapter 5's figures: Fig. 5.8's curves, residual histograms (Fig. 5.7), rejected labels.

:func:`plot_residuals` serves Fig. 5.7 (DeepGUM's view of one fold's training labels) and the
notebook's mixture slider alike: a histogram of residuals, inliers and outliers coloured apart.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

__all__ = [
    "METHOD_COLOURS",
    "plot_figure_5_8",
    "plot_figure_5_8_safeguards",
    "plot_rejected_labels",
    "plot_residuals",
]

METHOD_COLOURS = {
    "L2": "tab:blue",
    "Biweight": "tab:green",
    "DeepGUM": "tab:red",
    "DeepGUM (safeguards)": "tab:purple",
}


def plot_figure_5_8(figure_5_8: pd.DataFrame, outlier_types, methods=None, axes=None, title=""):
    """Fig. 5.8: per outlier type, the failure rate against the outlier rate for each method.

    On a second axis, the precision (dashed, ▲) and recall (dotted, ▼) of the outliers that
    Biweight and DeepGUM find in the training set.

    Parameters
    ----------
    figure_5_8 : pandas.DataFrame
        :func:`~.experiments.run_figure_5_8`'s rows.
    outlier_types : sequence of str
        One panel each, in this order.
    methods : sequence of str, optional
        The methods drawn (default: every method of ``figure_5_8``).
    axes : sequence of Axes, optional
        One per outlier type (default: a new figure's row of panels).
    title : str
        Appended to each panel's title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if axes is None:
        fig, axes = plt.subplots(1, len(outlier_types), figsize=(4.2 * len(outlier_types), 3.4))
    axes = np.atleast_1d(axes)
    fig = axes[0].figure
    if methods is not None:
        figure_5_8 = figure_5_8[figure_5_8["method"].isin(list(methods))]
    for ax, kind in zip(axes, outlier_types, strict=True):
        part = figure_5_8[figure_5_8["type"] == kind]
        right = ax.twinx()
        for method, rows in part.groupby("method", sort=False):
            colour = METHOD_COLOURS[method]
            rate = 100 * rows["rate"]
            ax.plot(rate, rows["failure_rate"], marker="o", color=colour, label=method)
            if method != "L2":
                right.plot(rate, rows["precision"], ls="--", marker="^", color=colour)
                right.plot(rate, rows["recall"], ls=":", marker="v", color=colour)
        ax.set_title(f"{kind}{title}")
        ax.set_xlabel("outliers (%)")
        ax.set_ylabel("failure rate (%)")
        right.set_ylabel("precision ▲ / recall ▼ (%)")
        right.set_ylim(0, 105)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_figure_5_8_safeguards(figure_5_8: pd.DataFrame, outlier_types):
    """Fig. 5.8 twice, one above the other: DeepGUM as the thesis has it, and with safeguards.

    Top row: L2, Biweight and DeepGUM with the mixture of eq. 5.1–5.7; bottom row: L2,
    Biweight and ``"DeepGUM (safeguards)"`` (the γ cap and the BIC check on), from
    ``run_figure_5_8(..., safeguards=True)``'s rows.

    Returns
    -------
    matplotlib.figure.Figure
    """
    n = len(outlier_types)
    fig, axes = plt.subplots(2, n, figsize=(4.2 * n, 6.8), squeeze=False)
    plot_figure_5_8(
        figure_5_8,
        outlier_types,
        ("L2", "Biweight", "DeepGUM"),
        axes[0],
        " — DeepGUM of eq. 5.1–5.7",
    )
    plot_figure_5_8(
        figure_5_8,
        outlier_types,
        ("L2", "Biweight", "DeepGUM (safeguards)"),
        axes[1],
        " — γ cap + BIC check",
    )
    return fig


def plot_residuals(
    residuals,
    outliers,
    *,
    xlabel: str,
    labels: tuple[str, str] = ("inliers (r ≥ 0.5)", "outliers (r < 0.5)"),
    ax=None,
):
    """Histogram of ``residuals`` (log counts): inliers green, ``outliers`` (a mask) red.

    Returns the Axes (a new 6 × 3 figure's when ``ax`` is None).
    """
    residuals, outliers = np.asarray(residuals), np.asarray(outliers, dtype=bool)
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 3))
    bins = np.linspace(residuals.min(), residuals.max(), 60)
    ax.hist(residuals[~outliers], bins=bins, color="tab:green", label=labels[0])
    ax.hist(residuals[outliers], bins=bins, color="tab:red", label=labels[1])
    ax.set_xlabel(xlabel)
    ax.set_yscale("log")
    ax.legend()
    return ax


def plot_rejected_labels(heads, fit, n: int = 8):
    """Fig. A.8: the first ``n`` training images whose yaw label a Table 5.4 fit rejects.

    Each is titled with its true yaw and the residual (training label − prediction) of its
    label; on McGill, whose true yaw is unknown, with its given label ("label"). ``fit`` is a fit
    of :func:`~.experiments.run_table_5_4` (its ``info["train_rows"]`` say which images it
    trained on); returns None when it rejects no label.
    """
    from .datasets import real_dataset

    known = "label" if real_dataset(heads) else "true"
    called = fit.result.outliers
    rows = fit.info["train_rows"][called][:n]
    if not len(rows):
        return None
    fig, axes = plt.subplots(1, len(rows), figsize=(1.6 * len(rows), 2))
    residuals = fit.train_residuals[called][:n, 0]
    for ax, row, res in zip(np.atleast_1d(axes), rows, residuals, strict=True):
        ax.imshow(heads.images[row])
        ax.set_title(f"{known} {heads.pose[row, 1]:.0f}°\nres. {res:.0f}°", fontsize=7)
        ax.axis("off")
    return fig


def plot_age_outliers(heads, ages, fit, n: int = 8):
    """Fig. 5.5: training images DeepGUM calls outliers (r < 0.5), lowest r first.

    Each is titled with its (noisy) training label, its true age and r_n, as Fig. A.5 labels
    them; on CACD, whose true ages are unknown, with its label and r_n only. ``fit`` is the
    DeepGUM fit of :func:`~.experiments.run_table_5_3`; returns None when it calls no training
    image an outlier.
    """
    from .datasets import real_dataset

    real = real_dataset(heads) is not None
    r = np.asarray(fit.result.weights, dtype=float).reshape(-1)
    order = np.argsort(r)
    order = order[r[order] < 0.5][:n]
    if not len(order):
        return None
    rows = fit.info["train_rows"][order]
    fig, axes = plt.subplots(1, len(rows), figsize=(1.6 * len(rows), 2.1))
    for ax, k, row in zip(np.atleast_1d(axes), order, rows, strict=True):
        ax.imshow(heads.images[row])
        label = f"label {fit.info['train_labels'][k]:.0f}"
        known = f"r {r[k]:.2f}" if real else f"true {ages[row]:.0f}, r {r[k]:.2f}"
        ax.set_title(f"{label}\n{known}", fontsize=7)
        ax.axis("off")
    return fig


def plot_error_histogram(errors: dict, bins=None, ax=None, unit: str = "years"):
    """Fig. 5.6: the histogram of the absolute test errors, one colour per method of ``errors``."""
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 3.2))
    top = max(float(np.max(e)) for e in errors.values())
    bins = np.linspace(0, top, 21) if bins is None else bins
    ax.hist(list(errors.values()), bins=bins, label=list(errors), histtype="bar")
    ax.set_xlabel(f"absolute error ({unit})")
    ax.set_ylabel("test images")
    ax.legend()
    return ax


def plot_failure_curves(curves: pd.DataFrame, ax=None, title: str = ""):
    """Fig. 5.3: the failure rate (%) against the distance threshold, one line per method.

    ``curves``: columns ``threshold``, ``method``, ``failure_rate``.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(4.5, 3.2))
    for method, part in curves.groupby("method", sort=False):
        ax.plot(part["threshold"], part["failure_rate"], label=method)
    ax.set_xlabel("distance threshold (pixels)")
    ax.set_ylabel("failure rate (%)")
    ax.set_title(title)
    ax.legend()
    return ax


def plot_accuracy_vs_cost(table: pd.DataFrame, ax=None):
    """The L2 baseline's failure rate on clean labels against the CPU time of its training.

    ``table``: :func:`~.accuracy.accuracy_vs_cost`'s rows; one marker per point, labelled by the
    factor it varies and its value.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(6.5, 4))
    for axis, part in table.groupby("axis", sort=False):
        ax.scatter(part["cpu_seconds"], part["failure_rate"], label=axis)
        for _, row in part.iterrows():
            value = "" if axis == "base" else f" {row[axis]}"
            ax.annotate(f"{axis}{value}", (row["cpu_seconds"], row["failure_rate"]), fontsize=7)
    ax.set_xlabel("CPU seconds of the training (frozen prefix, SGD, prediction)")
    ax.set_ylabel("failure rate on clean labels (%)")
    ax.legend(fontsize=7)
    return ax


def plot_fashion_predictions(test, fit, n: int = 8):
    """Fig. 5.4: test images of a fashion subset, predicted (×) and true (·) landmarks.

    Left landmarks red, right ones blue; ``fit`` is a fit of :func:`~.experiments.run_fashion`.
    The images shown are the ``n`` first of the test set, so that the wrong predictions are
    shown as well as the right ones (the thesis's Fig. 5.4 shows both).
    """
    k = len(test.names)
    n = min(n, len(test))
    pred = fit.predictions.reshape(len(test), k, 2)
    fig, axes = plt.subplots(1, n, figsize=(1.7 * n, 2))
    colours = ["tab:red" if name[0] == "L" else "tab:blue" for name in test.names]
    for i, ax in enumerate(np.atleast_1d(axes)):
        ax.imshow(test.images[i])
        ax.scatter(*test.landmarks[i].T, c=colours, s=8, marker="o")
        ax.scatter(*pred[i].T, c=colours, s=22, marker="x")
        ax.set_title(f"{fit.info['errors'][i].mean():.1f} px", fontsize=7)
        ax.axis("off")
    return fig
