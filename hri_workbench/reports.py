"""Where a notebook's tables, figures and metrics go: ``reports/<notebook>/`` (DESIGN §2).

Every table a notebook reproduces is saved three ways (CSV for spreadsheets, JSON for checks,
LaTeX for papers), so that a run can be checked by reading JSON::

    hw.reports.set_notebook("04_inverse_regression")   # once, at the top of a notebook
    hw.reports.save_table("table_4_1", df)              # reports/04_inverse_regression/table_4_1.*
    hw.reports.save_figure("fig_4_2", fig)
    hw.reports.save_metrics("summary", {"mae": 3.1})

The notebook's name comes from :func:`set_notebook`, or from ``HRI_NOTEBOOK``, which the headless
runner sets. The root folder is :func:`hri_workbench.paths.reports_root` (``HRI_REPORTS_DIR``).
Every file is written under a temporary name and then renamed, so a reader never sees half a file.

The JSON of a table is ``{"name", "notebook", "profile", "index", "columns", "records"}``, where
``records`` is one object per row, the index columns included; NaN becomes ``null``.
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .io import write_atomic
from .paths import reports_root

__all__ = [
    "current_notebook",
    "notebook_dir",
    "save_figure",
    "save_metrics",
    "save_table",
    "set_notebook",
    "to_jsonable",
    "write_atomic",
]

_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
_notebook: str | None = None


def _check_name(name: str, what: str) -> str:
    if not isinstance(name, str) or not _NAME.match(name) or name.endswith("."):
        raise ValueError(
            f"{what} {name!r} must be a plain file name: letters, digits, '_', '-', '.', "
            "starting with a letter or digit"
        )
    return name


def set_notebook(name: str) -> Path:
    """Say which notebook is running, so that reports go to ``reports/<name>/``.

    Returns the folder.
    """
    global _notebook
    _notebook = _check_name(name, "notebook name")
    return notebook_dir()


def current_notebook() -> str:
    """The notebook that reports are written for: :func:`set_notebook`, else ``$HRI_NOTEBOOK``."""
    name = _notebook or os.environ.get("HRI_NOTEBOOK", "").strip()
    if not name:
        raise RuntimeError(
            "no notebook is set for reports: call hri_workbench.reports.set_notebook('<name>') "
            "first (the headless runner sets HRI_NOTEBOOK itself)"
        )
    return _check_name(name, "notebook name")


def notebook_dir(notebook: str | None = None) -> Path:
    """``reports/<notebook>/``, created if needed."""
    folder = reports_root() / (
        _check_name(notebook, "notebook name") if notebook else current_notebook()
    )
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def _write_text(path: Path, text: str) -> Path:
    return write_atomic(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def to_jsonable(value: Any) -> Any:
    """Plain JSON data from numpy scalars and arrays, paths, mappings and sequences; NaN → None."""
    if isinstance(value, Mapping):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple | set | frozenset):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, Path):
        return str(value)
    if value is None or isinstance(value, bool | int | float | str):
        return value
    raise TypeError(f"cannot write {type(value).__name__} {value!r} as JSON")


def _profile_name() -> str:
    from .profiles import profile

    return profile().name


def _flat_columns(df):
    out = df.copy()
    if getattr(out.columns, "nlevels", 1) > 1:
        out.columns = [" / ".join(str(c) for c in col if str(c)) for col in out.columns]
    else:
        out.columns = [str(c) for c in out.columns]
    return out


def save_table(
    name: str, df, *, latex: str | None = None, notebook: str | None = None
) -> dict[str, Path]:
    """Save a table as ``<name>.csv``, ``<name>.json`` and ``<name>.tex``.

    Parameters
    ----------
    name : str
        File stem, e.g. ``"table_6_3"``.
    df : pandas.DataFrame
        The table. A MultiIndex on the columns is flattened to ``"level0 / level1"`` names.
    latex : str, optional
        LaTeX to write instead of ``df.to_latex()`` (for instance the thesis's bracket notation
        from :func:`hri_workbench.stats.tables.to_latex`).
    notebook : str, optional
        Overrides the current notebook.

    Returns
    -------
    dict
        ``{"csv": path, "json": path, "tex": path}``.
    """
    import pandas as pd

    _check_name(name, "table name")
    if not isinstance(df, pd.DataFrame):
        raise TypeError(f"save_table({name!r}) needs a pandas DataFrame, got {type(df).__name__}")
    folder = notebook_dir(notebook)
    flat = _flat_columns(df)
    index_names = [
        str(n) if n is not None else ("index" if flat.index.nlevels == 1 else f"index_{i}")
        for i, n in enumerate(flat.index.names)
    ]
    flat.index.names = index_names
    records = json.loads(flat.reset_index().to_json(orient="records", double_precision=15))
    payload = {
        "name": name,
        "notebook": folder.name,
        "profile": _profile_name(),
        "index": index_names,
        "columns": list(flat.columns),
        "records": records,
    }
    paths = {
        "csv": _write_text(folder / f"{name}.csv", flat.to_csv()),
        "json": _write_text(
            folder / f"{name}.json", json.dumps(payload, indent=2, ensure_ascii=False) + "\n"
        ),
        "tex": _write_text(folder / f"{name}.tex", latex if latex is not None else flat.to_latex()),
    }
    return paths


def save_figure(name: str, fig, *, dpi: int = 150, notebook: str | None = None) -> Path:
    """Save a matplotlib figure as ``<name>.png``; returns the path."""
    _check_name(name, "figure name")
    if not hasattr(fig, "savefig"):
        raise TypeError(
            f"save_figure({name!r}) needs a matplotlib Figure, got {type(fig).__name__}"
        )
    folder = notebook_dir(notebook)
    return write_atomic(
        folder / f"{name}.png",
        lambda tmp: fig.savefig(tmp, format="png", dpi=dpi, bbox_inches="tight"),
    )


def save_metrics(name: str, metrics: Mapping[str, Any], *, notebook: str | None = None) -> Path:
    """Save a mapping of measured values as ``<name>.json`` (with the notebook and profile)."""
    _check_name(name, "metrics name")
    if not isinstance(metrics, Mapping):
        raise TypeError(f"save_metrics({name!r}) needs a mapping, got {type(metrics).__name__}")
    folder = notebook_dir(notebook)
    payload = {
        "name": name,
        "notebook": folder.name,
        "profile": _profile_name(),
        "metrics": to_jsonable(metrics),
    }
    text = json.dumps(payload, indent=2, ensure_ascii=False, allow_nan=False) + "\n"
    return _write_text(folder / f"{name}.json", text)
