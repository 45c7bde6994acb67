"""The experiments of thesis chapter 4 (§4.5): Tables 4.1, 4.2 and 4.4, run by notebook 04.

What the thesis did, and what is done here:

* **Table 4.1** compares seven head-pose regressors on Biwi: the mean pose, HOG-SVR, HOG-IR,
  VGG-SVR, VGG-IR, VGG-FCL-FT and the proposal VGG-IR-FT (K = 2). Here they run on the
  synthetic ``biwi`` heads of :mod:`hri_workbench.data.faces` with the VGG-16 topology of the
  regression core, pretrained on the classification pretext task instead of ImageNet
  (:mod:`.pretraining`). :func:`fit_predict` builds and trains each method; a *run* is one
  identity-disjoint split (train / validation / test = 60 / 20 / 20 % of the people, "no person
  appears both in training and test sets") and one seed of every method.
* **The fold protocol** of the ``full`` profile (:func:`fold_protocol`): the thesis ran HOG-SVR
  on 8 identity-disjoint folds, ordered the folds by their MSE, and kept "the best performing
  fold for the HOG-based methods and the median performing fold for the VGG-based methods",
  with 20 % of each training set as validation.
* **Table 4.2**: the proposal with K ∈ {1, 2, 5, 10} on ``biwi``, ``s2g`` (two Gaussians of
  poses around ±(35°, 60°, 0°)) and ``ssv`` (side views only) heads.
* **Table 4.4**: the proposal trained on 20 … 100 % of the training set, drawn at random.

Every size (images, runs, K of the baselines, outer iterations) is a field of
:class:`Chapter4Sizes`, ``hw.profile().inverse``. The thesis's numbers are in
:data:`THESIS_TABLE_4_1`, :data:`THESIS_TABLE_4_2` and :data:`THESIS_TABLE_4_4`.

Library calls: the SVRs, scalers, PCA and K-means are scikit-learn, the HOG is scikit-image,
the networks torch; the GLLiM and the deep inverse regression are ours (:mod:`.gllim`,
:mod:`.deep_ir`). This module only wires them together and keeps the results.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .sizes import Chapter4Sizes

__all__ = [
    "ANGLES",
    "CNN_METHODS",
    "HOG_METHODS",
    "METHODS",
    "THESIS_TABLE_4_1",
    "THESIS_TABLE_4_2",
    "THESIS_TABLE_4_4",
    "Chapter4Sizes",
    "FitResult",
    "Setup",
    "fit_predict",
    "fold_indices",
    "fold_protocol",
    "identity_folds",
    "pooled_errors",
    "results_frame",
    "run_methods",
    "run_table_4_1",
    "run_table_4_2",
    "run_table_4_4",
    "split_train_val_test",
    "subsample",
    "summary_table",
    "table_4_2_data",
]

ANGLES = ("pitch", "yaw", "roll")

#: Table 4.1's rows, in its order. "VGG" is the VGG-16 topology of the regression core.
METHODS = (
    "(0°, 0°, 0°)",
    "HOG-SVR",
    "HOG-IR",
    "VGG-SVR",
    "VGG-IR",
    "VGG-FCL-FT",
    "VGG-IR-FT",
)
HOG_METHODS = ("HOG-SVR", "HOG-IR")
CNN_METHODS = ("VGG-SVR", "VGG-IR", "VGG-FCL-FT", "VGG-IR-FT")

#: Table 4.1 of the thesis (Biwi, MAE in degrees): pitch, yaw, roll, mean.
THESIS_TABLE_4_1 = pd.DataFrame(
    [
        [23.92, 28.50, 8.48, 20.30],
        [8.50, 6.45, 5.04, 6.66],
        [6.39, 5.69, 4.77, 5.62],
        [10.60, 19.34, 7.79, 12.57],
        [15.26, 26.79, 10.76, 17.60],
        [5.65, 4.44, 2.93, 4.34],
        [4.68, 3.12, 3.07, 3.62],
    ],
    index=pd.Index(METHODS, name="method"),
    columns=[*ANGLES, "mean"],
)

#: Table 4.2 of the thesis: VGG-IR-FT's pitch/yaw/roll MAE per data set and K.
THESIS_TABLE_4_2 = pd.DataFrame(
    [
        ["biwi", 1, 5.12, 3.45, 3.39],
        ["biwi", 2, 4.68, 3.12, 3.07],
        ["biwi", 5, 5.55, 3.74, 4.01],
        ["biwi", 10, 5.93, 3.45, 3.99],
        ["s2g", 1, 2.87, 3.54, 1.65],
        ["s2g", 2, 2.53, 3.36, 1.97],
        ["s2g", 5, 2.63, 3.33, 1.94],
        ["s2g", 10, 2.89, 3.35, 2.06],
        ["ssv", 1, 3.12, 3.75, 2.01],
        ["ssv", 2, 2.86, 3.83, 2.04],
        ["ssv", 5, 2.77, 4.12, 1.95],
        ["ssv", 10, 2.74, 3.91, 2.18],
    ],
    columns=["dataset", "K", *ANGLES],
).set_index(["dataset", "K"])
THESIS_TABLE_4_2["mean"] = THESIS_TABLE_4_2[list(ANGLES)].mean(axis=1).round(2)

#: Table 4.4 of the thesis: VGG-IR-FT on a fraction of the Biwi training set.
THESIS_TABLE_4_4 = pd.DataFrame(
    [
        [0.2, 9.36, 7.00, 6.19, 7.55],
        [0.4, 6.2, 5.00, 5.14, 5.45],
        [0.6, 6.33, 4.33, 4.18, 4.95],
        [0.8, 5.49, 3.77, 4.12, 4.46],
        [1.0, 4.68, 3.12, 3.07, 3.62],
    ],
    columns=["fraction", *ANGLES, "mean"],
).set_index("fraction")


# --------------------------------------------------------------------------------------------
# sizes


# --------------------------------------------------------------------------------------------
# splits


def split_train_val_test(data, seed: int = 0):
    """Identity-disjoint train / validation / test parts of 60 / 20 / 20 % of the people."""
    from ..data.faces import identity_split

    return identity_split(data, (0.6, 0.2, 0.2), seed=seed)


def identity_folds(data, n_folds: int, seed: int = 0) -> list[np.ndarray]:
    """The people of ``data`` dealt into ``n_folds`` disjoint test groups (arrays of identities).

    Raises
    ------
    ValueError
        With fewer people than folds.
    """
    people = np.unique(data.identity)
    if isinstance(n_folds, bool) or not isinstance(n_folds, int) or n_folds < 2:
        raise ValueError(f"n_folds must be an integer >= 2, got {n_folds!r}")
    if len(people) < n_folds:
        raise ValueError(f"{len(people)} identities cannot fill {n_folds} folds")
    people = np.random.default_rng(seed).permutation(people)
    return [np.sort(g) for g in np.array_split(people, n_folds)]


def fold_indices(identity, test_people, seed: int) -> tuple[np.ndarray, ...]:
    """Row indices (train, validation, test) of one fold: the test people's rows, and the
    others' split by person with 20 % of them validating (§4.5: "we used 20% of the training
    set as validation set")."""
    identity = np.asarray(identity)
    is_test = np.isin(identity, test_people)
    people = np.random.default_rng(seed).permutation(np.unique(identity[~is_test]))
    val_people = people[: max(1, round(0.2 * len(people)))]
    is_val = ~is_test & np.isin(identity, val_people)
    return np.flatnonzero(~is_test & ~is_val), np.flatnonzero(is_val), np.flatnonzero(is_test)


