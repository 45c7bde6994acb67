"""Progress bars that end well: ``tqdm.auto`` bars that stay, and end full when a loop stops early.

In JupyterLab a ``tqdm.auto`` bar is a widget. Two habits left broken bars behind:

- ``leave=False`` closes the widget but leaves its output in the notebook, which after a reload
  shows "Error displaying widget: model not found": :func:`progress_bar` always leaves its bar;
- a loop that stops before its total (early stopping, runs reused from another table) closes its
  bar red and part-full: :func:`finish` first shrinks the total to what was done, so the bar ends
  green and full.

Everything that takes more than a few seconds shows one of these bars (``progress=True``).
"""

from __future__ import annotations

from collections.abc import Iterable

from tqdm.auto import tqdm

__all__ = ["finish", "progress_bar"]


def progress_bar(
    iterable: Iterable | None = None,
    *,
    total: float | None = None,
    desc: str | None = None,
    unit: str = "it",
    disable: bool = False,
) -> tqdm:
    """A ``tqdm.auto`` bar that stays when closed (never ``leave=False``).

    Close it with :func:`finish`.

    Parameters
    ----------
    iterable : iterable, optional
    total : float, optional
        Default: ``len(iterable)`` when it has one.
    desc, unit : str
    disable : bool
        No bar at all (``progress=False``).
    """
    return tqdm(iterable, total=total, desc=desc, unit=unit, disable=disable, leave=True)


def finish(bar: tqdm) -> None:
    """Close ``bar`` as done: a loop that stopped early ends with a full bar of what it did."""
    if not bar.disable and bar.total is not None and bar.n < bar.total:
        bar.total = bar.n
        bar.refresh()
    bar.close()
