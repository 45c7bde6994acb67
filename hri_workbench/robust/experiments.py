"""The experiments of thesis chapter 5 (§5.4), run by notebook 05: Fig. 5.8 and Table 5.4.

* **Fig. 5.8** (§5.4.4, facial landmarks): the five landmarks of synthetic faces, their training
  and validation annotations corrupted by NGO, l-UGO or g-UGO outliers
  (:mod:`.outliers`) at a range of rates; L2, Biweight and DeepGUM trained on them
  (:func:`~.deepgum.train_robust`) and tested on clean labels: the failure rate (error > 5 %
  of the face width) and, for Biweight and DeepGUM, the precision and recall of the outliers
  they find in the training set. DeepGUM's r is landmark-wise for NGO and l-UGO, image-wise
  for g-UGO (:data:`~.outliers.GRANULARITY`).
* **Table 5.4** (§5.4.3, McGill): yaw over [−90°, 90°] (the ``yaw`` pose sampler) with labels
  corrupted as a two-step labelling goes wrong (:func:`~.outliers.two_step_labels`), k-fold
  cross-validation by person; MAE and RMSE (± std over the folds) against the true yaw.

Every network of a task shares the same pretrained, frozen CB¹–CB⁴, so their outputs
(:class:`~.training.PrefixFeatures`, mirrored images included) are computed once per data set
and every fit trains only the rest. DeepGUM's initialisation (L2 training until the validation
criterion, Algorithm 2) is the L2 baseline itself — same network, data and seed — so DeepGUM
starts from the L2 baseline's weights instead of training them twice.

Sizes are ``hw.profile().robust`` (:class:`Chapter5Sizes`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
import torch

from ..regression.deepgum import METHODS, RobustConfig, train_robust
from ..regression.training import (
    PrefixFeatures,
    TrainConfig,
    predict,
    prefix_features,
    standardized_mirror,
)
from .sizes import Chapter5Sizes

__all__ = [
    "THESIS_TABLE_5_4",
    "Chapter5Sizes",
    "Net",
    "RobustFit",
    "detection_masks",
    "fit_robust",
    "landmark_mirror_weights",
    "run_figure_5_8",
    "run_table_5_4",
    "subset",
]

#: Table 5.4 of the thesis (McGill, 7-fold cross-validation): MAE and RMSE (mean ± std).
THESIS_TABLE_5_4 = pd.DataFrame(
    {
        "MAE": ["8.60 ± 1.18", "7.81 ± 1.31", "7.61 ± 1.00"],
        "RMSE": ["12.03 ± 1.66", "11.56 ± 1.95", "11.37 ± 1.34"],
    },
    index=pd.Index(METHODS, name="method"),
)


# --------------------------------------------------------------------------------------------
# networks and fits


def landmark_mirror_weights(weights):
    """``mirror_weights`` for per-component weights (k, 10) of landmarks: left and right swap
    (the same permutation as :func:`~hri_workbench.data.faces.mirror_landmarks`)."""
    from ..data.faces.head import MIRROR_ORDER

    w = weights.reshape(len(weights), len(MIRROR_ORDER), 2)
    return w[:, list(MIRROR_ORDER), :].reshape(weights.shape)


@dataclass
class Net:
    """How to build the pretrained network of a task, and its frozen prefix's outputs.

    Attributes
    ----------
    backbone : BackboneConfig
    pretrained : dict
        Trunk weights of :func:`~.pretraining.pretrain_classification`.
    output_dim, image_size : int
    """

    backbone: object
    pretrained: dict
    output_dim: int
    image_size: int

    def build(self, seed: int):
        """A fresh network: seeded initialisation of what the pretext did not train."""
        from ..regression.pretraining import build_pretrained

        return build_pretrained(
            self.backbone,
            self.pretrained,
            input_size=self.image_size,
            output_dim=self.output_dim,
            seed=seed,
        )

    def prefix(self, images: np.ndarray, mirror: bool = True) -> PrefixFeatures:
        """The frozen blocks' outputs for ``images`` (and their mirror images)."""
        net = self.build(0).eval()
        out = prefix_features(net, images, mirror=mirror)
        if out is None:
            raise ValueError("the backbone has no frozen blocks: nothing to compute once")
        return out


