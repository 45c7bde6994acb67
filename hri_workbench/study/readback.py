"""Reading a grid's finished runs back from a study store, for a notebook that would train them.

Notebooks 03 and 04 train their ``full`` profile's runs themselves unless a study store already
holds them (after ``hri-workbench study run gaze-full --store PATH`` on a cluster, say):
:func:`finished_runs` finds, among a grid's runs *at the code's current run versions*, those the
store holds as done, and says in a sentence what it found, for the notebook to print. The
chapters rebuild their own result objects from them
(:func:`hri_workbench.gaze.experiments.stored_runs`,
:func:`hri_workbench.inverse.experiments.stored_table_4_2`).
"""

from __future__ import annotations

import os
from pathlib import Path

from .grid import Grid, RunSpec, load_grid
from .store import Store

__all__ = ["finished_runs"]


def finished_runs(
    grid: str | Grid, profile_name: str, store: Store | str | os.PathLike | None = None
) -> tuple[Store | None, list[tuple[RunSpec, dict]], str]:
    """The done runs of ``grid`` in a study store, when the grid is the profile's.

    Parameters
    ----------
    grid : str or Grid
        A grid name (``hri_workbench/study/grids/``) or a loaded grid.
    profile_name : str
        The notebook's profile: a grid of another profile (``gaze-full`` is ``full``'s) has no run
        of this profile's sizes, and nothing is read.
    store : Store or path, optional
        Default ``reports/study.sqlite`` (``$HRI_REPORTS_DIR``), the CLI's default store; a path
        where no file is means no store (nothing is created).

    Returns
    -------
    (Store or None, list of (RunSpec, dict), str)
        The store (None when none is read), the done runs in the grid's order with
        :meth:`Store.finished`'s record of each, and a sentence saying what was found.
    """
    from .cli import default_store  # local: cli imports this module's package lazily too

    grid = load_grid(grid) if isinstance(grid, str) else grid
    if grid.profile != profile_name:
        note = f"grid {grid.name} holds the {grid.profile} profile's runs"
        return None, [], f"{note}: this {profile_name} run trains its own"
    if not isinstance(store, Store):
        path = Path(store) if store is not None else default_store()
        if not path.is_file():
            return None, [], f"no study store at {path}: the runs of {grid.name} train here"
        store = Store(path)
    specs = grid.runs
    records = store.finished(s.key for s in specs)
    done = [
        (s, records[s.key])
        for s in specs
        if s.key in records and records[s.key]["profile"] in (None, grid.profile)
    ]
    note = f"read {len(done)} of the {len(specs)} runs of {grid.name} from the study store"
    note += f" {store.path}"
    if len(done) < len(specs):
        note += f"; the other {len(specs) - len(done)} train here"
    return store, done, note
