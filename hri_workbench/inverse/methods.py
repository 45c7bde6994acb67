"""The seven regressors of Table 4.1 (§4.5), each fitted and tested once on one split.

:func:`fit_predict` builds, trains and tests one method of :data:`~.thesis.METHODS` on
identity-disjoint (train, validation, test) parts, from what every method of a run shares
(:class:`Setup`: the pretrained backbone, the sizes, the training settings), and returns a
:class:`FitResult` (predictions, per-image errors, MAE per angle). Each method has its own
``_fit_*`` function below, in Table 4.1's order:

* "(0°, 0°, 0°)": the mean-pose estimator (:func:`~hri_workbench.regression.vanilla.
  mean_pose_baseline`);
* HOG-SVR, HOG-IR, VGG-SVR: a regressor on fixed HOG or pretrained-network features
  (:mod:`.baselines`), the features computed once per split for the methods that share them;
* VGG-IR: the proposal "without performing the M-network step" (``max_outer=0``);
* VGG-FCL-FT: vanilla deep regression (:class:`~hri_workbench.regression.vanilla.DeepRegressor`);
* VGG-IR-FT: the proposal (:class:`~hri_workbench.regression.deep_ir.DeepInverseRegressor`).

:func:`run_methods` fits several methods on one split.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..data.faces import pose_mirror_targets
from ..regression.deep_ir import DeepInverseRegressor, DeepIRConfig
from ..regression.metrics import mae_per_angle
from ..regression.pretraining import build_pretrained
from ..regression.training import TrainConfig
from ..regression.vanilla import DeepRegressor, mean_pose_baseline
from ..validation import check_choice
from .baselines import CNNFeatures, HOGPyramid, make_cnn_svr, make_hog_ir, make_hog_svr
from .sizes import Chapter4Sizes
from .thesis import ANGLES, METHODS

__all__ = ["FitResult", "Setup", "fit_predict", "fit_result", "run_methods"]


@dataclass
class Setup:
    """What every method of a run shares.

    Attributes
    ----------
    backbone : BackboneConfig
        The VGG-16 of the regression core (its ``input_size`` and ``output_dim`` are set from
        the data).
    pretrained : dict
        Trunk weights of :func:`~hri_workbench.regression.pretraining.pretrain_classification`.
    sizes : Chapter4Sizes
    batch_size, max_epochs, patience : int
        VGG-FCL-FT's training (``hw.profile().regression``).
    fcl_optimizer, fcl_lr, fcl_lr_decay, fcl_head_epochs : str, float, float, int
        VGG-FCL-FT as §4.5 trained it: "SGD optimizer, a learning rate of 10⁻³ and a learning
        decay of 0.5 every 3 epochs", "for 3 epochs only the last layer and then the last four
        layers" (here: REG alone for ``fcl_head_epochs`` = 3 epochs, then the backbone's
        fine-tuned layers, from ``finetune_from``, with early stopping). The thesis gives no
        momentum: SGD's is :class:`~hri_workbench.regression.training.TrainConfig`'s 0.9, with
        Nesterov's update, as the authors' SGD of the same chapter (DMLIR ``deepMLIR.py``).
    fcl_mirror : bool
        Mirror VGG-FCL-FT's training images; False: neither the thesis's chapter 4 nor the
        authors' DMLIR code mirrors, and VGG-IR-FT cannot (its feature-space targets have no
        mirror rule), so that both methods see the same images.
    ir_lr : float
        Learning rate of the M-network steps, 0.1 with SGD and Nesterov momentum 0.9 (DMLIR
        ``deepMLIR.py``; the thesis gives none), the
        :class:`~hri_workbench.regression.deep_ir.DeepIRConfig` default.
    whiten_pca : bool
        ``DeepIRConfig.whiten_pca`` of the IR methods (False: the raw PCA scores, as the thesis
        and the authors' code).
    n_jobs : int
        Parallel SVRs (one per angle).
    progress : bool
    """

    backbone: object
    pretrained: dict
    sizes: Chapter4Sizes
    batch_size: int = 64
    max_epochs: int = 25
    patience: int = 5
    fcl_optimizer: str = "sgd"  # §4.5
    fcl_lr: float = 1e-3  # §4.5
    fcl_lr_decay: float | None = 0.5  # §4.5: 0.5 every 3 epochs
    fcl_head_epochs: int = 3  # §4.5: 3 epochs of the last layer only
    fcl_mirror: bool = False  # neither §4.5 nor DMLIR mirrors
    ir_lr: float = 0.1  # DMLIR deepMLIR.py: LEARNING_RATE = 1e-01, SGD Nesterov 0.9
    whiten_pca: bool = False  # §4.5 / DMLIR PCA_init.py: raw PCA scores
    n_jobs: int = 1
    progress: bool = False
    _features: dict = field(default_factory=dict, repr=False)

    def deep_ir_config(self, n_components: int, seed: int, n_train: int | None = None):
        """The deep inverse regression config of the proposal with K = ``n_components``.

        Its projection has §4.5's 512 dimensions when there are at least 4 × 512 training
        images (the thesis's Biwi folds had about 10 000), else a quarter of ``n_train``: the
        PCA of a small training set is mostly noise axes (with the old whitened start they were
        blown up to unit variance; measured then on the ``class`` profile's 1500-image ``biwi``
        set, 900 training images, the GLLiM without fine-tuning, K = 1: test MAE 30.3° with 512
        dimensions, 18.8° with 256, 18.4° with 128; the mean pose: about 18.4°). The M-network
        step is the authors' SGD (``ir_lr``, Nesterov momentum 0.9, mini-batches of 128).

        Returns
        -------
        hri_workbench.regression.deep_ir.DeepIRConfig
        """
        s = self.sizes
        step = TrainConfig(
            optimizer="sgd",
            lr=self.ir_lr,
            momentum=0.9,
            nesterov=True,
            batch_size=128,
            max_epochs=s.step_epochs,
            seed=seed,
            progress=False,
        )
        return DeepIRConfig(
            n_components=n_components,
            proj_dim=512 if n_train is None else max(1, min(512, n_train // 4)),
            max_outer=s.max_outer,
            frozen_e_steps=min(s.frozen_e_steps, s.max_outer),
            patience=s.outer_patience,
            network=step,
            whiten_pca=self.whiten_pca,
            seed=seed,
            progress=self.progress,
        )

    def pretrained_net(self, image_size: int):
        """The pretrained network (not fine-tuned), for VGG-SVR."""
        return build_pretrained(
            self.backbone, self.pretrained, input_size=image_size, output_dim=len(ANGLES)
        ).eval()


@dataclass
class FitResult:
    """One method fitted and tested once.

    Attributes
    ----------
    method : str
    predictions : ndarray (N_test, 3)
    errors : ndarray (N_test,)
        Per-image MAE over the three angles (the paired samples of the Wilcoxon tests).
    mae : pandas.Series
        Per angle and their mean.
    seconds : float
        Fit and prediction.
    model : object
        The fitted estimator (a VGG-IR-FT keeps its ``history_``).
    info : dict
        What the row of a results table records besides the errors (run, data set, K, …).
    """

    method: str
    predictions: np.ndarray
    errors: np.ndarray
    mae: pd.Series
    seconds: float
    model: object = None
    info: dict = field(default_factory=dict)


def _features(setup: Setup, kind: str, parts: tuple, key) -> tuple[np.ndarray, ...]:
    """HOG or pretrained-network features of (train, test), computed once per split."""
    cache_key = (kind, key)
    if cache_key not in setup._features:
        train, test = parts
        if kind == "hog":
            t = HOGPyramid(progress=setup.progress)
        else:
            t = CNNFeatures(setup.pretrained_net(train.images.shape[1]))
        setup._features.clear()  # one split at a time: keep memory flat
        setup._features[cache_key] = (t.fit_transform(train.images), t.transform(test.images))
    return setup._features[cache_key]


def _regress_features(kind: str, model, train, test, setup: Setup, key):
    """Fit ``model`` (a pipeline without its feature step) on the split's ``kind`` features."""
    f_train, f_test = _features(setup, kind, (train, test), key)
    model.fit(f_train, train.pose)
    return model, model.predict(f_test)


def _fit_mean_pose(train, val, test, setup, *, seed, n_components, key):
    model = mean_pose_baseline(len(ANGLES)).fit(np.zeros((len(train), 1)), train.pose)
    return model, model.predict(np.zeros((len(test), 1)))


def _fit_hog_svr(train, val, test, setup, *, seed, n_components, key):
    model = make_hog_svr(n_jobs=setup.n_jobs)[1:]
    return _regress_features("hog", model, train, test, setup, key)


def _fit_hog_ir(train, val, test, setup, *, seed, n_components, key):
    k = n_components or setup.sizes.hog_ir_components
    model = make_hog_ir(k, random_state=seed)[1:]
    return _regress_features("hog", model, train, test, setup, key)


def _fit_vgg_svr(train, val, test, setup, *, seed, n_components, key):
    model = make_cnn_svr(None, n_jobs=setup.n_jobs)[1:]
    return _regress_features("cnn", model, train, test, setup, key)


def _fit_vgg_ir(train, val, test, setup, *, seed, n_components, key):
    # "our inverse regression model [...] without performing the M-network step"
    k = n_components or setup.sizes.vgg_ir_components
    cfg = dataclasses.replace(setup.deep_ir_config(k, seed, len(train)), max_outer=0)
    model = DeepInverseRegressor(setup.backbone, cfg, pretrained=setup.pretrained)
    model.fit(train.images, train.pose)
    return model, model.predict(test.images)


def _fit_vgg_fcl_ft(train, val, test, setup, *, seed, n_components, key):
    cfg = TrainConfig(
        optimizer=setup.fcl_optimizer,
        lr=setup.fcl_lr,
        nesterov=setup.fcl_optimizer == "sgd",
        lr_decay=setup.fcl_lr_decay,
        lr_decay_every=3,
        batch_size=setup.batch_size,
        max_epochs=setup.max_epochs,
        patience=setup.patience,
        mirror=setup.fcl_mirror,
        seed=seed,
        progress=setup.progress,
    )
    model = DeepRegressor(
        setup.backbone,
        cfg,
        pretrained=setup.pretrained,
        mirror_targets=pose_mirror_targets if setup.fcl_mirror else None,
        head_epochs=setup.fcl_head_epochs,
    )
    model.fit(train.images, train.pose, val.images, val.pose)
    return model, model.predict(test.images)


def _fit_vgg_ir_ft(train, val, test, setup, *, seed, n_components, key, overrides=None):
    k = n_components or setup.sizes.proposal_components
    cfg = setup.deep_ir_config(k, seed, len(train))
    if overrides:
        overrides = dict(overrides)
        if "proj_dim" in overrides:  # a smaller projection, never a larger one than the Setup's
            overrides["proj_dim"] = min(overrides["proj_dim"], cfg.proj_dim)
        cfg = dataclasses.replace(cfg, **overrides)
    model = DeepInverseRegressor(setup.backbone, cfg, pretrained=setup.pretrained)
    model.fit(train.images, train.pose, val.images, val.pose)
    return model, model.predict(test.images)


#: Each method's ``_fit_*(train, val, test, setup, *, seed, n_components, key)``, which returns
#: (the fitted model, its test predictions).
_FITS = {
    "(0°, 0°, 0°)": _fit_mean_pose,
    "HOG-SVR": _fit_hog_svr,
    "HOG-IR": _fit_hog_ir,
    "VGG-SVR": _fit_vgg_svr,
    "VGG-IR": _fit_vgg_ir,
    "VGG-FCL-FT": _fit_vgg_fcl_ft,
    "VGG-IR-FT": _fit_vgg_ir_ft,
}


def fit_predict(
    method: str,
    train,
    val,
    test,
    setup: Setup,
    *,
    seed: int = 0,
    n_components: int | None = None,
    split_key=None,
    info: dict | None = None,
    ir_overrides: dict | None = None,
) -> FitResult:
    """Fit one of :data:`~.thesis.METHODS` and predict the test poses.

    Parameters
    ----------
    method : str
        A name of :data:`~.thesis.METHODS`.
    train, val, test : HeadPoseData
        Identity-disjoint parts. The validation part early-stops VGG-FCL-FT and VGG-IR-FT;
        the other methods have no validation step (as in the thesis) and do not see it.
    setup : Setup
    seed : int
        Seeds the method (network initialisation, shuffling, K-means).
    n_components : int, optional
        K of the IR methods, instead of the sizes' value.
    split_key : hashable, optional
        Identifies the split, so that HOG and network features are computed once for the two
        methods that share them; None computes them afresh.
    info : dict, optional
        Copied into the result's ``info``.
    ir_overrides : dict, optional
        VGG-IR-FT only: :class:`~hri_workbench.regression.deep_ir.DeepIRConfig` fields that
        replace the Setup's (``proj_dim`` capped by the Setup's), for :mod:`.variants`.

    Returns
    -------
    FitResult
    """
    check_choice(method, "method", METHODS)
    extra = {}
    if ir_overrides:
        if method != "VGG-IR-FT":
            raise ValueError(f"ir_overrides are for VGG-IR-FT, not {method}")
        extra["overrides"] = ir_overrides
    start = time.perf_counter()
    key = split_key if split_key is not None else object()
    model, pred = _FITS[method](
        train, val, test, setup, seed=seed, n_components=n_components, key=key, **extra
    )
    return fit_result(method, model, pred, test, seconds=time.perf_counter() - start, info=info)


def fit_result(
    method: str, model, predictions, test, *, seconds: float, info: dict | None = None
) -> FitResult:
    """The :class:`FitResult` of ``model``'s ``predictions`` of the test poses ``test.pose``."""
    pred = np.asarray(predictions, dtype=np.float64)
    return FitResult(
        method=method,
        predictions=pred,
        errors=np.abs(pred - test.pose).mean(axis=1),
        mae=mae_per_angle(pred, test.pose, names=ANGLES),
        seconds=seconds,
        model=model,
        info=dict(info or {}),
    )


def run_methods(
    methods: Sequence[str],
    train,
    val,
    test,
    setup: Setup,
    *,
    seed: int = 0,
    split_key=None,
    info: dict | None = None,
    keep_models: Sequence[str] = ("VGG-IR-FT",),
) -> list[FitResult]:
    """:func:`fit_predict` for each method on one split.

    The models are dropped (to keep memory flat) except those named in ``keep_models``.
    """
    key = split_key if split_key is not None else object()
    out = []
    for m in methods:
        r = fit_predict(m, train, val, test, setup, seed=seed, split_key=key, info=info)
        if m not in keep_models:
            r.model = None
        out.append(r)
    setup._features.clear()
    return out