def subset(pre: PrefixFeatures, idx) -> PrefixFeatures:
    """The rows ``idx`` of prefix features (and of their mirrored ones)."""
    idx = torch.as_tensor(np.asarray(idx))
    return PrefixFeatures(pre.features[idx], None if pre.mirrored is None else pre.mirrored[idx])


@dataclass
class RobustFit:
    """One method trained and tested once.

    Attributes
    ----------
    method : str
    predictions : ndarray (N_test, D)
        In the targets' units.
    result : RobustResult
        The training record (:class:`~.deepgum.RobustResult`).
    train_residuals : ndarray (N_train, D)
        Corrupted training labels minus the predictions of the kept network.
    seconds : float
    info : dict
    """

    method: str
    predictions: np.ndarray
    result: object
    train_residuals: np.ndarray
    seconds: float
    info: dict = field(default_factory=dict)


def fit_robust(
    method: str,
    net_spec: Net,
    train: tuple,
    val: tuple,
    test_inputs,
    sizes: Chapter5Sizes,
    *,
    granularity: str = "image",
    mirror_targets=None,
    mirror_weights=None,
    seed: int = 0,
    l2_state: dict | None = None,
    info: dict | None = None,
) -> tuple[RobustFit, dict]:
    """Train ``method`` (L2, Biweight or DeepGUM) on (prefix features, raw targets) pairs.

    The targets are standardised with the training labels' mean and standard deviation (as
    :class:`~.vanilla.DeepRegressor`); ``mirror_targets`` acts on raw targets. DeepGUM given
    ``l2_state`` (the L2 baseline's weights for the same data and seed) starts from it.

    Returns
    -------
    (RobustFit, dict)
        The fit, and the kept network's ``state_dict`` (for DeepGUM's initialisation).
    """
    start = time.perf_counter()
    X, y = train
    Xv, yv = val
    y = np.asarray(y, dtype=np.float64)
    mean = y.mean(axis=0)
    scale = np.where(y.std(axis=0) > 0, y.std(axis=0), 1.0)

    def std(a):
        return ((np.asarray(a, dtype=np.float64) - mean) / scale).astype(np.float32)

    mt = None if mirror_targets is None else standardized_mirror(mirror_targets, mean, scale)

    cfg = RobustConfig(
        method=method,
        granularity=granularity,
        train=TrainConfig(
            optimizer="adam",
            lr=sizes.lr,
            batch_size=sizes.batch_size,
            max_epochs=sizes.max_epochs,
            patience=sizes.patience,
            mirror=mt is not None,
            seed=seed,
            progress=False,
        ),
        max_outer=sizes.max_outer,
    )
    net = net_spec.build(seed)
    result = train_robust(
        net,
        (X, std(y)),
        (Xv, std(yv)),
        cfg,
        mirror_targets=mt,
        mirror_weights=mirror_weights,
        l2_state=l2_state,
    )
    pred = predict(net, test_inputs).astype(np.float64) * scale + mean
    train_pred = predict(net, X).astype(np.float64) * scale + mean
    fit = RobustFit(
        method=method,
        predictions=pred,
        result=result,
        train_residuals=y - train_pred,
        seconds=time.perf_counter() - start,
        info=dict(info or {}),
    )
    return fit, {k: v.detach().clone() for k, v in net.state_dict().items()}


