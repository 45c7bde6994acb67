"""What notebook 06 calls: run the profile's grid through the study engine, then read the store.

The notebook first runs :func:`run_study` — the profile's grid (``hw.profile().analysis.grid``)
through :func:`hri_workbench.study.run` into the store, which skips every run already stored, so
that after ``hri-workbench study run analysis-full`` on a cluster the notebook only reads — and
then builds every table and figure from the store alone (:func:`factor_table`,
:func:`positioning`, :func:`figure_6_4_table`, :func:`curves`).

Every function takes ``datasets``, the real data set of each problem that runs on one
(``{"biwi": "biwi"}``, from the notebook's data cell; None: all synthetic).
:func:`with_datasets` writes it into the grid's configurations (``dataset``, part of each run's
key), and the tables read only the runs of those sets
(:mod:`hri_workbench.analysis.tables`), naming them.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import pandas as pd

from .. import study
from ..paths import reports_root
from ..profiles import profile
from ..reports import mark_not_run, save_table
from . import tables
from .preprocessing import LABELS
from .problems import BASELINE_PREPROCESSING, check_dataset, load_problem
from .runs import BASELINE_VARIANT, pretrained_trunk
from .thesis import PUBLISHED, THESIS_TABLES

__all__ = [
    "beside_thesis",
    "coverage",
    "curves",
    "default_store_path",
    "factor_table",
    "figure_6_4_table",
    "name_datasets",
    "open_store",
    "positioning",
    "prepare",
    "run_study",
    "save_factor_table",
    "with_datasets",
]


def default_store_path() -> Path:
    """``<reports>/study.sqlite`` (``$HRI_REPORTS_DIR`` moves it, as the tests do)."""
    return reports_root() / "study.sqlite"


def open_store(path: str | Path | None = None) -> study.Store:
    """The study's store (default :func:`default_store_path`)."""
    return study.Store(Path(path) if path is not None else default_store_path())


def _real(datasets: Mapping | None) -> dict[str, str]:
    """The problems of ``datasets`` that run on a real set (checked), problem → set."""
    out = {}
    for problem, name in (datasets or {}).items():
        if check_dataset(problem, name) != "synthetic":
            out[problem] = name
    return out


def with_datasets(grid: study.Grid, datasets: Mapping | None) -> study.Grid:
    """``grid`` with ``dataset`` written into the configurations of the problems on a real set.

    The grid is renamed ``<name>@<problem>=<set>,…`` (a store keeps one content per grid name);
    with no real set the grid itself is returned, its runs' keys unchanged.
    """
    real = _real(datasets)
    if not real:
        return grid
    configs = [
        {**c, "dataset": real[c["problem"]]} if c["problem"] in real else dict(c)
        for c in grid.configs
    ]
    name = grid.name + "@" + ",".join(f"{p}={real[p]}" for p in sorted(real))
    return study.Grid.from_configs(
        name,
        run=grid.run,
        configs=configs,
        seeds=grid.seeds,
        profile=grid.profile,
        modules=grid.modules,
    )


def run_study(
    store: study.Store | None = None,
    grid: str | None = None,
    *,
    progress: bool = True,
    datasets: Mapping | None = None,
):
    """Run the profile's grid (or ``grid``) into ``store``; runs already stored are skipped.

    ``datasets``: the problems that run on a registered real set (:func:`with_datasets`).

    Returns
    -------
    (study.Store, study.Summary)
    """
    store = store if store is not None else open_store()
    grid_obj = with_datasets(study.load_grid(grid or profile().analysis.grid), datasets)
    if study.status(grid_obj, store).todo:
        prepare(grid_obj, progress=progress)
    summary = study.run(grid_obj, store, progress=progress)
    return store, summary


def coverage(grid: study.Grid) -> pd.DataFrame:
    """What a grid measures: per network and problem, the variants of each factor it runs.

    A configuration counts for the factor in which it differs from Table 6.1's baseline (the
    baseline itself counts for every factor); §6.3's fixed-length trainings count as
    ``optimizer`` / ``batch_size`` curves.
    """
    rows: dict[tuple, dict[str, set]] = {}
    for config in grid.configs:
        key = (config["network"], config["problem"])
        cell = rows.setdefault(key, {})
        if config.get("early_stopping") is False:
            for factor in ("optimizer", "batch_size"):
                cell.setdefault(f"{factor} (curves)", set()).add(config.get(factor))
            continue
        base = {**BASELINE_VARIANT[config["network"]], "mirror": True}
        base["preprocessing"] = BASELINE_PREPROCESSING[config["problem"]]
        changed = [k for k, v in base.items() if config.get(k, v) != v]
        for factor in changed or list(base):
            cell.setdefault(factor, set()).add(str(config.get(factor, base[factor])))
    frame = pd.DataFrame(
        {k: {f: ", ".join(_sorted_values(v)) for f, v in c.items()} for k, c in rows.items()}
    ).T
    frame.index.names = ["network", "problem"]
    return frame.fillna("")


