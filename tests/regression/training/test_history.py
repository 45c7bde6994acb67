"""The history of the training loop and its early stopping (§5.4: patience)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from matplotlib.figure import Figure

from hri_workbench.regression.training import evaluate_mse, fit, predict


def test_early_stopping_restores_the_best_epoch(make_images, learnable, tiny_model, quiet):
    rng = np.random.default_rng(5)
    val = (make_images(128, seed=9), rng.normal(0, 3, size=(128, 2)).astype(np.float32))
    model = tiny_model()
    config = dataclasses.replace(quiet, max_epochs=40, patience=2)
    h = fit(model, learnable(), val, config)
    val_losses = [e["val_loss"] for e in h.epochs]
    assert h.stopped_early and len(h.epochs) < config.max_epochs
    assert h.best_epoch == int(np.argmin(val_losses)) + 1 < len(h.epochs)  # a real restore
    assert evaluate_mse(model, val, batch_size=config.batch_size) == min(val_losses)
    assert h.best_val_loss == min(val_losses)
    # ... and it is the unweighted MSE, as predict + numpy compute it
    assert np.mean((predict(model, val[0]) - val[1]) ** 2) == pytest.approx(min(val_losses))


def test_history_frame_and_plot(learnable, tiny_model, quiet):
    images, targets = learnable(70)
    h = fit(tiny_model(), (images, targets), (images, targets), quiet)
    frame = h.to_frame()
    assert list(frame.columns) == ["train_loss", "val_loss", "lr", "seconds", "samples_per_second"]
    assert frame.index.name == "epoch" and len(frame) == len(h.epochs)
    assert (frame["samples_per_second"] > 0).all()
    ax = h.plot(Figure().add_subplot())
    assert len(ax.lines) == 3  # train, validation, kept weights