def _fit_all(
    net_spec, train, val, test_inputs, sizes, seed, info, *, reuse=None, **kw
) -> list[RobustFit]:
    """L2, Biweight and DeepGUM on one data set; DeepGUM starts from the L2 weights.

    ``reuse`` holds fits already trained on these very labels (same data, seed and settings),
    by method ("L2", "Biweight"; DeepGUM, whose fit depends on the granularity, by
    "DeepGUM/<granularity>"): they are returned again (copies with ``info`` updated) instead of
    being retrained. An empty dict given is filled in.
    """
    from copy import copy

    def once(method, key, start_seconds=0.0, **extra):
        if reuse is not None and key in reuse:
            fit, state = reuse[key]
            fit = copy(fit)
            fit.info = {**fit.info, **(info or {})}
            return fit, state
        out = fit_robust(
            method, net_spec, train, val, test_inputs, sizes, seed=seed, info=info, **kw, **extra
        )
        out[0].seconds += start_seconds
        if reuse is not None:
            reuse[key] = out
        return out

    l2, l2_state = once("L2", "L2")
    bw, _ = once("Biweight", "Biweight")
    gran = kw.get("granularity", "image")
    # DeepGUM's time includes its initialisation, the L2 training
    gum, _ = once("DeepGUM", f"DeepGUM/{gran}", l2.seconds, l2_state=l2_state)
    return [l2, bw, gum]


