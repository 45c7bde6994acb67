"""Where a notebook's tables, figures and metrics go: ``reports/<notebook>/`` (DESIGN §2).

Every table a notebook reproduces is saved three ways (CSV for spreadsheets, JSON for checks,
LaTeX for papers), so that a run can be checked by reading JSON::

    hw.reports.set_notebook("04_inverse_regression")   # once, at the top of a notebook
    hw.reports.save_table("table_4_1", df)              # reports/04_inverse_regression/table_4_1.*
    hw.reports.save_figure("fig_4_2", fig)
    hw.reports.save_metrics("summary", {"mae": 3.1})
    hw.reports.save_claims(c4.thesis.claims(results))  # reports/04_.../thesis_claims.*

The notebook's name comes from :func:`set_notebook`, or from ``HRI_NOTEBOOK``, which the headless
runner sets. The root folder is :func:`hri_workbench.paths.reports_root` (``HRI_REPORTS_DIR``).
Every file is written under a temporary name and then renamed, so a reader never sees half a file.

The JSON of a table is ``{"name", "notebook", "profile", "index", "columns", "records"}``, where
``records`` is one object per row, the index columns included; NaN becomes ``null``.

Every notebook ends with the thesis's claims checked against its run (DESIGN §6): a list of
:class:`Claim` (built by the chapter's ``thesis.claims``), laid out by :func:`claims_table` in one
schema for every chapter — ``claim`` (index), ``thesis``, ``this run``, ``holds here`` (True,
False, or None where this run cannot tell).
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .io import write_atomic
from .paths import reports_root
from .profiles import profile

__all__ = [
    "Claim",
    "claims_table",
    "current_notebook",
    "mark_not_run",
    "notebook_dir",
    "save_claims",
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


NOT_RUN = "not run in this profile"


def mark_not_run(table: pd.DataFrame, group: str, text: str = NOT_RUN) -> pd.DataFrame:
    """Say so where a thesis's row has no measurement of this run, instead of showing NaN.

    A table set beside the thesis's keeps every row of the thesis's; a smaller profile measures
    only some of them (``ci`` runs one window of Table 3.1). The cells under the top column level
    ``group`` (``"this run"``) of the rows where all of them are missing get ``text``.

    Returns
    -------
    pandas.DataFrame
        A copy of ``table``.
    """
    ours = [c for c in table.columns if (c[0] if isinstance(c, tuple) else c) == group]
    if not ours:
        raise ValueError(f"table has no column group {group!r}: {list(table.columns)}")
    out = table.astype(dict.fromkeys(ours, object))
    missing = out[ours].isna().all(axis=1)
    out.loc[missing, ours] = text
    return out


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


@dataclass(frozen=True)
class Claim:
    """One claim of the thesis, checked against this run.

    Attributes
    ----------
    claim : str
        What the thesis says, in words, with the table or figure it rests on.
    thesis : str
        The thesis's own figures behind it (``"7.61 vs 8.60"``), or ``""`` where it states the
        claim without numbers.
    this_run : str
        The same figures measured in this run.
    holds : bool or None
        Whether the claim holds in this run; None where this run cannot tell (a cell it did
        not measure).
    """

    claim: str
    thesis: str
    this_run: str
    holds: bool | None

    @classmethod
    def versus(
        cls,
        claim: str,
        ours: tuple[float, float],
        thesis: tuple[float, float] | None = None,
        *,
        lower_is_better: bool = True,
        fmt: str = "{:.2f}",
        unit: str = "",
    ) -> Claim:
        """Claim that A beats B, with ``ours = (a, b)``.

        It holds when ``a < b`` (``a > b`` when higher is better), and cannot be told when
        either is NaN.

        >>> Claim.versus("DeepGUM beats L2", (7.6, 8.6), (7.61, 8.60)).this_run
        '7.60 vs 8.60'
        """

        def pair(values):
            return " vs ".join(fmt.format(v) + unit for v in values)

        a, b = (float(v) for v in ours)
        holds = (
            None if math.isnan(a) or math.isnan(b) else bool(a < b if lower_is_better else a > b)
        )
        return cls(claim, pair(thesis) if thesis is not None else "", pair((a, b)), holds)

    @classmethod
    def gain(
        cls,
        claim: str,
        ours: float,
        thesis: float | None = None,
        *,
        fmt: str = "{:+.1f}",
        unit: str = " points",
    ) -> Claim:
        """Claim that A improves on B, by ``ours`` (A's score − B's, or B's error − A's).

        It holds when ``ours`` is positive, and cannot be told when it is NaN.

        >>> Claim.gain("full beats single on A", 24.66, 18.2).thesis
        '+18.2 points'
        """
        ours = float(ours)
        text = "" if thesis is None else fmt.format(float(thesis)) + unit
        holds = None if math.isnan(ours) else bool(ours > 0)
        return cls(claim, text, fmt.format(ours) + unit, holds)


def claims_table(claims: Iterable[Claim]) -> pd.DataFrame:
    """The claims as one table: index ``claim``; columns ``thesis``, ``this run``, ``holds here``.

    Raises
    ------
    TypeError
        When an item is not a :class:`Claim`.
    ValueError
        When two claims have the same text (the index names each claim once).
    """
    claims = list(claims)
    for k, c in enumerate(claims):
        if not isinstance(c, Claim):
            raise TypeError(f"claims[{k}] is a {type(c).__name__}, not a hw.reports.Claim")
    texts = [c.claim for c in claims]
    repeated = sorted({t for t in texts if texts.count(t) > 1})
    if repeated:
        raise ValueError(f"claims must be distinct; repeated: {repeated}")
    table = pd.DataFrame(
        {
            "thesis": [c.thesis for c in claims],
            "this run": [c.this_run for c in claims],
            "holds here": pd.array([c.holds for c in claims], dtype="boolean"),
        },
        index=pd.Index(texts, name="claim"),
    )
    return table


def save_claims(
    claims: Iterable[Claim], name: str = "thesis_claims", *, notebook: str | None = None
) -> pd.DataFrame:
    """Save :func:`claims_table` of ``claims`` as a table (:func:`save_table`) and return it."""
    table = claims_table(claims)
    save_table(name, table, notebook=notebook)
    return table
