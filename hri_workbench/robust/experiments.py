"""The experiments of thesis chapter 5 (§5.4), run by notebook 05: Fig. 5.8 and Table 5.4.

* **Fig. 5.8** (§5.4.4, facial landmarks): the five landmarks of synthetic faces, their training
  and validation annotations corrupted by NGO, l-UGO or g-UGO outliers
  (:mod:`.outliers`) at a range of rates; L2, Biweight and DeepGUM trained on them
  (:func:`~.fits.fit_robust`) and tested on clean labels: the failure rate (error > 5 %
  of the face width) and, for Biweight and DeepGUM, the precision and recall of the outliers
  they find in the training set. DeepGUM's r is landmark-wise for NGO and l-UGO, image-wise
  for g-UGO (:data:`~.outliers.GRANULARITY`). :func:`residual_mixture` fits the mixture alone
  to a trained network's residuals on labels corrupted anew (the notebook's slider).
* **Tables 5.1–5.2, Fig. 5.3** (§5.4.1, FLD): garment landmarks of the rendered humanoids
  (:mod:`hri_workbench.data.bodies.fashion`) in three subsets, crowd-like annotation noise;
  per-landmark MAE and the failure rate against the threshold (:func:`run_tables_5_1_5_2`,
  :func:`run_fashion`, :func:`failure_curves`).
* **Table 5.3** (§5.4.2, CACD): the age of rendered heads that age
  (:func:`hri_workbench.data.faces.ages.render_aged_heads`), training labels with web-like
  noise (:func:`~.outliers.web_age_labels`); MAE against the true ages (:func:`run_table_5_3`).
* **Table 5.4** (§5.4.3, McGill): yaw over [−90°, 90°] (the ``yaw`` pose sampler) with labels
  corrupted as a two-step labelling goes wrong (:func:`~.outliers.two_step_labels`), k-fold
  cross-validation by person (:func:`hri_workbench.data.faces.identity_folds`); MAE and RMSE
  (± std over the folds) against the true yaw.

Every network of a task shares the same pretrained, frozen CB¹–CB⁴ (:class:`~.fits.Net`), so
their outputs are computed once per data set and every fit trains only the rest. DeepGUM's
initialisation (L2 training until the validation criterion, Algorithm 2) is the L2 baseline
itself — same network, data and seed — so DeepGUM starts from the L2 baseline's weights
instead of training them twice.

Sizes are ``hw.profile().robust`` (:class:`~.sizes.Chapter5Sizes`); the thesis's numbers are
in :mod:`.thesis`. The names of :mod:`.fits` and :mod:`.thesis` that this module used to hold
are re-exported here.
"""

from __future__ import annotations

from copy import copy

import numpy as np
import pandas as pd
import torch

from ..data.faces import fold_indices, identity_folds, identity_split, landmark_mirror_targets
from ..parallel import run_jobs
from ..regression.gum import GaussianUniformMixture
from ..regression.metrics import landmark_failure_rate, outlier_precision_recall
from ..regression.training import PrefixFeatures
from .datasets import real_dataset
from .fits import (
    Net,
    RobustFit,
    detection_masks,
    fit_robust,
    landmark_mirror_weights,
    subset,
)
from .outliers import GRANULARITY, corrupt, two_step_labels, web_age_labels
from .sizes import Chapter5Sizes
from .thesis import THESIS_TABLE_5_4

__all__ = [
    "FASHION_SUBSETS",
    "FIGURE_5_8_VAL_SHARE",
    "FLD_SCORED_VISIBILITY",
    "LABELS",
    "SAFEGUARDED",
    "TABLES_5_1_5_2_SPLIT",
    "TABLE_5_3_SPLIT",
    "THESIS_TABLE_5_4",
    "Chapter5Sizes",
    "Net",
    "RobustFit",
    "detection_masks",
    "failure_curves",
    "figure_5_8_cells",
    "figure_5_8_split",
    "fit_robust",
    "landmark_mirror_weights",
    "residual_mixture",
    "run_clean_seeds",
    "run_fashion",
    "run_figure_5_8",
    "run_table_5_3",
    "run_table_5_4",
    "run_tables_5_1_5_2",
    "subset",
    "table_5_4_fold",
]


# --------------------------------------------------------------------------------------------
# the three methods on one data set


#: The methods of Fig. 5.8 and Table 5.4, in the order of their rows.
_METHODS = ("L2", "Biweight", "DeepGUM")

#: DeepGUM with the mixture's two safeguards that the thesis does not have (the γ cap and the
#: BIC check of :class:`~hri_workbench.regression.gum.GaussianUniformMixture`), a fourth row of
#: Fig. 5.8 when ``run_figure_5_8(..., safeguards=True)``.
SAFEGUARDED = "DeepGUM (safeguards)"

#: Every method a row can have, in row order.
_ALL_METHODS = (*_METHODS, SAFEGUARDED)

#: How the methods of a data set are split into jobs that run side by side: DeepGUM starts from
#: the L2 weights, so they train in one job, one after the other; Biweight trains alone.
_JOB_METHODS = (("L2", "DeepGUM"), ("Biweight",))
_JOB_METHODS_SAFEGUARDED = (("L2", "DeepGUM", SAFEGUARDED), ("Biweight",))


