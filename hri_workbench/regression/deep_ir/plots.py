"""The training curves of deep inverse regression: :func:`plot_history`."""

from __future__ import annotations

import pandas as pd

__all__ = ["plot_history"]


def plot_history(history: pd.DataFrame, ax=None, best_iteration: int | None = None):
    """Training and validation MAE per outer iteration, frozen E-steps shaded; returns the Axes.

    Parameters
    ----------
    history : pandas.DataFrame
        :attr:`~.estimator.DeepInverseRegressor.history_`.
    best_iteration : int, optional
        Marked with a dashed line (the kept model).
    """
    if ax is None:
        # pyplot on first use only: it picks a backend and takes ~0.5 s to import, which a
        # training run that never plots should not pay
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(5, 3.5))
    it = history["iteration"]
    ax.plot(it, history["train_mae"], marker="o", label="train MAE")
    if history["val_mae"].notna().any():
        ax.plot(it, history["val_mae"], marker="o", label="validation MAE")
    frozen = history.loc[history["e_step_frozen"], "iteration"]
    for i, row in enumerate(frozen):
        ax.axvspan(
            row - 0.5,
            row + 0.5,
            color="grey",
            alpha=0.15,
            lw=0,
            label="frozen E-step" if i == 0 else None,
        )
    if best_iteration is not None:
        ax.axvline(best_iteration, color="grey", linestyle="--", label="kept model")
    ax.set_xlabel("outer iteration (0: before fine-tuning)")
    ax.set_ylabel("mean absolute error")
    ax.legend()
    return ax
