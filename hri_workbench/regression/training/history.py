"""What the training loop records epoch by epoch (:class:`History`) and its early stopping."""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field

import pandas as pd
from torch import nn

__all__ = ["EarlyStopping", "History"]

HISTORY_COLUMNS = ("epoch", "train_loss", "val_loss", "lr", "seconds", "samples_per_second")


@dataclass
class History:
    """What :func:`~.loop.fit` did, epoch by epoch.

    Attributes
    ----------
    epochs : list of dict
        One dict per epoch run, with keys ``epoch`` (1-based), ``train_loss`` (mean of the
        mini-batch training losses, weighted by batch size, while the weights were changing),
        ``val_loss`` (unweighted MSE on the whole validation set after the epoch, or the value
        of :func:`~.loop.fit`'s ``val_loss`` callable; NaN without validation), ``lr``,
        ``seconds`` (the whole epoch: hook, training and validation) and ``samples_per_second``
        (training pass only).
    best_epoch : int or None
        Epoch whose weights the model holds after :func:`~.loop.fit`: the one with the lowest
        validation loss, or the last epoch without validation.
    stopped_early : bool
        Whether the patience ran out before ``max_epochs`` epochs.
    total_seconds : float
        Wall-clock time of the whole call.
    prefix_cached : bool
        Whether the training ran on the frozen prefix's outputs (:func:`~.prefix.prefix_features`).
    """

    epochs: list[dict[str, float]] = field(default_factory=list)
    best_epoch: int | None = None
    stopped_early: bool = False
    total_seconds: float = 0.0
    prefix_cached: bool = False

    @property
    def best_val_loss(self) -> float:
        """Validation loss of :attr:`best_epoch` (NaN without validation)."""
        if self.best_epoch is None:
            return math.nan
        return float(self.epochs[self.best_epoch - 1]["val_loss"])

    def to_frame(self) -> pd.DataFrame:
        """The epochs as a pandas DataFrame indexed by epoch."""
        return pd.DataFrame(self.epochs, columns=list(HISTORY_COLUMNS)).set_index("epoch")

    def plot(self, ax=None):
        """Draw the training and validation loss curves; returns the matplotlib Axes."""
        if ax is None:
            # pyplot on first use only: it picks a backend and takes ~0.5 s to import, which a
            # training run that never plots should not pay
            import matplotlib.pyplot as plt

            _, ax = plt.subplots(figsize=(5, 3.5))
        frame = self.to_frame()
        ax.plot(frame.index, frame["train_loss"], marker="o", label="train")
        if frame["val_loss"].notna().any():
            ax.plot(frame.index, frame["val_loss"], marker="o", label="validation")
        if self.best_epoch is not None:
            ax.axvline(self.best_epoch, color="grey", linestyle="--", label="kept weights")
        ax.set_xlabel("epoch")
        ax.set_ylabel("loss")
        ax.legend()
        return ax


class EarlyStopping:
    """The patience rule of §5.4 (patience 5; §6.5: 4) and the weights it keeps.

    After each epoch, :meth:`update` compares the validation loss with the lowest so far: a lower
    one becomes the best (the model's weights are copied), anything else — NaN included — counts
    one more epoch without improvement. :attr:`exhausted` says when ``patience`` such epochs ran
    in a row.

    Attributes
    ----------
    best_loss : float
        The lowest validation loss seen (inf before the first finite one).
    best_epoch : int or None
        Its epoch.
    best_state : dict or None
        A deep copy of the model's ``state_dict`` at that epoch.
    bad_epochs : int
        Consecutive epochs without improvement.
    """

    def __init__(self, patience: int) -> None:
        self.patience = patience
        self.best_loss = math.inf
        self.best_epoch: int | None = None
        self.best_state: dict | None = None
        self.bad_epochs = 0

    def update(self, epoch: int, loss: float, model: nn.Module) -> None:
        """Record epoch ``epoch``'s validation loss ``loss`` of ``model``."""
        if loss < self.best_loss:
            self.best_loss, self.best_epoch, self.bad_epochs = loss, epoch, 0
            self.best_state = copy.deepcopy(model.state_dict())
        else:
            self.bad_epochs += 1

    @property
    def exhausted(self) -> bool:
        """Whether ``patience`` epochs in a row brought no improvement."""
        return self.bad_epochs >= self.patience
