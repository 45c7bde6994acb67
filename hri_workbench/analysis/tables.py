"""Tables 6.2–6.13 and Fig. 6.4's data, built from the study's store of runs.

Every table of §6.5–6.6 compares the variants of one factor around the baseline of Table 6.1,
per network and problem: for each variant, the 95 % interval of the median test MAE with the
marks of §6.4.1 (``hw.stats.compare``: one-sided Wilcoxon tests between every pair, Holm's
correction, stars for the significantly best, circles for the significantly worst) and the
intervals of the median train, validation and test MSE.

**How the runs are pooled.** A configuration runs with several seeds, all on the same test
images. The per-sample errors of its runs are concatenated in the order of the seeds, so that
sample *i* of seed *s* of one variant is paired with sample *i* of seed *s* of another: the
Wilcoxon test is then on N_test × runs pairs, and the interval of the median is over the same
pooled errors. Only the seeds that every compared variant has are used.

A run's configuration writes every factor out (the grids do); a factor that a stored
configuration lacks counts as the baseline's value, so a hand-written grid that leaves the
baseline implicit is read the same way.

**Which data set.** Each builder reads the runs of one data set per problem: ``datasets``
maps a problem to its registered real set (``{"fld": "lfw_net"}``); a problem left out, or
``datasets=None``, reads the synthetic runs (those whose configuration has no ``dataset``, or
``"synthetic"``). Real and synthetic runs of one store are never pooled in one table.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .. import study
from ..profiles import profile
from ..stats import compare, median_ci
from .preprocessing import LABELS
from .problems import BASELINE_PREPROCESSING, PROBLEMS, check_dataset
from .runs import BASELINE_VARIANT

__all__ = [
    "FACTOR_TABLES",
    "NETWORK_NAMES",
    "POSITIONING",
    "TableSpec",
    "compare_factor",
    "dataset_of",
    "figure_6_4_data",
    "layout",
    "loss_curves",
    "positioning_table",
    "select_runs",
]

RUN_NAME = "analysis.deep_regression"
NETWORK_NAMES = {"vgg16": "VGG-16", "resnet50": "ResNet-50"}
_FACTORS = (*BASELINE_VARIANT["vgg16"], "mirror", "preprocessing")
_COLUMNS = ("MAE test", "MSE train", "MSE valid", "MSE test")

_PARSE_PRE = ("squash-muPad", "squash-0Pad", "keep-muPad", "keep-0Pad", "120x80")
_BIWI_PRE = ("128-muPad", "128-Re", "128-0Pad", "64-muPad", "64-Re", "64-0Pad", "224")
_FLD_PRE = ("eps-0", "eps-5", "eps-15", "eps-50")


@dataclass(frozen=True)
class TableSpec:
    """One factor table of §6.5–6.6: the factor and its variants per network, in print order."""

    name: str
    factor: str
    variants: dict[str, tuple]
    common_space: bool = False

    def variants_for(self, network: str, problem: str) -> tuple:
        """The variants of ``network`` on ``problem`` (pre-processing differs per problem)."""
        values = self.variants.get(network, ())
        if self.factor == "preprocessing":
            return tuple(v for v in values if v in _PREPROCESSING_OF[problem])
        return values


_PREPROCESSING_OF = {"biwi": _BIWI_PRE, "fld": _FLD_PRE, "parse": _PARSE_PRE}
_ALL_PRE = (*_BIWI_PRE, *_FLD_PRE, *_PARSE_PRE)

#: Tables 6.2–6.10: the factor each varies, and its variants per network in the thesis's order.
FACTOR_TABLES: dict[str, TableSpec] = {
    spec.name: spec
    for spec in (
        TableSpec(
            "table_6_2", "batch_norm", {"vgg16": ("none", "BN", "BNB"), "resnet50": ("none", "BN")}
        ),
        TableSpec("table_6_3", "dropout", {"vgg16": ("00", "01", "10", "11")}),
        TableSpec("table_6_4", "finetune_from", {"vgg16": ("FC1", "CB5", "CB4", "CB3")}),
        TableSpec("table_6_5", "finetune_from", {"resnet50": ("CB5", "CB4", "CB3", "CB2")}),
        TableSpec("table_6_6", "regress_from", {"vgg16": ("FC2", "FC1", "CB5")}),
        TableSpec("table_6_7", "regress_from", {"resnet50": ("GAP", "CB5")}),
        TableSpec(
            "table_6_8",
            "pooling",
            {"vgg16": ("gmp", "gap", "flatten"), "resnet50": ("gmp", "gap")},
        ),
        TableSpec("table_6_9", "mirror", {"vgg16": (True, False), "resnet50": (True, False)}),
        TableSpec(
            "table_6_10",
            "preprocessing",
            {"vgg16": _ALL_PRE, "resnet50": _ALL_PRE},
            common_space=True,
        ),
    )
}


def _baseline(network: str, problem: str) -> dict:
    return {
        **BASELINE_VARIANT[network],
        "mirror": True,
        "preprocessing": BASELINE_PREPROCESSING[problem],
    }


def _column(results: pd.DataFrame, name: str) -> pd.Series | None:
    for col in (name, f"config.{name}"):
        if col in results.columns:
            return results[col]
    return None


def select_runs(
    results: pd.DataFrame, network: str, problem: str, factor: str, value
) -> pd.DataFrame:
    """The finished runs of ``network`` on ``problem`` with ``factor = value``, all else baseline.

    Runs with early stopping only (the fixed-length trainings of §6.3 are for Figs. 6.1–6.2),
    with the optimizer and batch size of §6.3 (none written, or the network's).
    """
    rows = results
    if "run" in rows.columns:
        rows = rows[rows["run"] == RUN_NAME]
    networks, problems = _column(rows, "network"), _column(rows, "problem")
    if networks is None or problems is None:
        return rows.iloc[0:0]
    keep = (networks == network) & (problems == problem)
    wanted = {**_baseline(network, problem), factor: value}
    for key, target in wanted.items():
        col = _column(rows, key)
        base = _baseline(network, problem)[key]
        if col is None:
            keep &= target == base
            continue
        filled = col.where(col.notna(), base) if target == base else col
        keep &= filled.astype(object) == target
    for key in ("optimizer", "batch_size"):
        col = _column(rows, key)
        if col is not None:
            keep &= col.isna()
    early = _column(rows, "early_stopping")
    if early is not None:
        keep &= early.isna() | early.isin([True])
    return rows[keep]


def _pooled(runs: pd.DataFrame, arrays: Callable, seeds: list, name: str) -> np.ndarray:
    by_seed = dict(zip(runs["seed"], runs["key"], strict=True))
    return np.concatenate([np.asarray(arrays(by_seed[s])[name], float).ravel() for s in seeds])


def _interval_row(pooled: dict[str, np.ndarray]) -> dict:
    row = {}
    for part, label in (("train", "MSE train"), ("val", "MSE valid"), ("test", "MSE test")):
        ci = median_ci(pooled[part])
        row[f"{label} low"], row[f"{label} high"] = ci.low, ci.high
    return row


def compare_factor(
    store, spec: TableSpec, profile: str | None = None, *, datasets: Mapping | None = None
) -> pd.DataFrame:
    """One factor table in long form: a row per (network, problem, variant) that has runs.

    ``datasets``: the real data set of a problem (see the module's docstring).

    Returns
    -------
    pandas.DataFrame
        Columns ``network``, ``problem``, ``variant``, ``runs``, ``n``, ``median``, ``ci_low``,
        ``ci_high``, ``mark``, ``group`` (of :func:`hri_workbench.stats.compare`),
        ``MSE train low`` … ``MSE test high``, and ``dataset``.
    """
    results = _profile_rows(store.results(), profile, datasets)
    suffix = "_common" if spec.common_space else ""
    rows = []
    for network in spec.variants:
        for problem in PROBLEMS:
            found = {}
            for value in spec.variants_for(network, problem):
                runs = select_runs(results, network, problem, spec.factor, value)
                if len(runs):
                    found[value] = runs.drop_duplicates("seed")
            if not found:
                continue
            seeds = sorted(set.intersection(*(set(r["seed"]) for r in found.values())))
            if not seeds:
                continue
            pooled = {
                v: {
                    "ae": _pooled(r, store.arrays, seeds, f"test_ae{suffix}"),
                    **{p: _pooled(r, store.arrays, seeds, f"{p}_se{suffix}") for p in _PARTS},
                }
                for v, r in found.items()
            }
            for row in _compare_rows(network, problem, pooled, len(seeds)):
                rows.append({**row, "dataset": dataset_of(problem, datasets)})
    return pd.DataFrame(rows)


_PARTS = ("train", "val", "test")


def _compare_rows(network: str, problem: str, pooled: dict, n_runs: int) -> list[dict]:
    names = [str(v) for v in pooled]
    if len(pooled) >= 2:
        table = compare({n: p["ae"] for n, p in zip(names, pooled.values(), strict=True)})
    else:
        ci = median_ci(next(iter(pooled.values()))["ae"])
        only = next(iter(pooled.values()))["ae"]
        table = pd.DataFrame(
            {"n": [only.size], "median": [np.median(only)], "ci_low": [ci.low]}
            | {"ci_high": [ci.high], "mark": [""], "group": [""]},
            index=names,
        )
    out = []
    for value, name in zip(pooled, names, strict=True):
        r = table.loc[name]
        out.append(
            {
                "network": network,
                "problem": problem,
                "variant": value,
                "runs": n_runs,
                "n": int(r["n"]),
                "median": float(r["median"]),
                "ci_low": float(r["ci_low"]),
                "ci_high": float(r["ci_high"]),
                "mark": r["mark"],
                "group": r["group"],
                **_interval_row(pooled[value]),
            }
        )
    return out


def dataset_of(problem: str, datasets: Mapping | None) -> str:
    """The data set whose runs of ``problem`` the tables read: ``"synthetic"`` unless named."""
    return check_dataset(problem, (datasets or {}).get(problem))


def _dataset_rows(results: pd.DataFrame, datasets: Mapping | None) -> pd.DataFrame:
    """The runs on the data set each problem reads (a run without ``dataset`` is synthetic)."""
    for problem in datasets or {}:
        check_dataset(problem, datasets[problem])  # a misspelt problem or set is refused
    problems, written = _column(results, "problem"), _column(results, "dataset")
    if problems is None:
        return results
    ran = pd.Series("synthetic", index=results.index, dtype=object)
    if written is not None:
        ran = written.where(written.notna() & (written != ""), "synthetic").astype(object)
    wanted = problems.map(lambda p: (datasets or {}).get(p) or "synthetic")
    return results[ran == wanted]


def _profile_rows(
    results: pd.DataFrame, profile: str | None, datasets: Mapping | None = None
) -> pd.DataFrame:
    if results.empty:
        return results
    results = _dataset_rows(results, datasets)
    if profile is None:
        return results
    col = _column(results, "profile")
    if "config.profile" in results.columns:
        col = results["config.profile"]
    return results if col is None else results[col == profile]


def _cell(low: float, high: float, mark: str = "") -> str:
    if np.isnan(low):
        return "-"
    digits = 1 if high >= 100 else 2
    return f"[{low:.{digits}f} {high:.{digits}f}]{mark}"


def _variant_key(value) -> str:
    """A variant as the thesis's tables index it (:mod:`.thesis_tables`): mirroring is yes/no."""
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    return str(value)


def _variant_label(factor: str, value) -> str:
    if factor == "mirror":
        return "yes" if value else "no"
    return LABELS.get(str(value), str(value))


def layout(long: pd.DataFrame, spec: TableSpec) -> pd.DataFrame:
    """The long form in the thesis's layout: (problem, variant) × (network, column), text cells.

    The variants are named as :data:`hri_workbench.analysis.thesis.THESIS_TABLES` names them
    (``"eps-5"``, ``"128-muPad"``, ``"yes"``).
    """
    rows = {}
    networks = [NETWORK_NAMES[n] for n in spec.variants]
    for problem in PROBLEMS:
        order = list(dict.fromkeys(v for n in spec.variants for v in spec.variants_for(n, problem)))
        for value in order:
            cells = {}
            for network in spec.variants:
                hit = (
                    long[
                        (long["network"] == network)
                        & (long["problem"] == problem)
                        & (long["variant"].astype(object) == value)
                    ]
                    if len(long)
                    else long
                )
                for col in _COLUMNS:
                    cells[(NETWORK_NAMES[network], col)] = "-" if not len(hit) else _text(hit, col)
            if any(c != "-" for c in cells.values()):
                rows[(problem, _variant_key(value))] = cells
    columns = pd.MultiIndex.from_product([networks, list(_COLUMNS)], names=["network", "column"])
    index = (
        pd.MultiIndex.from_tuples(list(rows), names=["problem", "variant"])
        if rows
        else (pd.MultiIndex.from_arrays([[], []], names=["problem", "variant"]))
    )
    frame = pd.DataFrame([list(r.values()) for r in rows.values()], index=index)
    frame.columns = columns if rows else columns[:0]
    return frame.reindex(columns=columns).fillna("-")


def _text(hit: pd.DataFrame, col: str) -> str:
    r = hit.iloc[0]
    if col == "MAE test":
        return _cell(r["ci_low"], r["ci_high"], r["mark"])
    return _cell(r[f"{col} low"], r[f"{col} high"])


def figure_6_4_data(
    store, profile: str | None = None, *, datasets: Mapping | None = None
) -> pd.DataFrame:
    """Fig. 6.4: the best minus the worst median run of each factor, per problem and network.

    The problem's own metric (Biwi: MAE in degrees; FLD: failure rate in %; Parse: strict PCP in
    %) of every run; its median over the runs of each configuration; then the largest minus the
    smallest median over the variants of the factor (§6.8). As in the thesis, batch
    normalisation, mirroring and ResNet-50's fine-tuning from CB⁵ are left out: they are the
    "unequivocal cases".

    Returns
    -------
    pandas.DataFrame
        Columns ``problem``, ``factor`` (FT, RL, PL, DO, Data), ``network``, ``improvement``,
        ``best``, ``worst``, ``configurations``, ``dataset`` (``datasets``: see the module).
    """
    results = _profile_rows(store.results(), profile, datasets)
    factors = {"FT": "finetune_from", "RL": "regress_from", "PL": "pooling", "DO": "dropout"}
    factors["Data"] = "preprocessing"
    rows = []
    for problem in PROBLEMS:
        for label, factor in factors.items():
            for network in ("vgg16", "resnet50"):
                values = _factor_values(factor, network, problem)
                medians = {}
                for value in values:
                    runs = select_runs(results, network, problem, factor, value)
                    if len(runs) and "metric_test" in runs:
                        medians[value] = float(np.median(runs["metric_test"]))
                if len(medians) < 2:
                    continue
                higher_better = problem == "parse"
                best = (max if higher_better else min)(medians, key=medians.get)
                worst = (min if higher_better else max)(medians, key=medians.get)
                rows.append(
                    {
                        "problem": problem,
                        "factor": label,
                        "network": NETWORK_NAMES[network],
                        "improvement": abs(medians[best] - medians[worst]),
                        "best": _variant_label(factor, best),
                        "worst": _variant_label(factor, worst),
                        "configurations": len(medians),
                        "dataset": dataset_of(problem, datasets),
                    }
                )
    return pd.DataFrame(rows)


def _factor_values(factor: str, network: str, problem: str) -> tuple:
    for spec in FACTOR_TABLES.values():
        if spec.factor == factor and network in spec.variants:
            values = spec.variants_for(network, problem)
            if factor == "finetune_from" and network == "resnet50":
                values = tuple(v for v in values if v != "CB5")  # §6.8: left out
            return values
    return ()


#: The pre-processing tables of §6.7 and their problems, columns and thesis names of the parts.
POSITIONING: dict[str, tuple[str, dict[str, str]]] = {
    "table_6_11": (
        "fld",
        {
            "left_eye": "Left Eye",
            "right_eye": "Right Eye",
            "nose": "Nose",
            "left_mouth": "Left Mouth",
            "right_mouth": "Right Mouth",
        },
    ),
    "table_6_12": (
        "parse",
        {
            "head": "Head",
            "torso": "Torso",
            "upper_legs": "Upper Legs",
            "lower_legs": "Lower Legs",
            "upper_arms": "Upper Arms",
            "lower_arms": "Lower Arms",
            "full_body": "Full Body",
        },
    ),
    "table_6_13": ("biwi", {"pitch": "Pitch", "yaw": "Yaw", "roll": "Roll"}),
}
_OVERALL = {"table_6_11": "Average", "table_6_13": "Mean"}


def positioning_table(
    store, name: str, profile: str | None = None, *, datasets: Mapping | None = None
) -> pd.DataFrame:
    """Tables 6.11–6.13 as they make sense here: the worst and best pre-processing per network.

    Cells are "median/best" runs of the worst and best pre-processing of Table 6.10 per
    network, in the problem's own metric and its parts.

    The worst and best pre-processing are those of the highest and lowest median test MAE in
    §6.6's common space (:func:`compare_factor` of Table 6.10). The runs of a configuration are
    ranked by the problem's overall metric (the last column, as §6.7 ranks them); "median" is the
    middle run (the better of the two middle ones for an even count), "best" the best run.

    Returns
    -------
    pandas.DataFrame
        Index ``method`` (``"VGG-16 ε-50"``), a column ``source`` (``"this run"``, or
        ``"this run (lfw_net)"`` on a real data set, ``datasets``) and one column per part,
        cells ``"median/best"``; empty when Table 6.10's runs of the problem are not in the store.
    """
    problem, parts = POSITIONING[name]
    long = compare_factor(store, FACTOR_TABLES["table_6_10"], profile, datasets=datasets)
    results = _profile_rows(store.results(), profile, datasets)
    dataset = dataset_of(problem, datasets)
    source = "this run" if dataset == "synthetic" else f"this run ({dataset})"
    columns = [*parts.values(), *([_OVERALL[name]] if name in _OVERALL else [])]
    rows = {}
    if long.empty:
        return pd.DataFrame(columns=["source", *columns])
    for network in ("vgg16", "resnet50"):
        mine = long[(long["network"] == network) & (long["problem"] == problem)]
        if len(mine) < 2:
            continue
        ranked = mine.sort_values("median")
        for variant in (ranked["variant"].iloc[-1], ranked["variant"].iloc[0]):
            runs = select_runs(results, network, problem, "preprocessing", variant)
            label = f"{NETWORK_NAMES[network]} {_variant_label('preprocessing', variant)}"
            rows[label] = {"source": source, **_median_best(runs, problem, parts, name)}
    frame = pd.DataFrame.from_dict(rows, orient="index", columns=["source", *columns])
    frame.index.name = "method"
    return frame


def _median_best(runs: pd.DataFrame, problem: str, parts: dict, name: str) -> dict:
    higher_better = problem == "parse"
    ordered = runs.sort_values("metric_test", ascending=not higher_better)
    median, best = ordered.iloc[(len(ordered) - 1) // 2], ordered.iloc[0]
    cells = {}
    for key, label in parts.items():
        col = f"part_{key}"
        cells[label] = f"{median[col]:.2f}/{best[col]:.2f}" if col in ordered else "-"
    if name in _OVERALL:
        cells[_OVERALL[name]] = f"{median['metric_test']:.2f}/{best['metric_test']:.2f}"
    return cells


#: §6.3.2's optimizers, fixed while the batch size varies (Fig. 6.2).
_CURVE_OPTIMIZER = {"vgg16": "adadelta", "resnet50": "adam"}


def _curve_defaults(network: str, profile_name: str | None) -> dict:
    """§6.3.2's choices, fixed while the other factor of §6.3 varies, at a profile's sizes.

    AdaDelta and Adam, and the profile's batch sizes (``hw.profile().analysis``): §6.3.2's 128
    and 64 in ``full``, a quarter of them in the small profiles (a tenth of the images).
    """
    sizes = profile(profile_name).analysis
    batch = sizes.batch_size_vgg if network == "vgg16" else sizes.batch_size_resnet
    return {"optimizer": _CURVE_OPTIMIZER[network], "batch_size": batch}


def loss_curves(
    store, factor: str, profile: str | None = None, *, datasets: Mapping | None = None
) -> pd.DataFrame:
    """The training-loss curves of §6.3 (Figs. 6.1, 6.2): runs without early stopping.

    Fig. 6.1 keeps the runs at the profile's batch size of each network, Fig. 6.2 those with
    its optimizer (§6.3.2: AdaDelta and 128 for VGG-16, Adam and 64 for ResNet-50; the small
    profiles' batches are a quarter, :class:`~.sizes.AnalysisSizes`).

    Parameters
    ----------
    factor : {"optimizer", "batch_size"}
    profile : str, optional
        Only the runs of this profile, and its batch sizes (default: every run, the active
        profile's batch sizes).

    Returns
    -------
    pandas.DataFrame
        One row per (network, problem, value, seed, epoch) with ``train_loss`` (the mean
        training MSE of the epoch, on standardised targets) and ``val_loss``.
    """
    results = _profile_rows(store.results(), profile, datasets)
    col, early = _column(results, factor), _column(results, "early_stopping")
    if col is None or early is None:
        return pd.DataFrame(columns=["network", "problem", factor, "seed", "epoch", "train_loss"])
    runs = results[col.notna() & early.isin([False])]
    other = {"optimizer": "batch_size", "batch_size": "optimizer"}[factor]
    rows = []
    for _, r in runs.iterrows():
        network = _value(r, "network")
        if _value(r, other) != _curve_defaults(network, profile)[other]:
            continue  # Fig. 6.1 at §6.3.2's batch sizes, Fig. 6.2 with §6.3.1's optimizers
        value = _value(r, factor)
        value = int(value) if factor == "batch_size" else value  # a float column beside NaNs
        arrays = store.arrays(r["key"])
        curves = zip(arrays["train_loss"], arrays["val_loss"], strict=True)
        for epoch, (tl, vl) in enumerate(curves, start=1):
            rows.append(
                {
                    "network": NETWORK_NAMES[network],
                    "problem": _value(r, "problem"),
                    factor: value,
                    "seed": r["seed"],
                    "epoch": epoch,
                    "train_loss": float(tl),
                    "val_loss": float(vl),
                }
            )
    return pd.DataFrame(rows)


def _value(row: pd.Series, name: str):
    return row[name] if name in row.index else row[f"config.{name}"]


# ``hri-workbench study table table_6_2`` …: each table built from a store with the runs of the
# active profile (HRI_PROFILE, or the CLI's --profile), in the thesis's layout.
def _factor_builder(spec: TableSpec) -> Callable:
    def build(store) -> pd.DataFrame:
        return layout(compare_factor(store, spec, profile().name), spec)

    build.__doc__ = f"Thesis {spec.name.replace('_', ' ').replace('table 6 ', 'Table 6.')}."
    return build


def _positioning_builder(name: str) -> Callable:
    def build(store) -> pd.DataFrame:
        return positioning_table(store, name, profile().name)

    return build


for _name, _spec in FACTOR_TABLES.items():
    study.table(_name)(_factor_builder(_spec))
for _name in POSITIONING:
    study.table(_name)(_positioning_builder(_name))
study.table("fig_6_4")(lambda store: figure_6_4_data(store, profile().name))