def _fold_parts(data, test_people: np.ndarray, seed: int):
    """(train, validation, test) of one fold (:func:`fold_indices`)."""
    return tuple(data[idx] for idx in fold_indices(data.identity, test_people, seed))


def fold_protocol(
    data,
    n_folds: int = 8,
    seed: int = 0,
    *,
    score: Callable | None = None,
    progress: bool = True,
) -> dict:
    """§4.5's fair partition: HOG-SVR on every fold, folds ordered by their test MSE.

    Parameters
    ----------
    data : HeadPoseData
    n_folds : int
        Identity-disjoint folds (the thesis: 8, of 21 training and 3 test videos).
    score : callable, optional
        ``score(train, val, test) -> float``, the test MSE of one fold; default HOG-SVR
        (:func:`~.baselines.make_hog_svr`) trained on train + validation.

    Returns
    -------
    dict
        ``folds`` (list of (train, val, test)), ``mse`` (per fold), ``order`` (folds from the
        lowest MSE), ``hog`` (index of the best fold, for the HOG methods) and ``cnn`` (the
        median fold, for the VGG methods; the lower median with an even number of folds).
    """
    from tqdm.auto import tqdm

    if score is None:
        score = _hog_svr_mse
    groups = identity_folds(data, n_folds, seed)
    folds = [_fold_parts(data, g, seed + i) for i, g in enumerate(groups)]
    mse = [
        float(score(*f)) for f in tqdm(folds, desc="fold protocol (HOG-SVR)", disable=not progress)
    ]
    order = [int(i) for i in np.argsort(mse, kind="stable")]
    return {
        "folds": folds,
        "mse": mse,
        "order": order,
        "hog": order[0],
        "cnn": order[(len(order) - 1) // 2],
    }


def _hog_svr_mse(train, val, test) -> float:
    from .baselines import make_hog_svr

    images = np.concatenate([train.images, val.images])
    pose = np.concatenate([train.pose, val.pose])
    pred = make_hog_svr().fit(images, pose).predict(test.images)
    return float(np.mean((pred - test.pose) ** 2))


def subsample(data, fraction: float, seed: int = 0):
    """A random ``fraction`` of the images of ``data`` (Table 4.4's down-sampling)."""
    if not 0 < fraction <= 1:
        raise ValueError(f"fraction must be in (0, 1], got {fraction!r}")
    n = max(1, round(fraction * len(data)))
    if n == len(data):
        return data
    idx = np.sort(np.random.default_rng(seed).choice(len(data), n, replace=False))
    return data[idx]


# --------------------------------------------------------------------------------------------
# the methods


@dataclass
class Setup:
    """What every method of a run shares.

    Attributes
    ----------
    backbone : BackboneConfig
        The VGG-16 of the regression core (its ``input_size`` and ``output_dim`` are set from
        the data).
    pretrained : dict
        Trunk weights of :func:`~.pretraining.pretrain_classification`.
    sizes : Chapter4Sizes
    batch_size, max_epochs, patience : int
        VGG-FCL-FT's training (``hw.profile().regression``).
    fcl_lr, ir_lr : float
        Learning rates of VGG-FCL-FT (10⁻³, as notebook 01 and §4.5's FCL baseline) and of the
        M-network steps (10⁻⁴, :class:`~.deep_ir.DeepIRConfig`'s default).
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
    fcl_lr: float = 1e-3
    ir_lr: float = 1e-4
    n_jobs: int = 1
    progress: bool = False
    _features: dict = field(default_factory=dict, repr=False)

    def deep_ir_config(self, n_components: int, seed: int, n_train: int | None = None):
        """The :class:`~.deep_ir.DeepIRConfig` of the proposal with K = ``n_components``.

        Its projection has §4.5's 512 dimensions when there are at least 4 × 512 training
        images (the thesis's Biwi folds had about 10 000), else a quarter of ``n_train``: the
        whitened PCA scores of a small training set are mostly noise dimensions blown up to unit
        variance. Measured on the ``class`` profile's 1500-image ``biwi`` set (900 training
        images), the GLLiM without fine-tuning (K = 1): test MAE 30.3° with 512 dimensions,
        18.8° with 256, 18.4° with 128 (the mean pose: about 18.4°)."""
        from ..regression.deep_ir import DeepIRConfig
        from ..regression.training import TrainConfig

        s = self.sizes
        step = TrainConfig(
            optimizer="adam",
            lr=self.ir_lr,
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
            seed=seed,
            progress=self.progress,
        )

    def pretrained_net(self, image_size: int):
        """The pretrained network (not fine-tuned), for VGG-SVR."""
        from ..regression.pretraining import build_pretrained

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
    from .baselines import CNNFeatures, HOGPyramid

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
) -> FitResult:
    """Fit one of :data:`METHODS` and predict the test poses.

    Parameters
    ----------
    method : str
        A name of :data:`METHODS`.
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

    Returns
    -------
    FitResult
    """
    from ..regression.deep_ir import DeepInverseRegressor
    from ..regression.metrics import mae_per_angle
    from ..regression.training import TrainConfig
    from ..regression.vanilla import DeepRegressor, mean_pose_baseline
    from . import baselines as bl

    if method not in METHODS:
        raise ValueError(f"method must be one of {list(METHODS)}, got {method!r}")
    s = setup.sizes
    start = time.perf_counter()
    key = split_key if split_key is not None else object()
    model = None
    if method == "(0°, 0°, 0°)":
        model = mean_pose_baseline(len(ANGLES)).fit(np.zeros((len(train), 1)), train.pose)
        pred = model.predict(np.zeros((len(test), 1)))
    elif method == "VGG-IR":  # "our inverse regression model [...] without the M-network step"
        k = n_components or s.vgg_ir_components
        cfg = dataclasses.replace(setup.deep_ir_config(k, seed, len(train)), max_outer=0)
        model = DeepInverseRegressor(setup.backbone, cfg, pretrained=setup.pretrained)
        model.fit(train.images, train.pose)
        pred = model.predict(test.images)
    elif method in ("HOG-SVR", "HOG-IR", "VGG-SVR"):
        kind = "hog" if method.startswith("HOG") else "cnn"
        f_train, f_test = _features(setup, kind, (train, test), key)
        if method == "HOG-SVR":
            model = bl.make_hog_svr(n_jobs=setup.n_jobs)[1:]
        elif method == "VGG-SVR":
            model = bl.make_cnn_svr(None, n_jobs=setup.n_jobs)[1:]
        else:
            model = bl.make_hog_ir(n_components or s.hog_ir_components, random_state=seed)[1:]
        model.fit(f_train, train.pose)
        pred = model.predict(f_test)
    elif method == "VGG-FCL-FT":
        from ..data.faces import pose_mirror_targets

        cfg = TrainConfig(
            lr=setup.fcl_lr,
            batch_size=setup.batch_size,
            max_epochs=setup.max_epochs,
            patience=setup.patience,
            mirror=True,
            seed=seed,
            progress=setup.progress,
        )
        model = DeepRegressor(
            setup.backbone, cfg, pretrained=setup.pretrained, mirror_targets=pose_mirror_targets
        )
        model.fit(train.images, train.pose, val.images, val.pose)
        pred = model.predict(test.images)
    else:  # VGG-IR-FT
        k = n_components or s.proposal_components
        model = DeepInverseRegressor(
            setup.backbone, setup.deep_ir_config(k, seed, len(train)), pretrained=setup.pretrained
        )
        model.fit(train.images, train.pose, val.images, val.pose)
        pred = model.predict(test.images)
    pred = np.asarray(pred, dtype=np.float64)
    errors = np.abs(pred - test.pose).mean(axis=1)
    return FitResult(
        method=method,
        predictions=pred,
        errors=errors,
        mae=mae_per_angle(pred, test.pose, names=ANGLES),
        seconds=time.perf_counter() - start,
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
    """:func:`fit_predict` for each method on one split; models are dropped (to keep memory
    flat) except those named in ``keep_models``."""
    key = split_key if split_key is not None else object()
    out = []
    for m in methods:
        r = fit_predict(m, train, val, test, setup, seed=seed, split_key=key, info=info)
        if m not in keep_models:
            r.model = None
        out.append(r)
    setup._features.clear()
    return out


# --------------------------------------------------------------------------------------------
# tables


def results_frame(results: Sequence[FitResult]) -> pd.DataFrame:
    """One row per fit: its ``info`` fields, the method, the MAE per angle and the mean, and
    the seconds."""
    rows = []
    for r in results:
        rows.append(
            {**r.info, "method": r.method, **r.mae.to_dict(), "seconds": round(r.seconds, 2)}
        )
    return pd.DataFrame(rows)


def summary_table(frame: pd.DataFrame, by: str | Sequence[str], digits: int = 2) -> pd.DataFrame:
    """Mean ± std over runs of each angle's MAE and their mean, grouped by ``by``.

    Returns the ``"mean ± std"`` texts (one column per angle and ``mean``) with a ``runs``
    column; ``attrs["mean"]`` and ``attrs["std"]`` hold the numbers.
    """
    from ..stats.tables import mean_std

    cols = [*ANGLES, "mean"]
    texts, means, stds = {}, {}, {}
    runs = None
    for c in cols:
        t = mean_std(frame, c, by, digits=digits)
        texts[c], means[c], stds[c] = t["text"], t["mean"], t["std"]
        runs = t["runs"]
    out = pd.DataFrame(texts)
    out.insert(0, "runs", runs)
    out.attrs["mean"] = pd.DataFrame(means)
    out.attrs["std"] = pd.DataFrame(stds)
    return out


# --------------------------------------------------------------------------------------------
# the three experiments


def _bar(total: int, desc: str, progress: bool):
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, disable=not progress)


def run_table_4_1(
    heads, setup: Setup, methods: Sequence[str] = METHODS, *, progress: bool = True
) -> list[FitResult]:
    """Table 4.1: every method, ``setup.sizes.runs`` times.

    Without folds (``sizes.folds`` None), run r splits the people at random (seed r) and every
    method sees the same split, so that all the methods' errors are paired. With folds, the
    fold protocol (:func:`fold_protocol`) picks the best fold for the HOG methods and the median
    fold for the others (the mean pose included), and the runs differ by their seeds only.
    """
    s = setup.sizes
    if s.folds:
        protocol = fold_protocol(heads, s.folds, seed=0, progress=progress)
        fold_of = {m: protocol["hog"] if m in HOG_METHODS else protocol["cnn"] for m in methods}
    results = []
    bar = _bar(s.runs * len(methods), "Table 4.1", progress)
    for run in range(s.runs):
        if not s.folds:
            parts = split_train_val_test(heads, seed=run)
        for m in methods:
            if s.folds:
                parts = protocol["folds"][fold_of[m]]
                key = ("fold", fold_of[m])
                info = {"run": run, "fold": fold_of[m]}
            else:
                key, info = ("split", run), {"run": run}
            bar.set_postfix(method=m, run=run)
            r = fit_predict(m, *parts, setup, seed=run, split_key=key, info=info)
            if m != "VGG-IR-FT":
                r.model = None
            results.append(r)
            bar.update(1)
        setup._features.clear()
    bar.close()
    return results


def table_4_2_data(name: str, sizes: Chapter4Sizes, image_size: int, n_images: int | None = None):
    """The heads of one data set of Table 4.2 (``sizes.k_images`` of ``sizes.k_identities``
    people, pose sampler ``name``; rendered once, then cached)."""
    from ..data.faces import render_heads

    return render_heads(
        sizes.k_images if n_images is None else n_images,
        n_identities=sizes.k_identities,
        pose=name,
        image_size=image_size,
        seed=42,
        progress=False,
    )


def run_table_4_2(
    setup: Setup,
    image_size: int,
    *,
    datasets: Sequence[str] = ("biwi", "s2g", "ssv"),
    progress: bool = True,
) -> list[FitResult]:
    """Table 4.2: the proposal with each K of ``sizes.k_values`` on each data set.

    Each data set is ``sizes.k_images`` heads of ``sizes.k_identities`` people rendered with its
    pose sampler (:mod:`hri_workbench.data.faces.poses`: ``s2g`` two Gaussians around
    ±(35°, 60°, 0°), ``ssv`` the uniform poses without the frontal ones); run r splits its
    people with seed r and seeds the model with r.
    """
    s = setup.sizes
    results = []
    bar = _bar(len(datasets) * len(s.k_values) * s.k_runs, "Table 4.2", progress)
    for name in datasets:
        data = table_4_2_data(name, s, image_size)
        for run in range(s.k_runs):
            parts = split_train_val_test(data, seed=run)
            for k in s.k_values:
                bar.set_postfix(dataset=name, K=k, run=run)
                r = fit_predict(
                    "VGG-IR-FT",
                    *parts,
                    setup,
                    seed=run,
                    n_components=k,
                    info={"dataset": name, "K": k, "run": run},
                )
                r.model = None
                results.append(r)
                bar.update(1)
    bar.close()
    return results


def run_table_4_4(
    heads,
    setup: Setup,
    *,
    image_size: int | None = None,
    done: Sequence[FitResult] = (),
    progress: bool = True,
) -> list[FitResult]:
    """Table 4.4: the proposal (K = ``sizes.proposal_components``) trained on each fraction of
    ``sizes.fractions`` of a training set, validated and tested as its split's.

    The training set is Table 4.1's split r of ``heads`` (r < ``sizes.fraction_runs``), or,
    when ``sizes.fraction_images`` is set, split r of the ``biwi`` set of that size
    (:func:`table_4_2_data`, rendered at ``image_size``). A fraction of 1 is then Table 4.1's
    VGG-IR-FT of run r, or Table 4.2's (biwi, K = 2) cell of run r: when ``done`` holds it (same
    split, same seed, so the very same computation), it is reused instead of trained again.
    """
    s = setup.sizes
    if s.fraction_images is None and s.folds:
        raise ValueError(
            "Table 4.4 down-samples one random identity split; with the fold protocol set "
            "sizes.fraction_images, or use run_table_4_1's median fold by hand"
        )
    if s.fraction_images is None:
        data = heads
        same = [r for r in done if "dataset" not in r.info and "fraction" not in r.info]
    else:
        if image_size is None:
            raise ValueError("image_size is needed to render the biwi set of Table 4.4")
        data = table_4_2_data("biwi", s, image_size, n_images=s.fraction_images)
        same = (
            [
                r
                for r in done
                if r.info.get("dataset") == "biwi" and r.info.get("K") == s.proposal_components
            ]
            if s.fraction_images == s.k_images
            else []
        )
    reuse = {r.info.get("run"): r for r in same if r.method == "VGG-IR-FT"}
    results = []
    bar = _bar(len(s.fractions) * s.fraction_runs, "Table 4.4", progress)
    for run in range(s.fraction_runs):
        train, val, test = split_train_val_test(data, seed=run)
        for i, frac in enumerate(s.fractions):
            bar.set_postfix(fraction=frac, run=run)
            info = {"fraction": frac, "run": run}
            if frac == 1.0 and run in reuse:
                old = reuse[run]
                r = dataclasses.replace(old, model=None, info={**old.info, **info})
            else:
                part = subsample(train, frac, seed=1000 * run + i)
                r = fit_predict("VGG-IR-FT", part, val, test, setup, seed=run, info=info)
                r.model = None
            r.info["train_images"] = round(frac * len(train))
            results.append(r)
            bar.update(1)
    bar.close()
    return results


def pooled_errors(results: Sequence[FitResult], methods: Sequence[str]) -> dict[str, np.ndarray]:
    """Per-image errors of ``methods`` concatenated over runs, paired image by image.

    Raises
    ------
    ValueError
        When a method lacks a run the others have, or two methods were tested on different
        numbers of images in a run (then they are not paired: the fold protocol tests the HOG
        methods on another fold).
    """
    by = {}
    for r in results:
        by.setdefault(r.method, {})[r.info.get("run", 0)] = r.errors
    missing = [m for m in methods if m not in by]
    if missing:
        raise ValueError(f"no results for {missing}")
    runs = sorted(by[methods[0]])
    out = {}
    for m in methods:
        if sorted(by[m]) != runs:
            raise ValueError(f"{m} has runs {sorted(by[m])}, {methods[0]} has {runs}")
        for run in runs:
            if len(by[m][run]) != len(by[methods[0]][run]):
                raise ValueError(
                    f"{m} and {methods[0]} were tested on different images in run {run} "
                    f"({len(by[m][run])} and {len(by[methods[0]][run])}): not paired"
                )
        out[m] = np.concatenate([by[m][run] for run in runs])
    return out