def _fit_all(
    net_spec, train, val, test_inputs, sizes, seed, info, *, reuse=None, methods=_METHODS, **kw
) -> list[RobustFit]:
    """L2, Biweight and DeepGUM on one data set; DeepGUM starts from the L2 weights.

    ``reuse`` holds fits already trained on these very labels (same data, seed and settings),
    by method ("L2", "Biweight"; DeepGUM, whose fit depends on the granularity, by
    "DeepGUM/<granularity>"): they are returned again (copies with ``info`` updated) instead of
    being retrained. An empty dict given is filled in.

    ``methods`` (of "L2", "Biweight", "DeepGUM" and :data:`SAFEGUARDED`) are the fits
    returned, in that order. Every fit seeds itself with ``seed``, so a method's fit does not
    depend on which others train beside it; DeepGUM needs the L2 fit, which is trained for it
    (and not returned unless asked for).
    """
    unknown = set(methods) - set(_ALL_METHODS)
    if unknown or not methods:
        raise ValueError(f"methods must be some of {_ALL_METHODS}, got {tuple(methods)!r}")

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

    fits = {}
    gums = [m for m in ("DeepGUM", SAFEGUARDED) if m in methods]
    if "L2" in methods or gums:
        fits["L2"], l2_state = once("L2", "L2")
    if "Biweight" in methods:
        fits["Biweight"], _ = once("Biweight", "Biweight")
    gran = kw.get("granularity", "image")
    for name in gums:
        # DeepGUM's time includes its initialisation, the L2 training
        safe = name == SAFEGUARDED
        fits[name], _ = once(
            "DeepGUM",
            f"{name}/{gran}",
            fits["L2"].seconds,
            l2_state=l2_state,
            gum_safeguards=safe,
        )
        if safe:
            fits[name] = copy(fits[name])
            fits[name].method, fits[name].info = SAFEGUARDED, dict(fits[name].info)
    return [fits[m] for m in _ALL_METHODS if m in methods]


def _job_cost(methods, n_deepgum: int = 1) -> float:
    """A job's expected length in trainings: L2 and Biweight one each, DeepGUM about two.

    DeepGUM alternates EM steps and SGD trainings (up to ``max_outer``); in the ``class``
    profile's Fig. 5.8 and Table 5.4 it took 1.5 to 3 times an L2 training (on top of the L2
    start, which it includes). Only the order of the costs matters (:func:`~hri_workbench.
    parallel.run_jobs` starts the longest jobs first).
    """
    cost = 0.0
    gums = sum(m in methods for m in ("DeepGUM", SAFEGUARDED))
    if "L2" in methods or gums:
        cost += 1.0
    if "Biweight" in methods:
        cost += 1.0
    cost += 2.0 * n_deepgum * gums
    return cost


def _by_method(fits):
    """(row, fit) pairs sorted into the rows' method order (:data:`_ALL_METHODS`)."""
    return sorted(fits, key=lambda pair: _ALL_METHODS.index(pair[1].method))


#: What the training labels of Tables 5.1–5.4 are: ``"simulated"`` (the synthetic analogue's
#: true labels corrupted by the chapter's noise models) or ``"given"`` (the labels as they are:
#: a real set's own, already noisy, labels, §5.4.1–5.4.3).
LABELS = ("simulated", "given")


def _labels(labels, data) -> str:
    """``labels`` checked; None: "given" on a real data set, "simulated" on a synthetic one."""
    if labels is None:
        return "given" if real_dataset(data) else "simulated"
    if labels not in LABELS:
        raise ValueError(f"labels must be one of {LABELS} or None, got {labels!r}")
    return labels


def _name_dataset(frame: pd.DataFrame, data) -> pd.DataFrame:
    """A last column ``dataset`` naming the real set the rows come from; none if synthetic."""
    name = real_dataset(data)
    if name:
        frame["dataset"] = name
    return frame


# --------------------------------------------------------------------------------------------
# Fig. 5.8


#: The share of [166]'s training-list people that validate in Fig. 5.8 on LFW + NET (20 of the
#: synthetic split's 60 + 20 %).
FIGURE_5_8_VAL_SHARE = 0.25


def figure_5_8_split(faces, seed: int = 0):
    """The (train, validation, test) people of Fig. 5.8: 60 / 20 / 20 %, split with ``seed``.

    On LFW + NET (:class:`~.datasets.LandmarkFaces`) the partition of [166] (§5.4.4): its test
    list is the test set, and :data:`FIGURE_5_8_VAL_SHARE` of its training list's people
    (drawn with ``seed``) validate.
    """
    if real_dataset(faces) == "lfw_net":
        test_people = np.unique(faces.identity[faces.part == "test"])
        tr, va, te = fold_indices(faces.identity, test_people, seed, FIGURE_5_8_VAL_SHARE)
        return faces[tr], faces[va], faces[te]
    return identity_split(faces, (0.6, 0.2, 0.2), seed=seed)


