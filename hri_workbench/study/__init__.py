"""The study engine: grids of (configuration, seed) runs, run locally or on Dask, in SQLite.

Chapter 6 of the thesis rests on more than 600 training runs (§6.3); chapters 3 and 4 on dozens
each. A study here is a **grid** (:mod:`.grid`: a baseline with one factor changed at a time,
× seeds, from a TOML/YAML file or a list of configurations) of a **registered run**
(:mod:`.registry`: a function of ``(config, seed)`` → :class:`RunResult`), run by :func:`run`
(:mod:`.runner`: local processes or a Dask cluster) into a **store** (:mod:`.store`: one SQLite
row per finished run, per-sample errors kept), from which :func:`table` builders make the
thesis's tables. A study killed at any moment resumes without redoing a finished run and without
losing one (DESIGN §8).

Modules: ``registry`` (run and table registration), ``grid`` (grid files, keys), ``store``
(SQLite, claims), ``runner`` (the loop, the workers), ``readback`` (a grid's finished runs for
a notebook that would otherwise train them), ``runs`` (the package's own runs: the demo
runs, chapter 3's trainings, chapter 4's Table 4.2 cells), ``cli`` (``hri-workbench study``),
``grids/`` (the shipped grids).
"""

from __future__ import annotations

from .._lazy import lazy_getattr

__all__ = [
    "Grid",
    "GridError",
    "RunResult",
    "RunSpec",
    "Status",
    "Store",
    "StoreError",
    "Summary",
    "finished_runs",
    "grid_names",
    "load_grid",
    "register",
    "run",
    "status",
    "table",
]

__getattr__ = lazy_getattr(
    __name__,
    {
        "Grid": "grid",
        "GridError": "grid",
        "RunSpec": "grid",
        "grid_names": "grid",
        "load_grid": "grid",
        "RunResult": "registry",
        "register": "registry",
        "table": "registry",
        "Store": "store",
        "StoreError": "store",
        "Status": "runner",
        "Summary": "runner",
        "finished_runs": "readback",
        "run": "runner",
        "status": "runner",
    },
)


def __dir__() -> list[str]:
    return sorted(__all__)