def _sorted_values(values: set) -> list[str]:
    """The values as texts, numbers in their order (batch sizes 8, 16, 32), then the others."""
    texts = {str(v) for v in values}
    numbers = sorted((t for t in texts if t.isdigit()), key=int)
    return numbers + sorted(texts.difference(numbers))


def prepare(grid: study.Grid, *, progress: bool = True) -> None:
    """Render the problems and pretrain the networks that ``grid`` needs, in this process.

    Both are cached on disk, so the engine's workers (one per core) load them instead of each
    rendering and pretraining the same ones side by side.
    """
    active = profile(grid.profile)
    for network in sorted({c["network"] for c in grid.configs}):
        pretrained_trunk(network, active.regression, active.analysis.resnet_pretrain_epochs)
    needed = {(c["problem"], c.get("dataset")) for c in grid.configs}
    for problem, dataset in sorted(needed, key=lambda item: (item[0], item[1] or "")):
        load_problem(
            problem,
            sizes=active.analysis,
            image_size=active.regression.image_size,
            progress=progress,
            dataset=dataset,
        )


def factor_table(
    store, name: str, *, datasets: Mapping | None = None
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """A table of §6.5–6.6 from the store: its long form and the thesis's layout.

    Returns
    -------
    (long, display)
        :func:`hri_workbench.analysis.tables.compare_factor` and
        :func:`~hri_workbench.analysis.tables.layout`.
    """
    spec = tables.FACTOR_TABLES[name]
    long = tables.compare_factor(store, spec, profile().name, datasets=datasets)
    return long, tables.layout(long, spec)


def beside_thesis(name: str, ours: pd.DataFrame) -> pd.DataFrame:
    """Our table (the thesis's layout) beside the thesis's, rows of either kept.

    Tables 6.2–6.10: column groups ``this run`` and ``thesis`` over (network, column). Tables
    6.11–6.13: the published methods (``quoted``), the thesis's baselines and ours, as rows.
    """
    if name in PUBLISHED:
        return pd.concat([PUBLISHED[name], ours])
    theirs = THESIS_TABLES[name]
    index = theirs.index.append(ours.index.difference(theirs.index, sort=False))
    both = pd.concat({"this run": ours.reindex(index), "thesis": theirs.reindex(index)}, axis=1)
    both = both.rename(index=lambda v: LABELS.get(v, v), level="variant")
    return mark_not_run(both, "this run")


def name_datasets(frame: pd.DataFrame, datasets: Mapping | None) -> pd.DataFrame:
    """The ``problem`` level of a table's index renamed ``"fld (lfw_net)"`` where on a real set."""
    real = _real(datasets)
    if not real or "problem" not in (frame.index.names or []):
        return frame
    return frame.rename(index=lambda p: f"{p} ({real[p]})" if p in real else p, level="problem")


def save_factor_table(
    store, name: str, *, datasets: Mapping | None = None
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Build a table of §6.5–6.6, save it beside the thesis's (``<name>.json`` …); return both.

    On a real data set (``datasets``) the problem's rows name it: ``fld (lfw_net)``.

    Returns
    -------
    (long, beside)
        The long form (for the claims; its ``dataset`` column) and the table beside the
        thesis's (for the notebook).
    """
    long, ours = factor_table(store, name, datasets=datasets)
    both = name_datasets(beside_thesis(name, ours), datasets)
    save_table(name, both)
    return long, both


def positioning(store, name: str, *, datasets: Mapping | None = None) -> pd.DataFrame:
    """Tables 6.11–6.13 from the store, beside the published methods and the thesis's runs.

    Our rows' ``source`` names a real data set (``"this run (lfw_net)"``).
    """
    ours = tables.positioning_table(store, name, profile().name, datasets=datasets)
    return beside_thesis(name, ours)


def figure_6_4_table(store, *, datasets: Mapping | None = None) -> pd.DataFrame:
    """Fig. 6.4's data from the store (:func:`hri_workbench.analysis.tables.figure_6_4_data`)."""
    return tables.figure_6_4_data(store, profile().name, datasets=datasets)


def curves(store, factor: str, *, datasets: Mapping | None = None) -> pd.DataFrame:
    """Figs. 6.1 (``"optimizer"``) and 6.2 (``"batch_size"``): the stored loss curves."""
    return tables.loss_curves(store, factor, profile().name, datasets=datasets)