def _figure_5_8_row(fit: RobustFit, kind: str, rate: float, granularity: str, truth, test):
    """One row of Fig. 5.8's table; stores the per-image test errors in ``fit.info``."""
    pred = fit.predictions.reshape(len(test), -1, 2)
    found = detection_masks(fit, granularity)
    prec = rec = np.nan
    if found is not None and truth.any():
        prec, rec = outlier_precision_recall(found, truth)
        prec, rec = 100 * prec, 100 * rec
    fit.info["errors"] = np.linalg.norm(pred - test.landmarks, axis=2).mean(axis=1)
    return {
        "type": kind,
        "rate": rate,
        "method": fit.method,
        "failure_rate": 100 * landmark_failure_rate(pred, test.landmarks, test.face_width),
        "precision": prec,
        "recall": rec,
        "called_outliers": np.nan if found is None else 100 * float(found.mean()),
        "outer_iterations": len(fit.result.outer) if "DeepGUM" in fit.method else np.nan,
        "seconds": round(fit.seconds, 2),
    }


def run_figure_5_8(
    faces,
    net_spec: Net,
    sizes: Chapter5Sizes,
    *,
    seed: int = 0,
    progress: bool = True,
    safeguards=False,
) -> tuple[pd.DataFrame, dict]:
    """Fig. 5.8: each outlier type and rate × L2, Biweight, DeepGUM on ``faces``.

    The people are split 60/20/20 % (train / validation / test, :func:`figure_5_8_split`; on
    LFW + NET, :class:`~.datasets.LandmarkFaces`, [166]'s partition); the
    training and validation annotations are corrupted (the validation set is part of the
    annotated data), the test annotations stay clean. DeepGUM's mixture is eq. 5.1–5.7's;
    ``safeguards`` adds a fourth method, :data:`SAFEGUARDED`, DeepGUM with the mixture's γ cap
    and BIC check (not in the thesis), started from the same L2 weights: ``True`` at every rate,
    a sequence of rates at those only (``sizes.safeguard_rates``: the ``class`` profile trains it
    at 30 % only, for its budget), ``False`` nowhere.

    Returns
    -------
    (pandas.DataFrame, dict)
        One row per (type, rate, method): failure rate (%), precision and recall (%) of the
        outliers found in the training set (NaN for L2, and where undefined), the share of
        outliers, DeepGUM's outer iterations, seconds; and the fits by (type, rate, method),
        whose ``info`` holds the per-image test ``errors`` and the (corrupted)
        ``train_labels`` (N_train, 10) the fit was trained on.
    """
    train, val, test = figure_5_8_split(faces, seed)
    prefixes = {
        "train": net_spec.prefix(train.images, mirror=True),
        "val": net_spec.prefix(val.images, mirror=False),
        "test": net_spec.prefix(test.images, mirror=False),
    }
    cells = [(t, r) for t in sizes.outlier_types for r in sizes.rates]
    guarded = _safeguarded_rates(safeguards, sizes.rates)
    # at rate 0 every type leaves the labels as they are, so L2 and Biweight train once there:
    # the rate-0 cells are one job; every other cell is a job of its own, side by side
    clean = [i for i, (_, rate) in enumerate(cells) if rate == 0]
    groups = ([clean] if clean else []) + [[i] for i in range(len(cells)) if i not in clean]
    # and each group is two jobs: L2 then DeepGUM (which starts from it), and Biweight alone;
    # the longest start first
    shared = {"net_spec": net_spec, "parts": (train, val, test), "prefixes": prefixes}
    jobs, cost = [], []
    for group in groups:
        n_gum = len({GRANULARITY[cells[i][0]] for i in group})  # DeepGUMs a clean group trains
        safe = cells[group[0]][1] in guarded  # a group's cells share their rate
        for methods in _JOB_METHODS_SAFEGUARDED if safe else _JOB_METHODS:
            jobs.append(
                {
                    **shared,
                    "cells": [(i, *cells[i]) for i in group],
                    "sizes": sizes,
                    "seed": seed,
                    "methods": methods,
                }
            )
            cost.append(_job_cost(methods, n_gum))
    done = {i: [] for i in range(len(cells))}
    for result in run_jobs(figure_5_8_cells, jobs, desc="Fig. 5.8", progress=progress, cost=cost):
        for i, pairs in result.items():
            done[i].extend(pairs)
    rows, fits = [], {}
    for i in range(len(cells)):
        for row, f in _by_method(done[i]):
            rows.append(row)
            fits[(row["type"], row["rate"], f.method)] = f
    return _name_dataset(pd.DataFrame(rows), faces), fits


def _safeguarded_rates(safeguards, rates) -> set[float]:
    """The rates at which :func:`run_figure_5_8` trains :data:`SAFEGUARDED`."""
    if isinstance(safeguards, bool):
        return set(rates) if safeguards else set()
    chosen = {float(r) for r in safeguards}
    unknown = sorted(chosen - {float(r) for r in rates})
    if unknown:
        raise ValueError(
            f"safeguards: rates {unknown} are not among Fig. 5.8's rates {tuple(rates)}"
        )
    return chosen


