"""Table helpers: "mean ± std over runs" (Chapter 3) and the bracket notation of Chapter 6.

Chapter 3's tables report a mean and standard deviation over runs ("1.83 ± 0.02" over 5 runs);
Chapter 6's report the 95% interval of the median with the marks of §6.4.1, "[3.66 3.79]***".
:func:`bracket`, :func:`to_html` and :func:`to_latex` render a :func:`hri_workbench.stats.compare`
table in that notation, for the notebook and for the report.
"""

from __future__ import annotations

import html as _html
import re
from collections.abc import Sequence

import pandas as pd

__all__ = ["HTMLTable", "bracket", "mean_std", "to_html", "to_latex"]

_COMPARE_COLUMNS = ("ci_low", "ci_high", "mark")


class HTMLTable(str):
    """An HTML string that Jupyter displays as a table."""

    def _repr_html_(self) -> str:
        return str(self)


def mean_std(
    df: pd.DataFrame, value: str, by: str | Sequence[str], digits: int = 2, ddof: int = 1
) -> pd.DataFrame:
    """Mean and standard deviation of ``value`` over runs, grouped by ``by``.

    Parameters
    ----------
    df : pandas.DataFrame
        One row per run (for instance a training history's final rows).
    value : str
        Column to summarise.
    by : str or list of str
        Grouping column(s), e.g. ``"net"``.
    digits : int
        Decimals of the ``"mean ± std"`` text.
    ddof : int
        Delta degrees of freedom of the standard deviation (1: the sample standard deviation).

    Returns
    -------
    pandas.DataFrame
        Indexed by ``by``, with columns ``runs``, ``mean``, ``std`` and ``text``
        (``"1.83 ± 0.02"``).
        A group of one run has std NaN and text ``"1.83"``.
    """
    if not isinstance(df, pd.DataFrame):
        raise TypeError(f"mean_std needs a DataFrame, got {type(df).__name__}")
    keys = [by] if isinstance(by, str) else list(by)
    missing = [c for c in [value, *keys] if c not in df.columns]
    if missing:
        raise KeyError(
            f"mean_std: columns {missing} are not in the table (columns: {list(df.columns)})"
        )
    if not pd.api.types.is_numeric_dtype(df[value]):
        raise TypeError(f"mean_std: column {value!r} is not numeric (dtype {df[value].dtype})")
    grouped = df.groupby(keys, sort=False)[value]
    out = pd.DataFrame(
        {"runs": grouped.count(), "mean": grouped.mean(), "std": grouped.std(ddof=ddof)}
    )
    out["text"] = [
        f"{m:.{digits}f}" if pd.isna(s) else f"{m:.{digits}f} ± {s:.{digits}f}"
        for m, s in zip(out["mean"], out["std"], strict=True)
    ]
    return out


def _check_compare(table: pd.DataFrame) -> None:
    missing = [c for c in _COMPARE_COLUMNS if c not in table.columns]
    if missing:
        raise ValueError(
            f"not a compare() table: columns {missing} are missing (columns: {list(table.columns)})"
        )


def bracket(table: pd.DataFrame, digits: int = 2) -> pd.Series:
    """``"[low high]marks"`` for each row of a compare table, as plain text."""
    _check_compare(table)
    return pd.Series(
        [
            f"[{lo:.{digits}f} {hi:.{digits}f}]{mk}"
            for lo, hi, mk in zip(table["ci_low"], table["ci_high"], table["mark"], strict=True)
        ],
        index=table.index,
        name="95% CI",
    )


def _display_frame(table: pd.DataFrame, digits: int, render_cell) -> pd.DataFrame:
    _check_compare(table)
    out = pd.DataFrame(index=table.index)
    if "median" in table.columns:
        out["median"] = [f"{v:.{digits}f}" for v in table["median"]]
    out["95% CI of the median"] = [
        render_cell(f"[{lo:.{digits}f} {hi:.{digits}f}]", mk)
        for lo, hi, mk in zip(table["ci_low"], table["ci_high"], table["mark"], strict=True)
    ]
    return out


def to_html(table: pd.DataFrame, digits: int = 2) -> HTMLTable:
    """The compare table as HTML, marks as superscripts: ``[3.66 3.79]<sup>***</sup>``."""

    def cell(interval: str, mark: str) -> str:
        return _html.escape(interval) + (f"<sup>{_html.escape(mark)}</sup>" if mark else "")

    frame = _display_frame(table, digits, cell)
    frame.index = [_html.escape(str(i)) for i in frame.index]
    return HTMLTable(frame.to_html(escape=False, classes="hri-compare", border=0))


_LATEX_SPECIAL = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"\_",
    "{": r"\{",
    "}": r"\}",
    "~": r"\textasciitilde{}",
    "^": r"\textasciicircum{}",
}
_LATEX_RE = re.compile("|".join(re.escape(c) for c in _LATEX_SPECIAL))


def _latex_escape(text: str) -> str:
    return _LATEX_RE.sub(lambda m: _LATEX_SPECIAL[m.group(0)], text)


def to_latex(table: pd.DataFrame, digits: int = 2, caption: str | None = None) -> str:
    r"""The compare table as a LaTeX ``tabular``: ``[3.66 3.79]$^{***}$``, circles as ``\circ``."""

    def cell(interval: str, mark: str) -> str:
        if not mark:
            return interval
        sup = mark.replace("°", r"\circ")
        return f"{interval}$^{{{sup}}}$"

    frame = _display_frame(table, digits, cell)
    header = ["configuration", *frame.columns]
    lines = [
        r"\begin{tabular}{l" + "r" * len(frame.columns) + "}",
        r"\hline",
        " & ".join(_latex_escape(h) for h in header) + r" \\",
        r"\hline",
    ]
    for name, row in frame.iterrows():
        lines.append(" & ".join([_latex_escape(str(name)), *row.tolist()]) + r" \\")
    lines += [r"\hline", r"\end{tabular}"]
    body = "\n".join(lines)
    if caption is not None:
        body = (
            "\\begin{table}\n\\centering\n"
            + body
            + f"\n\\caption{{{_latex_escape(caption)}}}\n\\end{{table}}"
        )
    return body + "\n"
