"""What makes VGG-IR-FT work: the proposal under a few variants, beside VGG-FCL-FT (issue 18).

Each variant of :data:`IR_FT_VARIANTS` changes one thing in the proposal's
:class:`~hri_workbench.regression.deep_ir.DeepIRConfig` (the Table 4.1 setting otherwise) and is
trained and tested on the same split as VGG-FCL-FT; :func:`run_ir_ft_variants` fits them,
:func:`variants_table` gives one record per variant (its MAE, VGG-FCL-FT's on the same split,
what its training history shows) and :func:`variants_history` the instrumented histories of all
of them, one row per (variant, outer iteration). Every variant is reported, none is tuned.

The variants
------------
``thesis``
    The thesis's settings, the authors' code where it is silent: φ starts as the raw PCA scores,
    D = 512 (the Setup's projection), isotropic Σ_k, SGD 0.1 with Nesterov momentum 0.9.
``whitened PCA``
    φ starts as the whitened PCA scores (the former default, ``whiten_pca=True``).
``smaller D``
    A projection of :data:`SMALL_D` dimensions instead of the Setup's.
``full Σ read-out``
    The network trained as in ``thesis``; the predicting GLLiM refitted with full Σ_k on the
    same features (``readout_covariance="full"``): Σ_k can then hold the residual that the
    network's own pose error puts in span(A_k), which an isotropic Σ_k counts D times. Its
    network follows the ``thesis`` one row for row (the M-network steps use the θ-step's GLLiM,
    not the read-out), so Table 4.1's VGG-IR-FT tracks it (:data:`TRACKED_READOUTS`) and it is
    read off that fit; only its early stopping (on its own validation MAE) differs.
``held-out read-out``
    The remedy of this workbench (not in the thesis): a quarter of the training images
    (:data:`HOLDOUT`) is kept out of the θ-steps and M-network steps, and the predicting GLLiM is
    fitted on their features, whose residuals the network was not fitted to.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np
import pandas as pd

from ..parallel import run_jobs
from .methods import FitResult, Setup, fit_predict, fit_result
from .protocol import split_train_val_test
from .thesis import ANGLES

__all__ = [
    "HOLDOUT",
    "IR_FT_VARIANTS",
    "SMALL_D",
    "TRACKED_READOUTS",
    "run_ir_ft_variants",
    "variant_fit",
    "variants_history",
    "variants_table",
]

SMALL_D = 64  # the "smaller D" variant's projection (capped by the Setup's)
HOLDOUT = 0.25  # the held-out read-out's share of the training images

#: name → (what it changes, the DeepIRConfig fields it sets; "proj_dim" is capped by the Setup's)
IR_FT_VARIANTS: dict[str, tuple[str, dict]] = {
    "thesis": (
        "raw PCA start, Setup's D, iso Σ_k, SGD 0.1 Nesterov 0.9 (§4.5, DMLIR)",
        {},
    ),
    "whitened PCA": (
        "φ starts as the whitened PCA scores (the former default)",
        {"whiten_pca": True},
    ),
    "smaller D": (f"a {SMALL_D}-dimensional projection", {"proj_dim": SMALL_D}),
    "full Σ read-out": (
        "read-out GLLiM refitted with full Σ_k on the same features",
        {"readout_covariance": "full"},
    ),
    "held-out read-out": (
        f"read-out GLLiM fitted on {HOLDOUT:.0%} of the training images kept out of training",
        {"readout_holdout": HOLDOUT},
    ),
}


def _reusable(done: Sequence[FitResult], method: str, run: int) -> FitResult | None:
    """Table 4.1's fit of ``method`` in run ``run`` (same split, same seed), if ``done`` has it."""
    for r in done:
        plain = "dataset" not in r.info and "fraction" not in r.info and "fold" not in r.info
        if r.method == method and r.info.get("run") == run and plain:
            return r
    return None


def _tracked_readout(overrides: dict) -> str | None:
    """The read-out a variant changes, when that is all it changes (else None)."""
    return overrides.get("readout_covariance") if set(overrides) == {"readout_covariance"} else None


#: The read-outs of :data:`IR_FT_VARIANTS` that change nothing else: Table 4.1's VGG-IR-FT
#: tracks them (``run_table_4_1(..., tracked_readouts=TRACKED_READOUTS)``) and
#: :func:`run_ir_ft_variants` reads them off it instead of training the network again.
TRACKED_READOUTS: tuple[str, ...] = tuple(
    cov for _, o in IR_FT_VARIANTS.values() if (cov := _tracked_readout(o)) is not None
)


def variant_fit(heads, setup: Setup, run: int, method: str, name: str | None, overrides: dict):
    """One fit of :func:`run_ir_ft_variants` on split ``run`` (a job of ``run_jobs``)."""
    parts = split_train_val_test(heads, seed=run)
    info = {"run": run} if name is None else {"run": run, "variant": name}
    r = fit_predict(
        method, *parts, setup, seed=run, split_key=("variants", run), info=info,
        ir_overrides=overrides or None,
    )  # fmt: skip
    if method != "VGG-IR-FT":
        r.model = None
    return r