def figure_5_8_cells(
    net_spec: Net,
    parts,
    prefixes: dict,
    cells,
    sizes: Chapter5Sizes,
    seed: int,
    methods=_METHODS,
):
    """Fig. 5.8's (type, rate) ``cells`` ((index, type, rate) triples), one after the other.

    ``methods`` (of L2, Biweight, DeepGUM) are the fits made; every fit seeds itself, so that
    a cell's methods can run in separate jobs and give the fits of a single one.

    Returns
    -------
    dict
        By cell index: the (row, fit) pairs of ``methods``, in the order L2, Biweight,
        DeepGUM. Cells of rate 0 share their L2 and Biweight fits (the labels are the same).
    """
    train, val, test = parts
    size = train.image_size
    clean = {}
    out = {}
    for i, kind, rate in cells:
        y_tr, mask = corrupt(kind, train.landmarks, rate, size, seed=seed + 10 * i)
        y_va, _ = corrupt(kind, val.landmarks, rate, size, seed=seed + 10 * i + 1)
        gran = GRANULARITY[kind]
        truth = mask if gran == "landmark" else mask.any(axis=1)
        labels = y_tr.reshape(len(train), -1)
        group = _fit_all(
            net_spec,
            (prefixes["train"], labels),
            (prefixes["val"], y_va.reshape(len(val), -1)),
            prefixes["test"],
            sizes,
            seed,
            {"type": kind, "rate": rate},
            granularity=gran,
            mirror_targets=landmark_mirror_targets(size),
            mirror_weights=landmark_mirror_weights if gran == "landmark" else None,
            reuse=clean if rate == 0 else None,
            methods=methods,
        )
        out[i] = []
        for f in group:
            f.info["train_labels"] = labels
            out[i].append((_figure_5_8_row(f, kind, rate, gran, truth, test), f))
    return out


def run_clean_seeds(
    faces,
    net_spec: Net,
    sizes: Chapter5Sizes,
    *,
    reuse: dict | None = None,
    methods=("L2", "Biweight"),
    progress: bool = True,
) -> pd.DataFrame:
    """How much one seed says: ``methods`` on Fig. 5.8's clean labels, once per seed.

    Fig. 5.8 trains each method once (seed 0). Here the same people and labels (rate 0, the
    first outlier type's granularity, :func:`figure_5_8_split` with seed 0) are trained again
    with the seeds 1 … ``sizes.clean_seeds`` − 1, which change only the network's initialisation
    of what the pretext did not train, the shuffling and the mirroring: the spread of the
    failure rate over seeds is the noise that a single-seed comparison of the methods (e.g. "the
    biweight is not worse than L2 on clean labels") must be read against. Not in the thesis,
    which reports one training per method.

    Parameters
    ----------
    faces, net_spec, sizes
        As :func:`run_figure_5_8`'s.
    reuse : dict, optional
        :func:`run_figure_5_8`'s fits: their rate-0 fits of the first outlier type are seed 0's
        (the same training), taken instead of training again.
    methods : sequence of str
        Of "L2", "Biweight", "DeepGUM".
    progress : bool

    Returns
    -------
    pandas.DataFrame
        One row per (seed, method): :func:`run_figure_5_8`'s columns and ``seed``.
    """
    kind = sizes.outlier_types[0]
    parts = figure_5_8_split(faces, 0)
    shared = {
        "net_spec": net_spec,
        "parts": parts,
        "prefixes": {
            "train": net_spec.prefix(parts[0].images, mirror=True),
            "val": net_spec.prefix(parts[1].images, mirror=False),
            "test": net_spec.prefix(parts[2].images, mirror=False),
        },
        "cells": [(0, kind, 0.0)],
        "sizes": sizes,
    }
    done, jobs = {}, []
    for seed in range(sizes.clean_seeds):
        for method in methods:
            fit = (reuse or {}).get((kind, 0.0, method)) if seed == 0 else None
            if fit is not None:
                test = parts[2]
                row = _figure_5_8_row(fit, kind, 0.0, GRANULARITY[kind], np.zeros(0, bool), test)
                done[(seed, method)] = row
            else:
                jobs.append(((seed, method), {**shared, "seed": seed, "methods": (method,)}))
    cost = [_job_cost(job["methods"]) for _, job in jobs]
    results = run_jobs(
        figure_5_8_cells, [job for _, job in jobs], desc="clean seeds", progress=progress, cost=cost
    )
    for (key, _), result in zip(jobs, results, strict=True):
        done[key] = result[0][0][0]
    rows = [{"seed": seed, **done[(seed, m)]} for seed in range(sizes.clean_seeds) for m in methods]
    return _name_dataset(pd.DataFrame(rows), faces)


def residual_mixture(
    fit: RobustFit, train_faces, kind: str, rate: float, seed: int = 1, safeguards: bool = False
):
    """The Gaussian-uniform mixture alone, on a trained network's residuals (no training).

    The training landmarks of Fig. 5.8 (``train_faces``, :func:`figure_5_8_split`'s first part)
    are corrupted anew with ``kind`` at ``rate``; the residuals are those labels minus the
    predictions of ``fit``'s network on the training images, and
    :class:`~hri_workbench.regression.gum.GaussianUniformMixture` is fitted to them at the
    granularity of ``kind`` (the E/M part of Algorithm 2).

    Parameters
    ----------
    fit : RobustFit
        A fit of :func:`run_figure_5_8` (its ``info["train_labels"]`` give back its
        predictions).
    train_faces : HeadPoseData
    kind : {"NGO", "l-UGO", "g-UGO"}
    rate : float in [0, 1]
    seed : int
    safeguards : bool
        Switch on the mixture's γ cap and BIC check (not in the thesis; off: eq. 5.1–5.7).

    Returns
    -------
    (ndarray, ndarray, GaussianUniformMixture)
        The residuals (N, 10); the inlier posterior r of each image's first landmark (the
        image's r for image-wise g-UGO); the fitted mixture.
    """
    predictions = fit.info["train_labels"] - fit.train_residuals
    noisy, _ = corrupt(kind, train_faces.landmarks, rate, train_faces.image_size, seed=seed)
    residuals = noisy.reshape(len(train_faces), -1) - predictions
    gran = GRANULARITY[kind]
    gum = GaussianUniformMixture(granularity=gran, cap_gamma=safeguards, bic_check=safeguards).fit(
        residuals
    )
    r = gum.responsibilities_ if gran == "image" else gum.responsibilities_[:, 0]
    return residuals, r, gum