def detection_masks(fit: RobustFit, granularity: str) -> np.ndarray | None:
    """The training labels ``fit``'s method calls outliers, at ``granularity`` ("landmark": (N,
    J); "image": (N,)); None for L2.

    DeepGUM: r < 0.5 at its own granularity (an image-wise r is spread over the image's
    landmarks for a landmark-level score). Biweight, whose weights are per component: a
    landmark is an outlier when one of its coordinates lies beyond c, an image when more than
    half of its components do.
    """
    res = fit.result
    if res.outliers is None:
        return None
    out = np.asarray(res.outliers)
    if fit.method == "Biweight":
        n, d = out.shape
        if granularity == "landmark":
            return out.reshape(n, d // 2, 2).any(axis=2)
        return out.sum(axis=1) > d / 2
    if granularity == "landmark" and out.ndim == 1:
        return np.repeat(out[:, None], fit.train_residuals.shape[1] // 2, axis=1)
    if granularity == "image" and out.ndim == 2:
        return out.mean(axis=1) > 0.5
    return out


# --------------------------------------------------------------------------------------------
# Fig. 5.8


def run_figure_5_8(
    faces, net_spec: Net, sizes: Chapter5Sizes, *, seed: int = 0, progress: bool = True
) -> tuple[pd.DataFrame, dict]:
    """Fig. 5.8: each outlier type and rate × L2, Biweight, DeepGUM on ``faces``.

    The people are split 60/20/20 % (train / validation / test); the training and validation
    annotations are corrupted (the validation set is part of the annotated data), the test
    annotations stay clean.

    Returns
    -------
    (pandas.DataFrame, dict)
        One row per (type, rate, method): failure rate (%), precision and recall (%) of the
        outliers found in the training set (NaN for L2, and where undefined), the share of
        outliers, DeepGUM's outer iterations, seconds; and the fits by (type, rate, method).
    """
    from tqdm.auto import tqdm

    from ..data.faces import identity_split, landmark_mirror_targets
    from ..regression.metrics import landmark_failure_rate, outlier_precision_recall
    from .outliers import GRANULARITY, corrupt

    train, val, test = identity_split(faces, (0.6, 0.2, 0.2), seed=seed)
    size = faces.image_size
    pre_train = net_spec.prefix(train.images, mirror=True)
    pre_val = net_spec.prefix(val.images, mirror=False)
    pre_test = net_spec.prefix(test.images, mirror=False)
    rows, fits = [], {}
    clean = {}  # at rate 0 every type leaves the labels as they are: L2 and Biweight train once
    cells = [(t, r) for t in sizes.outlier_types for r in sizes.rates]
    for i, (kind, rate) in enumerate(tqdm(cells, desc="Fig. 5.8", disable=not progress)):
        y_tr, mask = corrupt(kind, train.landmarks, rate, size, seed=seed + 10 * i)
        y_va, _ = corrupt(kind, val.landmarks, rate, size, seed=seed + 10 * i + 1)
        gran = GRANULARITY[kind]
        truth = mask if gran == "landmark" else mask.any(axis=1)
        group = _fit_all(
            net_spec,
            (pre_train, y_tr.reshape(len(train), -1)),
            (pre_val, y_va.reshape(len(val), -1)),
            pre_test,
            sizes,
            seed,
            {"type": kind, "rate": rate},
            granularity=gran,
            mirror_targets=landmark_mirror_targets(size),
            mirror_weights=landmark_mirror_weights if gran == "landmark" else None,
            reuse=clean if rate == 0 else None,
        )
        for f in group:
            pred = f.predictions.reshape(len(test), -1, 2)
            found = detection_masks(f, gran)
            prec = rec = np.nan
            if found is not None and truth.any():
                prec, rec = outlier_precision_recall(found, truth)
                prec, rec = 100 * prec, 100 * rec
            outer = f.result.outer
            rows.append(
                {
                    "type": kind,
                    "rate": rate,
                    "method": f.method,
                    "failure_rate": 100
                    * landmark_failure_rate(pred, test.landmarks, test.face_width),
                    "precision": prec,
                    "recall": rec,
                    "called_outliers": np.nan if found is None else 100 * float(found.mean()),
                    "outer_iterations": len(outer) if f.method == "DeepGUM" else np.nan,
                    "seconds": round(f.seconds, 2),
                }
            )
            f.info["errors"] = np.linalg.norm(pred - test.landmarks, axis=2).mean(axis=1)
            fits[(kind, rate, f.method)] = f
    return pd.DataFrame(rows), fits


# --------------------------------------------------------------------------------------------
# Table 5.4


def run_table_5_4(
    heads, net_spec: Net, sizes: Chapter5Sizes, *, seed: int = 0, progress: bool = True
) -> tuple[pd.DataFrame, dict]:
    """Table 5.4: k-fold cross-validation by person on yaw labels corrupted by
    :func:`~.outliers.two_step_labels` (training and validation labels; the errors are
    measured against the true yaw of the test people).

    Returns
    -------
    (pandas.DataFrame, dict)
        One row per (fold, method): MAE, RMSE (°), the share of training labels DeepGUM or
        Biweight call outliers with their precision and recall (%), seconds; and the fits by
        (fold, method) (their ``info["errors"]`` are the per-image absolute errors).
    """
    from tqdm.auto import tqdm

    from ..inverse.experiments import fold_indices, identity_folds
    from ..regression.metrics import outlier_precision_recall
    from .outliers import two_step_labels

    yaw = heads.pose[:, 1:2].astype(np.float64)
    noisy, mask = two_step_labels(
        yaw[:, 0], sizes.yaw_outlier_rate, seed=seed, noise_std=sizes.yaw_noise_std
    )
    noisy = noisy[:, None]
    pre_all = net_spec.prefix(heads.images, mirror=True)
    rows, fits = [], {}
    groups = identity_folds(heads, sizes.folds, seed=seed)
    for fold, people in enumerate(tqdm(groups, desc="Table 5.4 folds", disable=not progress)):
        tr, va, te = fold_indices(heads.identity, people, seed + fold)
        group = _fit_all(
            net_spec,
            (subset(pre_all, tr), noisy[tr]),
            (subset(pre_all, va), noisy[va]),
            PrefixFeatures(pre_all.features[torch.as_tensor(te)]),
            sizes,
            seed + fold,
            {"fold": fold},
            granularity="image",
            mirror_targets=lambda t: -t,  # a mirrored head has the opposite yaw
        )
        for f in group:
            err = np.abs(f.predictions[:, 0] - yaw[te, 0])
            found = detection_masks(f, "image")
            prec = rec = np.nan
            if found is not None and mask[tr].any():
                prec, rec = (100 * v for v in outlier_precision_recall(found, mask[tr]))
            rows.append(
                {
                    "fold": fold,
                    "method": f.method,
                    "MAE": float(err.mean()),
                    "RMSE": float(np.sqrt(np.mean(err**2))),
                    "called_outliers": np.nan if found is None else 100 * float(found.mean()),
                    "precision": prec,
                    "recall": rec,
                    "seconds": round(f.seconds, 2),
                }
            )
            f.info.update(errors=err, test_rows=te, train_rows=tr, train_outliers=mask[tr])
            fits[(fold, f.method)] = f
    return pd.DataFrame(rows), fits