def run_ir_ft_variants(
    heads,
    setup: Setup,
    *,
    run: int = 0,
    variants: Sequence[str] | None = None,
    done: Sequence[FitResult] = (),
    progress: bool = True,
) -> tuple[list[FitResult], FitResult]:
    """Fit VGG-IR-FT under each variant, and VGG-FCL-FT, on split ``run`` of ``heads``.

    What Table 4.1 already fitted on this split is reused (``done``); the rest is trained side
    by side (:func:`hri_workbench.parallel.run_jobs`).

    Parameters
    ----------
    heads : HeadPoseData
        Split by person as Table 4.1's run ``run`` (:func:`~.protocol.split_train_val_test`).
    setup : Setup
    run : int
        The split and the seed.
    variants : sequence of str, optional
        Names of :data:`IR_FT_VARIANTS` (default: all).
    done : sequence of FitResult
        Table 4.1's results: its VGG-FCL-FT and VGG-IR-FT of run ``run`` without the fold
        protocol are this split's and seed's, and are reused (the ``thesis`` variant is Table
        4.1's VGG-IR-FT) instead of trained again. Its VGG-IR-FT must have kept its model; a
        read-out variant it tracked (:data:`TRACKED_READOUTS`) is read off it
        (:meth:`~hri_workbench.regression.deep_ir.DeepInverseRegressor.with_readout`: the same
        model as a training of its own, whose ``seconds`` are its rows' training time).
    progress : bool

    Returns
    -------
    (list of FitResult, FitResult)
        The variants' fits (``info["variant"]``, models kept for their histories) and
        VGG-FCL-FT's.
    """
    names = list(IR_FT_VARIANTS) if variants is None else list(variants)
    unknown = [n for n in names if n not in IR_FT_VARIANTS]
    if unknown:
        raise ValueError(f"unknown variants {unknown}; known: {list(IR_FT_VARIANTS)}")
    test = split_train_val_test(heads, seed=run)[2]
    old = _reusable(done, "VGG-IR-FT", run)
    old = old if old is not None and old.model is not None else None
    have, jobs = {}, []
    for name in names:
        overrides = dict(IR_FT_VARIANTS[name][1])
        cov = _tracked_readout(overrides)
        if old is not None and not overrides:
            have[name] = dataclasses.replace(old, info={**old.info, "variant": name})
        elif old is not None and cov in getattr(old.model, "readouts_", {}):
            model = old.model.with_readout(cov)
            have[name] = fit_result(
                "VGG-IR-FT", model, model.predict(test.images), test,
                seconds=float(model.history_["seconds"].sum()),
                info={**old.info, "variant": name},
            )  # fmt: skip
        else:
            jobs.append({"method": "VGG-IR-FT", "name": name, "overrides": overrides})
    fcl = _reusable(done, "VGG-FCL-FT", run)
    if fcl is None:
        jobs.insert(0, {"method": "VGG-FCL-FT", "name": None, "overrides": {}})
    common = {"heads": heads, "setup": setup, "run": run}
    fitted = run_jobs(
        variant_fit, [{**common, **j} for j in jobs], desc="IR-FT variants", progress=progress
    )
    for job, r in zip(jobs, fitted, strict=True):
        if job["name"] is None:
            fcl = r
        else:
            have[job["name"]] = r
    setup._features.clear()
    return [have[n] for n in names], fcl


def variants_table(results: Sequence[FitResult], fcl: FitResult) -> pd.DataFrame:
    """One record per variant: its test MAE, VGG-FCL-FT's on the same split, its history.

    Columns: ``what`` (the change), the MAE per angle and ``mean``, ``VGG-FCL-FT mean``,
    ``beats VGG-FCL-FT`` (its mean MAE lower), ``kept iteration``, the span(A_k) residual share
    at row 0 and at the kept row, the largest eigenvalue of A_kᵀ Σ_k⁻¹ A_k there, and the
    ridge probe's validation MAE at the kept row beside the read-out's.
    """
    rows = []
    for r in results:
        name = r.info["variant"]
        h, best = r.model.history_, r.model.best_iteration_
        kept = h.loc[h["iteration"] == best].iloc[0]
        rows.append(
            {
                "variant": name,
                "what": IR_FT_VARIANTS[name][0],
                **{a: float(r.mae[a]) for a in ANGLES},
                "mean": float(r.mae["mean"]),
                "VGG-FCL-FT mean": float(fcl.mae["mean"]),
                "beats VGG-FCL-FT": bool(r.mae["mean"] < fcl.mae["mean"]),
                "kept iteration": int(best),
                "span share, row 0": float(h["span_share"].iloc[0]),
                "span share, kept": float(kept["span_share"]),
                "span share, max": float(h["span_share"].max()),
                "max eig AᵀΣ⁻¹A, kept": float(kept["pose_precision_max"]),
                "val MAE read-out, kept": float(kept["val_mae"]),
                "val MAE ridge, kept": float(kept["ridge_val_mae"]),
                "seconds": round(r.seconds, 1),
            }
        )
    return pd.DataFrame(rows).set_index("variant")


def variants_history(results: Sequence[FitResult]) -> pd.DataFrame:
    """The instrumented histories of the variants, one row per (variant, outer iteration)."""
    frames = [
        r.model.history_.assign(
            variant=r.info["variant"], kept=lambda h, b=r.model.best_iteration_: h.iteration == b
        )
        for r in results
    ]
    out = pd.concat(frames, ignore_index=True)
    return out[["variant", *[c for c in out.columns if c != "variant"]]].replace(
        [np.inf, -np.inf], np.nan
    )