# --------------------------------------------------------------------------------------------
# Table 5.4


def _table_5_4_row(fit: RobustFit, fold: int, errors: np.ndarray, train_outliers: np.ndarray):
    """One row of Table 5.4's per-fold table, from the fit's absolute test errors (°)."""
    found = detection_masks(fit, "image")
    prec = rec = np.nan
    if found is not None and train_outliers.any():
        prec, rec = (100 * v for v in outlier_precision_recall(found, train_outliers))
    return {
        "fold": fold,
        "method": fit.method,
        "MAE": float(errors.mean()),
        "RMSE": float(np.sqrt(np.mean(errors**2))),
        "called_outliers": np.nan if found is None else 100 * float(found.mean()),
        "precision": prec,
        "recall": rec,
        "seconds": round(fit.seconds, 2),
    }


def run_table_5_4(
    heads,
    net_spec: Net,
    sizes: Chapter5Sizes,
    *,
    seed: int = 0,
    progress: bool = True,
    labels: str | None = None,
) -> tuple[pd.DataFrame, dict]:
    """Table 5.4: k-fold cross-validation by person on yaw labels corrupted by two-step labelling.

    The training and validation labels are corrupted by :func:`~.outliers.two_step_labels`; the
    errors are measured against the true yaw of the test people. On McGill
    (:class:`~.datasets.YawHeads`, ``labels`` "given", the default there) the labels are
    McGill's own, already from a two-step labelling (§5.4.3): nothing is corrupted, the errors
    are against the given labels, the folds are by video (the heads' ``identity``), and the
    precision and recall of the outliers found are NaN (the true outliers are unknown). The
    folds are :func:`~hri_workbench.data.faces.identity_folds` (``sizes.folds`` of them, dealt with
    ``seed``), fold i's validation people drawn with ``seed + i``.

    Returns
    -------
    (pandas.DataFrame, dict)
        One row per (fold, method): MAE, RMSE (°), the share of training labels DeepGUM or
        Biweight call outliers with their precision and recall (%), seconds; and the fits by
        (fold, method) (their ``info["errors"]`` are the per-image absolute errors).
    """
    yaw = heads.pose[:, 1:2].astype(np.float64)
    if _labels(labels, heads) == "simulated":
        noisy, mask = two_step_labels(
            yaw[:, 0], sizes.yaw_outlier_rate, seed=seed, noise_std=sizes.yaw_noise_std
        )
    else:
        noisy, mask = yaw[:, 0].copy(), np.zeros(len(yaw), dtype=bool)
    noisy = noisy[:, None]
    pre_all = net_spec.prefix(heads.images, mirror=True)
    groups = identity_folds(heads, sizes.folds, seed=seed)
    shared = {"net_spec": net_spec, "heads": heads, "pre_all": pre_all, "sizes": sizes}
    # each fold is two jobs, L2 then DeepGUM (which starts from it) and Biweight alone; the
    # longest start first
    jobs = [
        {
            **shared,
            "fold": fold,
            "people": people,
            "noisy": noisy,
            "mask": mask,
            "seed": seed,
            "methods": methods,
        }
        for fold, people in enumerate(groups)
        for methods in _JOB_METHODS
    ]
    cost = [_job_cost(job["methods"]) for job in jobs]
    done = run_jobs(table_5_4_fold, jobs, desc="Table 5.4 folds", progress=progress, cost=cost)
    rows, fits = [], {}
    n_jobs = len(_JOB_METHODS)
    for fold in range(len(groups)):
        for row, f in _by_method(p for r in done[n_jobs * fold : n_jobs * (fold + 1)] for p in r):
            rows.append(row)
            fits[(row["fold"], f.method)] = f
    return _name_dataset(pd.DataFrame(rows), heads), fits


def _opposite_yaw(targets):
    """``mirror_targets`` of yaw: a mirrored head has the opposite yaw."""
    return -targets


def table_5_4_fold(
    net_spec: Net, heads, pre_all, sizes, fold, people, noisy, mask, seed, methods=_METHODS
):
    """One fold of Table 5.4: ``methods`` (L2, Biweight and DeepGUM), their rows and fits.

    Every fit seeds itself, so that a fold's methods can run in separate jobs.
    """
    yaw = heads.pose[:, 1:2].astype(np.float64)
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
        mirror_targets=_opposite_yaw,
        methods=methods,
    )
    out = []
    for f in group:
        err = np.abs(f.predictions[:, 0] - yaw[te, 0])
        f.info.update(errors=err, test_rows=te, train_rows=tr, train_outliers=mask[tr])
        out.append((_table_5_4_row(f, fold, err, mask[tr]), f))
    return out


# --------------------------------------------------------------------------------------------
# Table 5.3


