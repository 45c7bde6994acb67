"""The exercise notebooks, as handed out and with the reference solutions filled in.

An exercise notebook (``notebooks/exercises/0N_<chapter>_exercises.ipynb``) marks each stub
cell — a function whose body raises ``NotImplementedError`` — with the cell metadata
``{"hri_workbench": {"solution": "<name>"}}``, ``<name>`` being the stub's function and a
function of :mod:`.solutions`. :func:`with_solutions` replaces each marked cell's source by the
source of that function (so the solutions handed to a teacher are the very functions the tests
hold equal to the package, and never drift from the checks); :func:`write_solutions` does it for
every exercise notebook (``hri-workbench exercises solutions OUT_DIR``).
"""

from __future__ import annotations

import copy
import inspect
import os
from pathlib import Path

import nbformat

from ..io import write_atomic
from ..paths import notebooks_root
from . import solutions

__all__ = ["exercise_notebooks", "solution_cells", "with_solutions", "write_solutions"]


def exercise_notebooks(root: str | os.PathLike | None = None) -> list[Path]:
    """The exercise notebooks under ``root`` (default ``notebooks/exercises/``), sorted."""
    root = Path(root) if root is not None else notebooks_root() / "exercises"
    return sorted(p for p in root.glob("*_exercises.ipynb") if not p.name.startswith("."))


def solution_cells(nb) -> dict[int, str]:
    """Index of each stub cell of a notebook → the name of its reference solution."""
    out = {}
    for i, cell in enumerate(nb.cells):
        name = cell.get("metadata", {}).get("hri_workbench", {}).get("solution")
        if cell.get("cell_type") == "code" and name:
            out[i] = name
    return out


def _solution_source(name: str, where: str) -> str:
    fn = getattr(solutions, name, None)
    if name not in solutions.__all__ or not callable(fn):
        raise ValueError(
            f"{where}: the stub cell names the solution {name!r}, which is not a function of "
            f"hri_workbench.exercises.solutions ({', '.join(solutions.__all__)})"
        )
    return inspect.getsource(fn).rstrip() + "\n"


def with_solutions(nb, name: str = "notebook"):
    """A copy of ``nb`` whose stub cells hold the reference solutions.

    Raises
    ------
    ValueError
        When ``nb`` has no stub cell, or a stub names no function of :mod:`.solutions`
        (``name`` is the notebook named in the message).
    """
    cells = solution_cells(nb)
    if not cells:
        raise ValueError(f"{name}: no stub cell (metadata hri_workbench.solution) to fill in")
    out = copy.deepcopy(nb)
    for i, solution in cells.items():
        out.cells[i].source = _solution_source(solution, f"{name}, cell {i}")
    out.metadata.setdefault("hri_workbench", {})["with_solutions"] = True
    return out


def write_solutions(
    out_dir: str | os.PathLike, root: str | os.PathLike | None = None
) -> list[Path]:
    """Write every exercise notebook with the reference solutions filled in to ``out_dir``.

    Parameters
    ----------
    out_dir : path-like
        Created if needed; each notebook keeps its file name.
    root : path-like, optional
        Where the exercise notebooks are (default ``notebooks/exercises/``).

    Returns
    -------
    list of Path
        The notebooks written (each written to a temporary name, then renamed).
    """
    paths = exercise_notebooks(root)
    if not paths:
        raise FileNotFoundError(f"no *_exercises.ipynb under {root or notebooks_root()}")
    out_dir = Path(out_dir)
    written = []
    for path in paths:
        nb = with_solutions(nbformat.read(path, as_version=4), path.name)
        target = out_dir / path.name
        written.append(write_atomic(target, lambda tmp, nb=nb: nbformat.write(nb, str(tmp))))
    return written
