"""The thesis's chapter-6 numbers and the claims notebook 06 checks against its run.

The tables as printed are in :mod:`.thesis_tables` (re-exported here). :func:`claims` turns the
conclusions of §6.5–6.8 into :class:`hri_workbench.reports.Claim` rows, one per network and
problem the run measured: the thesis's intervals beside ours, and whether the conclusion holds
here. A conclusion about a *best* variant holds when that variant's median test MAE is the
lowest of its table (for a *significant* one, when it carries the stars of §6.4.1); about a
*safest* variant, when no other variant is significantly better and it is not circled.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping

import numpy as np
import pandas as pd

from ..reports import Claim
from .thesis_tables import MSE_COLUMNS, PUBLISHED, THESIS_TABLES, interval, thesis_table

__all__ = ["MSE_COLUMNS", "PUBLISHED", "THESIS_TABLES", "claims", "interval", "thesis_table"]

_NETWORK_NAMES = {"vgg16": "VGG-16", "resnet50": "ResNet-50"}
_PROBLEM_NAMES = {"biwi": "Biwi", "fld": "FLD", "parse": "Parse"}
NOT_MEASURED = "not run in this profile"


def _thesis_key(value) -> str:
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    return str(value)


def _thesis_cell(table: str, network: str, problem: str, value) -> str:
    frame = THESIS_TABLES[table]
    try:
        return frame.loc[(problem, _thesis_key(value)), (_NETWORK_NAMES[network], "MAE test")]
    except KeyError:
        return "-"


def _ours(long: pd.DataFrame | None, network: str, problem: str, value) -> pd.Series | None:
    if long is None or long.empty:
        return None
    hit = long[
        (long["network"] == network)
        & (long["problem"] == problem)
        & (long["variant"].astype(object) == value)
    ]
    return None if hit.empty else hit.iloc[0]


def _ours_cell(row: pd.Series | None) -> str:
    if row is None:
        return NOT_MEASURED
    return f"[{row['ci_low']:.2f} {row['ci_high']:.2f}]{row['mark']}"


def _group(long, network, problem) -> pd.DataFrame | None:
    if long is None or long.empty:
        return None
    hit = long[(long["network"] == network) & (long["problem"] == problem)]
    return None if len(hit) < 2 else hit


def _beats(table, long, network, problem, a, b, text) -> Claim:
    """Claim that variant ``a`` has a lower median test MAE than ``b``."""
    ra, rb = _ours(long, network, problem, a), _ours(long, network, problem, b)
    thesis = (
        f"{_thesis_cell(table, network, problem, a)} vs {_thesis_cell(table, network, problem, b)}"
    )
    if ra is None or rb is None:
        return Claim(text, thesis, NOT_MEASURED, None)
    return Claim(
        text, thesis, f"{_ours_cell(ra)} vs {_ours_cell(rb)}", bool(ra["median"] < rb["median"])
    )


def _extreme(table, long, network, problem, value, text, *, best: bool) -> Claim:
    """Claim that ``value`` has the lowest (``best``) or highest median test MAE of its group."""
    thesis = _thesis_cell(table, network, problem, value)
    group = _group(long, network, problem)
    row = _ours(long, network, problem, value)
    if group is None or row is None:
        return Claim(text, thesis, NOT_MEASURED, None)
    target = group["median"].min() if best else group["median"].max()
    return Claim(text, thesis, _ours_cell(row), bool(row["median"] == target))


def _safest(table, long, network, problem, value, text) -> Claim:
    """Claim that ``value`` is never significantly beaten nor circled (§6.5.2's "safest")."""
    thesis = _thesis_cell(table, network, problem, value)
    group = _group(long, network, problem)
    row = _ours(long, network, problem, value)
    if group is None or row is None:
        return Claim(text, thesis, NOT_MEASURED, None)
    starred = group["mark"].str.contains(r"\*", regex=True)
    holds = ("*" in row["mark"] or not starred.any()) and "°" not in row["mark"]
    return Claim(text, thesis, _ours_cell(row), bool(holds))


def _not_starred(table, long, network, problem, value, text) -> Claim:
    thesis = _thesis_cell(table, network, problem, value)
    row = _ours(long, network, problem, value)
    if row is None or _group(long, network, problem) is None:
        return Claim(text, thesis, NOT_MEASURED, None)
    return Claim(text, thesis, _ours_cell(row), "*" not in row["mark"])


# The claims of §6.5–6.6, in the order of the thesis's tables: (check, table, network, problem,
# variants, text). ``problem`` "each" gives one claim per problem of the run; a problem's name,
# one claim listed always; "if fld" / "if biwi", one claim only when that problem was run.
# ``{P}`` in the text is the problem's name, ``{N}`` the network's; the checks are above.
# fmt: off
_CLAIMS = (
    ("beats", "table_6_2", "vgg16", "each", ("BN", "none"),
     "Table 6.2, {P}: BN before REG helps VGG-16 (BN below B̄N)"),
    ("beats", "table_6_2", "vgg16", "each", ("BN", "BNB"),
     "Table 6.2, {P}: BN after the activation beats BNB for VGG-16"),
    ("not_starred", "table_6_2", "resnet50", "each", ("BN",),
     "Table 6.2, {P}: BN does not significantly help ResNet-50 (no stars)"),
    ("safest", "table_6_3", "vgg16", "each", ("11",),
     "Table 6.3, {P}: 11-DO is the safest dropout (never significantly beaten)"),
    ("worst", "table_6_3", "vgg16", "biwi", ("00",),
     "Table 6.3, Biwi: 00-DO is the worst dropout"),
    ("best", "table_6_4", "vgg16", "each", ("CB5",),
     "Table 6.4, {P}: fine-tuning VGG-16 from CB5 is best"),
    ("worst", "table_6_5", "resnet50", "each", ("CB5",),
     "Table 6.5, {P}: fine-tuning ResNet-50 from CB5 only is worst"),
    ("best", "table_6_6", "vgg16", "each", ("FC2",),
     "Table 6.6, {P}: regressing VGG-16 from FC2 is best"),
    # the thesis's FLD exceptions (§6.5.3–6.5.5)
    ("best", "table_6_5", "resnet50", "if fld", ("CB3",),
     "Table 6.5, FLD: fine-tuning ResNet-50 from CB3 (its baseline) is best"),
    ("best", "table_6_7", "resnet50", "if fld", ("CB5",),
     "Table 6.7, FLD: regressing ResNet-50 from CB5 beats GAP"),
    ("best", "table_6_8", "vgg16", "if fld", ("gmp",),
     "Table 6.8, FLD: GMP is the best pooling for {N}"),
    ("best", "table_6_8", "resnet50", "if fld", ("gmp",),
     "Table 6.8, FLD: GMP is the best pooling for {N}"),
    # §6.6: mirroring and the pre-processings
    ("beats", "table_6_9", "vgg16", "each", (True, False),
     "Table 6.9, {P}: mirroring the training images helps {N}"),
    ("best", "table_6_10", "vgg16", "if fld", ("eps-0",),
     "Table 6.10, FLD: ε-0 is the best crop for {N}"),
    ("worst", "table_6_10", "vgg16", "if fld", ("eps-50",),
     "Table 6.10, FLD: ε-50 is the worst crop for {N}"),
    ("beats", "table_6_9", "resnet50", "each", (True, False),
     "Table 6.9, {P}: mirroring the training images helps {N}"),
    ("best", "table_6_10", "resnet50", "if fld", ("eps-0",),
     "Table 6.10, FLD: ε-0 is the best crop for {N}"),
    ("worst", "table_6_10", "resnet50", "if fld", ("eps-50",),
     "Table 6.10, FLD: ε-50 is the worst crop for {N}"),
    ("best", "table_6_10", "vgg16", "if biwi", ("224",),
     "Table 6.10, Biwi: the 224 window is best for VGG-16"),
    ("worst", "table_6_10", "resnet50", "if biwi", ("224",),
     "Table 6.10, Biwi: the 224 window is worst for ResNet-50"),
)
# fmt: on

_CHECKS = {
    "beats": _beats,
    "not_starred": _not_starred,
    "safest": _safest,
    "best": functools.partial(_extreme, best=True),
    "worst": functools.partial(_extreme, best=False),
}


def _factor_claims(m: Mapping[str, pd.DataFrame], problems) -> list[Claim]:
    """The claims of :data:`_CLAIMS` for the problems of this run."""
    out = []
    for check, table, network, where, variants, text in _CLAIMS:
        if where == "each":
            chosen = problems
        elif where.startswith("if "):
            chosen = [where[3:]] if where[3:] in problems else []
        else:
            chosen = [where]
        for problem in chosen:
            words = text.format(P=_PROBLEM_NAMES[problem], N=_NETWORK_NAMES[network])
            out.append(_CHECKS[check](table, m.get(table), network, problem, *variants, words))
    return out


def _figure_claim(fig: pd.DataFrame | None) -> Claim:
    text = "Fig. 6.4: VGG-16's best-minus-worst margins are larger than ResNet-50's"
    if fig is None or fig.empty:
        return Claim(text, "larger in most factors and problems", NOT_MEASURED, None)
    wide = fig.pivot_table(index=["problem", "factor"], columns="network", values="improvement")
    if not {"VGG-16", "ResNet-50"} <= set(wide.columns):
        return Claim(text, "larger in most factors and problems", NOT_MEASURED, None)
    both = wide.dropna()
    if both.empty:
        return Claim(text, "larger in most factors and problems", NOT_MEASURED, None)
    larger = int((both["VGG-16"] > both["ResNet-50"]).sum())
    return Claim(
        text,
        "larger in most factors and problems",
        f"larger in {larger} of {len(both)} (factor, problem) pairs",
        bool(larger > len(both) / 2),
    )


def claims(
    measured: Mapping[str, pd.DataFrame],
    figure_6_4: pd.DataFrame | None = None,
    problems=("biwi", "fld", "parse"),
) -> list[Claim]:
    """The conclusions of §6.5–6.8 checked against this run.

    Parameters
    ----------
    measured : mapping
        Table name (``"table_6_2"`` …) → its long form
        (:func:`hri_workbench.analysis.tables.compare_factor`); a table left out gives claims
        that this run cannot tell (``holds`` None).
    figure_6_4 : DataFrame, optional
        :func:`hri_workbench.analysis.tables.figure_6_4_data`.
    problems : sequence of str
        The problems to check.

    Returns
    -------
    list of Claim
    """
    problems = tuple(problems)
    return [
        *_factor_claims(measured, problems),
        _figure_claim(figure_6_4),
    ]