#: The people of Table 5.3 in training, validation and test (CACD: 1 800, 80 and 120 of 2 000).
TABLE_5_3_SPLIT = (0.7, 0.1, 0.2)


def _same_age(targets):
    """``mirror_targets`` of an age: a mirrored face is as old."""
    return targets


def run_table_5_3(
    heads,
    ages,
    net_spec: Net,
    sizes: Chapter5Sizes,
    *,
    seed: int = 0,
    progress: bool = True,
    labels: str | None = None,
) -> tuple[pd.DataFrame, dict]:
    """Table 5.3 (§5.4.2): age estimation with web-like label noise; L2, Biweight, DeepGUM.

    The people are split :data:`TABLE_5_3_SPLIT` (with ``seed``); only the training labels are
    corrupted (:func:`~.outliers.web_age_labels`, ``sizes.age_outlier_rate``): CACD's
    validation and test sets were cleaned by hand. DeepGUM's r is image-wise, as in the thesis.
    Dex and DexGUM (age as a classification over years, then the softmax's expected value) are
    not built here.

    On CACD (:class:`~hri_workbench.data.cacd.AgeData`; ``labels`` "given", the default there)
    the training ages are CACD's own, web-noisy ones (§5.4.2): nothing is corrupted; the split is
    the data's ``part`` when it has one (a split file), else by celebrity as above; the errors
    are against the given ages, and the outliers' precision and recall are NaN (unknown).

    Parameters
    ----------
    heads : HeadPoseData or AgeData
        :func:`~hri_workbench.data.faces.ages.render_aged_heads`'s images, or CACD's.
    ages : ndarray (N,)
        Their true (or, on CACD, given) ages (years).
    net_spec : Net
        ``output_dim`` 1.
    sizes : Chapter5Sizes
    seed : int
    progress : bool
    labels : {"simulated", "given"}, optional
        :data:`LABELS`; default "given" on a real set, "simulated" otherwise.

    Returns
    -------
    (pandas.DataFrame, dict)
        One row per method: MAE (years, against the true ages of the test people), the share of
        training labels called outliers and their precision and recall (%), seconds; and the
        fits by method, whose ``info`` holds the test ``errors`` (absolute, years), the
        ``train_rows``, ``test_rows``, the (noisy) ``train_labels`` and ``train_outliers``.
    """
    ages = np.asarray(ages, dtype=np.float64)
    if ages.shape != (len(heads),):
        raise ValueError(f"ages must have shape ({len(heads)},) like heads, got {ages.shape}")
    rows_all = np.arange(len(heads))
    if real_dataset(heads) == "cacd" and (heads.part != "").any():
        tr, va, te = (np.flatnonzero(heads.part == p) for p in ("train", "val", "test"))
        if not (len(tr) and len(va) and len(te)):
            counts = {p: int((heads.part == p).sum()) for p in ("train", "val", "test")}
            raise ValueError(f"CACD's part must give train, val and test images, got {counts}")
    else:
        parts = identity_split(heads, TABLE_5_3_SPLIT, seed=seed)
        people = [np.unique(part.identity) for part in parts]
        tr, va, te = (rows_all[np.isin(heads.identity, p)] for p in people)
    if _labels(labels, heads) == "simulated":
        noisy, mask = _age_labels(ages[tr], sizes.age_outlier_rate, seed)
    else:
        noisy, mask = ages[tr].copy(), np.zeros(len(tr), dtype=bool)
    pre = net_spec.prefix(heads.images, mirror=True)
    shared = {
        "net_spec": net_spec,
        "train": (subset(pre, tr), noisy[:, None]),
        "val": (subset(pre, va), ages[va, None]),
        "test_inputs": PrefixFeatures(pre.features[torch.as_tensor(te)]),
        "sizes": sizes,
        "seed": seed,
        "info": {"task": "age"},
        "granularity": "image",
        "mirror_targets": _same_age,
    }
    jobs = [{**shared, "methods": methods} for methods in _JOB_METHODS]
    cost = [_job_cost(job["methods"]) for job in jobs]
    done = run_jobs(_fit_all, jobs, desc="Table 5.3", progress=progress, cost=cost)
    out_rows, fits = [], {}
    for f in sorted((f for group in done for f in group), key=lambda f: _METHODS.index(f.method)):
        err = np.abs(f.predictions[:, 0] - ages[te])
        f.info.update(
            errors=err, train_rows=tr, test_rows=te, train_labels=noisy, train_outliers=mask
        )
        row = _table_5_4_row(f, 0, err, mask)
        row.pop("fold")
        row.pop("RMSE")
        out_rows.append(row)
        fits[f.method] = f
    return _name_dataset(pd.DataFrame(out_rows), heads), fits


def _age_labels(ages, rate, seed):
    """:func:`~.outliers.web_age_labels` of the training ages, seeded from ``seed``."""
    return web_age_labels(ages, rate, seed=seed + 53)


# --------------------------------------------------------------------------------------------
# Tables 5.1-5.2 and Fig. 5.3


#: The people of Tables 5.1–5.2 in training, validation and test (FLD: ~40K / 5K / 5K images).
TABLES_5_1_5_2_SPLIT = (0.7, 0.15, 0.15)


#: The subsets of Tables 5.1 (upper body) and 5.2 (full and lower body), in the notebook's order.
FASHION_SUBSETS = ("upper", "full", "lower")

