"""DeepGUM (Algorithm 2) and its baselines (§5.3–5.4) on a toy problem.

The last tests (``landmark_mirror_weights``, ``_fit_all``) are of chapter 5's experiments in
``hri_workbench.robust`` and belong with its tests.
"""

from __future__ import annotations

import numpy as np
import pytest
import torch

from hri_workbench.regression import deepgum as dg
from hri_workbench.regression.backbones import BackboneConfig, build_backbone
from hri_workbench.regression.metrics import outlier_precision_recall
from hri_workbench.regression.training import PrefixFeatures, TrainConfig, predict, prefix_features


def test_loss_curves_of_fig_5_2():
    curves = dg.loss_curves()
    assert curves.shape[1] == 10 and "biweight" in curves
    d = curves.index.to_numpy()
    np.testing.assert_allclose(curves["r=1 (L2)"], d**2 / 2)
    np.testing.assert_allclose(curves["r=2^-8"], d**2 / 2 / 256)
    # small r: cheaper than the biweight's plateau over the plotted range's middle
    assert (curves["r=2^-8"].abs() <= dg.BIWEIGHT_C**2 / 6 + 1e-9).mean() > 0.5


def test_config_errors():
    with pytest.raises(ValueError, match="method"):
        dg.RobustConfig(method="L1")
    with pytest.raises(ValueError, match="granularity"):
        dg.RobustConfig(granularity="pixel")


def _toy(n=160, seed=0, outliers=0.3):
    """Images whose class (bright/dark square) determines the target; a share of the labels
    replaced by far-off values."""
    rng = np.random.default_rng(seed)
    y_true = rng.uniform(-1, 1, size=(n, 2)).astype(np.float32)
    images = np.zeros((n, 32, 32, 3), dtype=np.uint8)
    for i, (a, b) in enumerate(y_true):
        images[i, :, :16] = int(127 + 120 * a)
        images[i, :, 16:] = int(127 + 120 * b)
    y = y_true.copy()
    bad = rng.random(n) < outliers
    y[bad] = rng.uniform(-8, 8, size=(bad.sum(), 2))
    return images, y, y_true, bad


def rows(pre: PrefixFeatures, idx) -> PrefixFeatures:
    """The prefix features of the images ``idx``."""
    return PrefixFeatures(pre.features[torch.as_tensor(idx)])


CFG = BackboneConfig(arch="vgg16", width=0.0625, input_size=32, output_dim=2, finetune_from="CB4")
TRAIN = TrainConfig(lr=3e-3, batch_size=32, max_epochs=20, patience=4, progress=False)


@pytest.fixture(scope="module")
def toy_runs():
    images, y, y_true, bad = _toy()
    torch.manual_seed(0)
    pre = prefix_features(build_backbone(CFG), images)
    tr, va = rows(pre, np.arange(120)), rows(pre, np.arange(120, 160))
    runs = {}
    for method in dg.METHODS:
        torch.manual_seed(0)
        net = build_backbone(CFG)
        res = dg.train_robust(
            net,
            (tr, y[:120]),
            (va, y[120:]),
            dg.RobustConfig(method=method, train=TRAIN, max_outer=3),
        )
        runs[method] = (net, res)
    return pre, y, y_true, bad, runs


def test_deepgum_finds_the_far_off_labels_and_keeps_its_record(toy_runs):
    *_, bad, runs = toy_runs
    _, res = runs["DeepGUM"]
    precision, recall = outlier_precision_recall(res.outliers, bad[:120])
    assert precision >= 0.9 and recall >= 0.9, (precision, recall)
    assert len(res.outer) >= 1 and len(res.responsibilities) == len(res.outer)
    assert set(res.outer.columns) >= {"pi", "gamma", "val_before", "val_after", "kept"}
    # every outer iteration but the last was kept; r has one value per image
    assert res.outer["kept"].iloc[:-1].all()
    assert res.responsibilities[0].shape == (120,) and res.weights.shape == (120,)
    assert res.histories[0].best_epoch is not None  # the L2 initialisation ran


def test_deepgum_beats_l2_on_clean_labels_with_30_percent_far_off_outliers(toy_runs):
    pre, _, y_true, _, runs = toy_runs
    err = {
        m: np.abs(predict(net, rows(pre, np.arange(120, 160))) - y_true[120:]).mean()
        for m, (net, _) in runs.items()
    }
    assert err["DeepGUM"] < err["L2"], err


def test_biweight_ignores_components_beyond_c(toy_runs):
    _, _, _, bad, runs = toy_runs
    _, res = runs["Biweight"]
    assert res.outliers.shape == (120, 2) and res.weights.shape == (120, 2)
    assert len(res.histories) == 2 and len(res.histories[0].epochs) == 3  # 3 epochs of L2 first
    flagged = res.outliers.any(axis=1)
    assert flagged[bad[:120]].mean() > flagged[~bad[:120]].mean()
    assert {"epoch", "scale_0", "scale_1"} <= set(res.outer.columns)  # MAD before each epoch


def test_deepgum_from_the_l2_state_skips_the_initialisation(toy_runs):
    pre, y, _, _, runs = toy_runs
    l2_net, _ = runs["L2"]
    torch.manual_seed(0)
    net = build_backbone(CFG)
    tr, va = rows(pre, np.arange(120)), rows(pre, np.arange(120, 160))
    res = dg.train_robust(
        net,
        (tr, y[:120]),
        (va, y[120:]),
        dg.RobustConfig(train=TRAIN, max_outer=1),
        l2_state=l2_net.state_dict(),
    )
    assert len(res.histories) == 1  # only the M-network step
