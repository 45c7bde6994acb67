"""Chapter 4's figures: Fig. 4.2's EM toy one state at a time, Table 4.2's MAE against K."""

from __future__ import annotations

from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

if TYPE_CHECKING:  # pragma: no cover
    from .toy import EMState

__all__ = ["plot_em_state", "plot_table_4_2_by_k"]


def plot_em_state(x, y, state: EMState, ax=None):
    """Fig. 4.2's panel: samples coloured by their posterior of component 1, the affine maps."""
    if ax is None:
        _, ax = plt.subplots(figsize=(4, 4))
    share = (
        state.responsibilities[:, -1] if state.responsibilities.shape[1] > 1 else np.zeros(len(x))
    )
    ax.scatter(x[:, 0], x[:, 1], c=share, cmap="coolwarm", vmin=0, vmax=1, s=8)
    owner = state.responsibilities.argmax(axis=1)
    for k, colour in zip(
        range(len(state.weights)), ("tab:blue", "tab:red", "tab:green"), strict=False
    ):
        mine = y[owner == k, 0] if np.any(owner == k) else y[:, 0]
        grid = np.linspace(float(mine.min()), float(mine.max()), 50)[:, None]
        line = grid @ state.A[k].T + state.b[k]  # the map over the targets the component holds
        ax.plot(line[:, 0], line[:, 1], color=colour, lw=2, label=f"A_{k + 1} y + b_{k + 1}")
    ax.set_xlabel("x₁")
    ax.set_ylabel("x₂")
    ax.set_title(f"EM iteration {state.iteration}: log-likelihood {state.log_likelihood:.3f}")
    ax.legend(fontsize=7, loc="lower left")
    return ax


def plot_table_4_2_by_k(means: pd.Series, thesis: pd.Series):
    """Table 4.2 as curves: mean MAE against K per data set, this run beside the thesis.

    Parameters
    ----------
    means, thesis : pandas.Series
        Mean MAE indexed by (dataset, K): this run's (``summary_table(...).attrs["mean"]
        ["mean"]``) and the thesis's (``THESIS_TABLE_4_2["mean"]``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.2), sharey=False)
    means.unstack("dataset").plot(ax=axes[0], marker="o", title="this run")
    thesis.unstack("dataset").plot(ax=axes[1], marker="o", title="thesis")
    for ax in axes:
        ax.set_xlabel("K")
        ax.set_ylabel("mean MAE (°)")
    return fig