#: The visibility codes of FLD's test landmarks that Tables 5.1–5.2 score: 0 visible and
#: 1 occluded; 2 (truncated: outside the image, at (0, 0) in the file) is left out. The thesis
#: and the authors' code do not say; every landmark is trained on as given (§A.2, Fig. A.3).
FLD_SCORED_VISIBILITY = (0, 1)


def run_fashion(
    bodies,
    subset: str,
    net_spec_for,
    sizes: Chapter5Sizes,
    *,
    seed: int = 0,
    progress: bool = True,
    labels: str | None = None,
) -> tuple[pd.DataFrame, dict, object]:
    """One subset of Tables 5.1–5.2 (§5.4.1): L2, Biweight and DeepGUM on fashion landmarks.

    The body images are cut to the subset's garments
    (:func:`hri_workbench.data.bodies.fashion.fashion_subset`); the people are split
    :data:`TABLES_5_1_5_2_SPLIT` with ``seed``; the training and validation labels get the
    crowd-like noise of :func:`~hri_workbench.data.bodies.fashion.crowd_noise`
    (``sizes.fashion_misplaced``, ``sizes.fashion_swapped``: FLD's labels are all crowd-made),
    the test labels stay clean. DeepGUM's r is landmark-wise, as in the thesis.
    :func:`run_tables_5_1_5_2` runs several subsets in one batch of jobs.

    On FLD (``bodies`` a dict of :class:`~hri_workbench.data.fld.FashionLandmarkData` by subset,
    :func:`~.datasets.fashion_bodies`; ``labels`` "given", the default there) the labels are
    FLD's own, crowd-made (§5.4.1): no simulated noise; FLD's official split (``part``); every
    landmark is trained on as given and the test errors count the landmarks whose visibility is
    in :data:`FLD_SCORED_VISIBILITY` (the others are NaN in ``info["errors"]``); the outliers'
    precision and recall are NaN (unknown).

    Parameters
    ----------
    bodies : BodyPoseData or dict
    subset : {"upper", "lower", "full"}
    net_spec_for : callable
        ``net_spec_for(output_dim)`` gives the :class:`~.fits.Net` of the subset.
    sizes : Chapter5Sizes
    seed : int
    progress : bool
    labels : {"simulated", "given"}, optional
        :data:`LABELS`; default "given" on FLD, "simulated" on the rendered bodies.

    Returns
    -------
    (pandas.DataFrame, dict, FashionData)
        One row per method: the mean landmark error (pixels) per landmark and on average
        ("Avg."), the share of training landmarks called outliers with their precision and
        recall (%), seconds; the fits by method (``info["errors"]``: the (N_test, K) errors in
        pixels); and the test images (for Fig. 5.4).
    """
    rows, fits, tests = run_tables_5_1_5_2(
        bodies, net_spec_for, sizes, subsets=(subset,), seed=seed, progress=progress, labels=labels
    )
    return rows, fits[subset], tests[subset]


def run_tables_5_1_5_2(
    bodies,
    net_spec_for,
    sizes: Chapter5Sizes,
    *,
    subsets=FASHION_SUBSETS,
    seed: int = 0,
    progress: bool = True,
    labels: str | None = None,
) -> tuple[pd.DataFrame, dict, dict]:
    """Tables 5.1–5.2: :func:`run_fashion` for every subset, their trainings in one batch.

    Every subset's two jobs (L2 then DeepGUM, which starts from it; and Biweight) go to
    :func:`~hri_workbench.parallel.run_jobs` together, the longest first, so that no worker
    waits for a subset's DeepGUM while the next subset could train (run one subset at a time,
    a worker idles for most of each subset's DeepGUM). Each fit seeds itself, so the results
    are those of :func:`run_fashion` subset by subset.

    Returns
    -------
    (pandas.DataFrame, dict, dict)
        :func:`run_fashion`'s rows of every subset (column ``subset``), and its fits and test
        images by subset.
    """
    unknown = [s for s in subsets if s not in FASHION_SUBSETS]
    if unknown or not subsets:
        raise ValueError(f"subsets must be some of {FASHION_SUBSETS}, got {tuple(subsets)!r}")
    labels = _labels(labels, bodies)
    setups = {s: _fashion_setup(bodies, s, net_spec_for, sizes, seed, labels) for s in subsets}
    jobs, cost, owner = [], [], []
    for s, (shared, *_) in setups.items():
        for methods in _JOB_METHODS:
            jobs.append({**shared, "methods": methods})
            cost.append(_job_cost(methods))
            owner.append(s)
    name = "Tables 5.1-5.2" + (f" {subsets[0]}" if len(subsets) == 1 else "")
    done = run_jobs(_fit_all, jobs, desc=name, progress=progress, cost=cost)
    frames, fits, tests = [], {}, {}
    for s, (_, test, names, y_tr, mask, scored) in setups.items():
        group = [f for o, g in zip(owner, done, strict=True) if o == s for f in g]
        frame, fits[s] = _fashion_rows(s, group, test, names, y_tr, mask, scored)
        frames.append(frame)
        tests[s] = test
    return _name_dataset(pd.concat(frames, ignore_index=True), bodies), fits, tests


