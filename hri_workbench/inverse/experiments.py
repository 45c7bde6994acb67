"""The experiments of thesis chapter 4 (§4.5): Tables 4.1, 4.2 and 4.4, run by notebook 04.

What the thesis did, and what is done here:

* **Table 4.1** compares seven head-pose regressors on Biwi: the mean pose, HOG-SVR, HOG-IR,
  VGG-SVR, VGG-IR, VGG-FCL-FT and the proposal VGG-IR-FT (K = 2). Here they run on the
  synthetic ``biwi`` heads of :mod:`hri_workbench.data.faces` with the VGG-16 topology of the
  regression core, pretrained on the classification pretext task instead of ImageNet
  (:mod:`hri_workbench.regression.pretraining`). :func:`run_table_4_1` fits every method
  (:func:`~.methods.fit_predict`) on each run's identity-disjoint split (train / validation /
  test = 60 / 20 / 20 % of the people, "no person appears both in training and test sets"),
  or on the folds that the thesis's fold protocol picks (:func:`~.protocol.fold_protocol`,
  the ``full`` profile).
* **Table 4.2** (:func:`run_table_4_2`): the proposal with K ∈ {1, 2, 5, 10} on ``biwi``,
  ``s2g`` (two Gaussians of poses around ±(35°, 60°, 0°)) and ``ssv`` (side views only) heads.
* **Table 4.4** (:func:`run_table_4_4`): the proposal trained on 20 … 100 % of the training
  set, drawn at random.

Every size (images, runs, K of the baselines, outer iterations) is a field of
:class:`~.sizes.Chapter4Sizes`, ``hw.profile().inverse``; the thesis's numbers are in
:mod:`.thesis`, the tables of the results in :mod:`.tables`. The names of those modules that
this one used to hold are re-exported here.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

from ..data.faces import fold_indices, identity_folds, render_heads
from ..parallel import run_jobs
from .methods import FitResult, Setup, fit_predict, run_methods
from .protocol import fold_protocol, split_train_val_test, subsample
from .sizes import Chapter4Sizes
from .tables import pooled_errors, results_frame, summary_table
from .thesis import (
    ANGLES,
    CNN_METHODS,
    HOG_METHODS,
    METHODS,
    THESIS_TABLE_4_1,
    THESIS_TABLE_4_2,
    THESIS_TABLE_4_4,
)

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
    "stored_table_4_2",
    "subsample",
    "summary_table",
    "table_4_1_run",
    "table_4_2_cell",
    "table_4_2_data",
]


def _bar(total: int, desc: str, progress: bool):
    return tqdm(total=total, desc=desc, disable=not progress)


def _table_4_1_split(method: str, run: int, split, protocol: dict | None):
    """(parts, split key, info) of ``method`` in run ``run``.

    The run's random split, or with the fold protocol the fold the method's family takes: the
    best fold for the HOG methods, the median one for the others.
    """
    if protocol is None:
        return split, ("split", run), {"run": run}
    fold = protocol["hog"] if method in HOG_METHODS else protocol["cnn"]
    return protocol["folds"][fold], ("fold", fold), {"run": run, "fold": fold}


def table_4_1_run(
    heads,
    setup: Setup,
    methods: Sequence[str],
    run: int,
    protocol: dict | None,
    tracked_readouts: tuple[str, ...] = (),
) -> list[FitResult]:
    """Every method of Table 4.1 in run ``run`` (one split, or the protocol's folds).

    The methods of a run share their features (``setup``'s cache); only VGG-IR-FT keeps its
    model, fitted with ``tracked_readouts`` (see :func:`run_table_4_1`).
    """
    split = split_train_val_test(heads, seed=run) if protocol is None else None
    results = []
    for m in methods:
        parts, key, info = _table_4_1_split(m, run, split, protocol)
        extra = {}
        if m == "VGG-IR-FT" and tracked_readouts:
            extra["ir_overrides"] = {"tracked_readouts": tuple(tracked_readouts)}
        r = fit_predict(m, *parts, setup, seed=run, split_key=key, info=info, **extra)
        if m != "VGG-IR-FT":
            r.model = None
        results.append(r)
    setup._features.clear()
    return results


def run_table_4_1(
    heads,
    setup: Setup,
    methods: Sequence[str] = METHODS,
    *,
    progress: bool = True,
    tracked_readouts: Sequence[str] = (),
    tracked_runs: Sequence[int] = (0,),
) -> list[FitResult]:
    """Table 4.1: every method, ``setup.sizes.runs`` times.

    Without folds (``sizes.folds`` None), run r splits the people at random (seed r) and every
    method sees the same split, so that all the methods' errors are paired. With folds, the
    fold protocol (:func:`~.protocol.fold_protocol`) picks the best fold for the HOG methods and
    the median fold for the others (the mean pose included), and the runs differ by their seeds
    only. Only VGG-IR-FT keeps its model (for its training history). The runs are independent
    and run side by side (:func:`hri_workbench.parallel.run_jobs`).

    ``tracked_readouts`` (e.g. :data:`~.variants.TRACKED_READOUTS`) has VGG-IR-FT of the runs
    ``tracked_runs`` (default run 0, the split of the variants table) follow these read-outs
    beside its own (``DeepIRConfig.tracked_readouts``): its results in the table are unchanged,
    its training goes on until they have stopped too, and :func:`~.variants.run_ir_ft_variants`
    reads those read-out variants off it instead of training the network again. Only the runs
    the variants table uses need them: a tracked read-out costs a GLLiM fit per outer iteration
    (full Σ_k: D × D per component) and, when it stops after the θ-step's own, the rows in
    between.
    """
    s = setup.sizes
    protocol = fold_protocol(heads, s.folds, seed=0, progress=progress) if s.folds else None
    jobs = [
        {
            "heads": heads,
            "setup": setup,
            "methods": tuple(methods),
            "run": run,
            "protocol": protocol,
            "tracked_readouts": tuple(tracked_readouts) if run in tracked_runs else (),
        }
        for run in range(s.runs)
    ]
    runs = run_jobs(table_4_1_run, jobs, desc="Table 4.1 (runs)", progress=progress)
    return [r for results in runs for r in results]


def table_4_2_data(name: str, sizes: Chapter4Sizes, image_size: int, n_images: int | None = None):
    """The heads of one data set of Table 4.2, rendered once and then cached.

    ``sizes.k_images`` heads (or ``n_images``) of ``sizes.k_identities`` people, pose sampler
    ``name``.
    """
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
    stored: Sequence[FitResult] = (),
) -> list[FitResult]:
    """Table 4.2: the proposal with each K of ``sizes.k_values`` on each data set.

    Each data set is ``sizes.k_images`` heads of ``sizes.k_identities`` people rendered with its
    pose sampler (:mod:`hri_workbench.data.faces.poses`: ``s2g`` two Gaussians around
    ±(35°, 60°, 0°), ``ssv`` the uniform poses without the frontal ones); run r splits its
    people with seed r and seeds the model with r.

    ``stored``: cells computed before (:func:`stored_table_4_2`, from a study store); a cell
    (data set, K, run) found there is taken instead of fitted again, and a data set none of
    whose cells is left to fit is not rendered.
    """
    s = setup.sizes
    have = {(r.info["dataset"], r.info["K"], r.info["run"]): r for r in stored}
    cells = [(name, k, run) for name in datasets for run in range(s.k_runs) for k in s.k_values]
    todo = [c for c in cells if c not in have]
    for name in datasets:  # rendered (and cached) once, here, before the fits load them
        if any(c[0] == name for c in todo):
            table_4_2_data(name, s, image_size)
    jobs = [
        {"name": name, "run": run, "k": k, "setup": setup, "image_size": image_size}
        for name, k, run in todo
    ]
    fitted = iter(
        run_jobs(table_4_2_cell, jobs, desc="Table 4.2", progress=progress) if jobs else []
    )
    return [have[c] if c in have else next(fitted) for c in cells]


def stored_table_4_2(
    profile_name: str, store=None, grid="inverse-full", *, verbose: bool = True
) -> list[FitResult]:
    """The Table 4.2 cells that a study store holds, as :func:`table_4_2_cell` returns them.

    After ``hri-workbench study run inverse-full --store PATH`` (e.g. on a cluster), notebook 04
    in the ``full`` profile passes these to :func:`run_table_4_2` (``stored``), which then fits
    only the cells the store lacks. A cell is rebuilt from the ``inverse.table_4_2_cell`` run:
    its per-image ``errors`` and ``predictions``, its MAE per angle and their mean, its fit
    seconds, and the labels ``dataset``, ``K``, ``run`` (the seed); no model (as
    :func:`table_4_2_cell`, which drops it).

    Parameters
    ----------
    profile_name : str
        The notebook's profile; a grid of another profile gives nothing (``inverse-full`` is
        the ``full`` profile's).
    store : Store or path, optional
        Default ``reports/study.sqlite`` (:func:`hri_workbench.study.finished_runs`).
    grid : str or Grid
    verbose : bool
        Print what was read (the notebook's output says whether it fitted).
    """
    from ..study import finished_runs  # local: the engine loads only when asked

    store, done, note = finished_runs(grid, profile_name, store)
    if verbose:
        print(note)
    out = []
    for spec, record in done:
        arrays, metrics, info = store.arrays(spec.key), record["metrics"], record["info"]
        mae = {a: float(metrics[f"mae_{a}"]) for a in ANGLES}
        mae["mean"] = float(metrics["mae"])
        result = FitResult(
            method=info.get("method", "VGG-IR-FT"),
            predictions=np.asarray(arrays["predictions"], dtype=np.float64),
            errors=np.asarray(arrays["errors"]),
            mae=pd.Series(mae, name="MAE"),
            seconds=float(info.get("fit_seconds", record["seconds"] or np.nan)),
            info={"dataset": spec.config["dataset"], "K": int(spec.config["K"]), "run": spec.seed},
        )
        out.append(result)
    return out


def table_4_2_cell(name: str, run: int, k: int, setup: Setup, image_size: int) -> FitResult:
    """The proposal with K = ``k`` on data set ``name``, run ``run`` (one cell of Table 4.2)."""
    parts = split_train_val_test(table_4_2_data(name, setup.sizes, image_size), seed=run)
    r = fit_predict(
        "VGG-IR-FT", *parts, setup, seed=run, n_components=k,
        info={"dataset": name, "K": k, "run": run},
    )  # fmt: skip
    r.model = None
    return r


def _table_4_4_data(heads, sizes: Chapter4Sizes, image_size: int | None, done):
    """The heads Table 4.4 splits, and the results of ``done`` that are its 100 % rows."""
    if sizes.fraction_images is None:
        if sizes.folds:
            raise ValueError(
                "Table 4.4 down-samples one random identity split; with the fold protocol set "
                "sizes.fraction_images, or use run_table_4_1's median fold by hand"
            )
        return heads, [r for r in done if "dataset" not in r.info and "fraction" not in r.info]
    if image_size is None:
        raise ValueError("image_size is needed to render the biwi set of Table 4.4")
    data = table_4_2_data("biwi", sizes, image_size, n_images=sizes.fraction_images)
    if sizes.fraction_images != sizes.k_images:
        return data, []
    same = [
        r
        for r in done
        if r.info.get("dataset") == "biwi" and r.info.get("K") == sizes.proposal_components
    ]
    return data, same


def run_table_4_4(
    heads,
    setup: Setup,
    *,
    image_size: int | None = None,
    done: Sequence[FitResult] = (),
    progress: bool = True,
) -> list[FitResult]:
    """Table 4.4: the proposal trained on each fraction of a training set.

    The proposal (K = ``sizes.proposal_components``) is trained on each fraction of
    ``sizes.fractions`` of a training set, validated and tested as its split's. The training
    set is Table 4.1's split r of ``heads`` (r < ``sizes.fraction_runs``), or, when
    ``sizes.fraction_images`` is set, split r of the ``biwi`` set of that size
    (:func:`table_4_2_data`, rendered at ``image_size``). A fraction of 1 is then Table 4.1's
    VGG-IR-FT of run r, or Table 4.2's (biwi, K = 2) cell of run r: when ``done`` holds it (same
    split, same seed, so the very same computation), it is reused instead of trained again.

    The fits run here, one after the other, with this process's threads: in one-thread workers
    (:func:`hri_workbench.parallel.run_jobs`) they would round differently (measured on the
    ``class`` profile: test predictions up to 0.12° apart, the MAE in the fourth decimal).
    """
    s = setup.sizes
    data, same = _table_4_4_data(heads, s, image_size, done)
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