def _fashion_data(bodies, subset, size, seed):
    """One subset's (data, train, val, test, names, mirror order, scored test landmarks or None)."""
    from ..data.bodies.fashion import FASHION_SUBSETS, _mirror_order, fashion_subset

    if real_dataset(bodies) == "fld":
        if subset not in bodies:
            raise ValueError(f"FLD's data have no subset {subset!r} (they have {list(bodies)})")
        data = bodies[subset]
        if data.image_size != size:
            raise ValueError(
                f"FLD's {subset} images are {data.image_size} pixels, the network takes {size}"
            )
        train, val, test = (data[np.flatnonzero(data.part == p)] for p in ("train", "val", "test"))
        if not (len(train) and len(val) and len(test)):
            counts = {p: int((data.part == p).sum()) for p in ("train", "val", "test")}
            raise ValueError(f"FLD's {subset} part must give train, val and test images: {counts}")
        # the loader's landmarks are in the order of Tables 5.1-5.2's columns
        names = FASHION_SUBSETS[subset]
        scored = np.isin(test.visibility, FLD_SCORED_VISIBILITY)
        return data, train, val, test, names, _mirror_order(names), scored
    data = fashion_subset(bodies, subset, size=size)
    train, val, test = identity_split(data, TABLES_5_1_5_2_SPLIT, seed=seed)
    return data, train, val, test, data.names, data.mirror_order, None


def _fashion_setup(bodies, subset, net_spec_for, sizes, seed, labels="simulated"):
    """One subset's data and jobs.

    (the jobs' shared arguments, test, names, labels, mask, the scored test landmarks or None)
    """
    from ..data.bodies.fashion import FashionMirror, crowd_noise

    data, train, val, test, names, order, scored = _fashion_data(
        bodies, subset, net_spec_for(2).image_size, seed
    )
    size, k = data.image_size, len(names)
    if labels == "simulated":
        y_tr, mask = crowd_noise(
            train.landmarks, names, size, sizes.fashion_misplaced, sizes.fashion_swapped, seed=seed
        )
        y_va, _ = crowd_noise(
            val.landmarks,
            names,
            size,
            sizes.fashion_misplaced,
            sizes.fashion_swapped,
            seed=seed + 1,
        )
    else:
        y_tr = np.array(train.landmarks, dtype=np.float64)
        y_va = np.array(val.landmarks, dtype=np.float64)
        mask = np.zeros(y_tr.shape[:2], dtype=bool)
    net_spec = net_spec_for(2 * k)
    prefixes = [
        net_spec.prefix(train.images, mirror=True),
        net_spec.prefix(val.images, mirror=False),
        net_spec.prefix(test.images, mirror=False),
    ]
    shared = {
        "net_spec": net_spec,
        "train": (prefixes[0], y_tr.reshape(len(train), -1)),
        "val": (prefixes[1], y_va.reshape(len(val), -1)),
        "test_inputs": prefixes[2],
        "sizes": sizes,
        "seed": seed,
        "info": {"task": f"fashion/{subset}"},
        "granularity": "landmark",
        "mirror_targets": FashionMirror(order, float(size)),
        "mirror_weights": FashionMirror(order, None),
    }
    return shared, test, names, y_tr, mask, scored


def _finite_mean(errors) -> float:
    """The mean of the finite ``errors`` (NaN where none is)."""
    errors = errors[np.isfinite(errors)]
    return float(errors.mean()) if errors.size else np.nan


def _fashion_rows(subset, group, test, names, y_tr, mask, scored=None):
    """One subset's rows (per-landmark errors, outliers found) and fits by method.

    ``scored`` (N_test, K): the test landmarks that count (None: all); the others' errors are
    NaN and left out of the means.
    """
    k = len(names)
    mean = np.mean if scored is None else _finite_mean
    rows, fits = [], {}
    for f in sorted(group, key=lambda f: _METHODS.index(f.method)):
        pred = f.predictions.reshape(len(test), k, 2)
        err = np.linalg.norm(pred - test.landmarks, axis=2)
        if scored is not None:
            err = np.where(scored, err, np.nan)
        f.info.update(errors=err, train_labels=y_tr, train_outliers=mask)
        found = detection_masks(f, "landmark")
        prec = rec = np.nan
        if found is not None and mask.any():
            prec, rec = (100 * v for v in outlier_precision_recall(found, mask))
        rows.append(
            {
                "subset": subset,
                "method": f.method,
                **{name: float(mean(err[:, i])) for i, name in enumerate(names)},
                "Avg.": float(mean(err)),
                "called_outliers": np.nan if found is None else 100 * float(found.mean()),
                "precision": prec,
                "recall": rec,
                "seconds": round(f.seconds, 2),
            }
        )
        fits[f.method] = f
    return pd.DataFrame(rows), fits


def failure_curves(fits: dict, thresholds) -> pd.DataFrame:
    """Fig. 5.3: the share (%) of test landmarks farther than each threshold, per method.

    ``fits``: :func:`run_fashion`'s fits by method (their ``info["errors"]``; the landmarks not
    scored, NaN on FLD, are left out).
    """

    def scored(errors):
        return errors if np.isfinite(errors).all() else errors[np.isfinite(errors)]

    rows = [
        {
            "method": m,
            "threshold": float(t),
            "failure_rate": 100 * float((scored(f.info["errors"]) > t).mean()),
        }
        for m, f in fits.items()
        for t in np.asarray(thresholds, dtype=float)
    ]
    return pd.DataFrame(rows)
