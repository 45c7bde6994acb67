"""Argument checks shared by the package: one wording for every "must be a number in ..." error.

Configuration dataclasses and estimators check their scalar arguments here, so that a wrong
value always gets the same kind of message, naming the argument, the range it must be in and
what it got (DESIGN §8)::

    check_real(lr, "lr", low=0, low_open=True)          # lr must be a real number in (0, inf)
    check_int(n_envs, "n_envs", low=1)                   # n_envs must be an integer in [1, inf)
    check_choice(reward, "reward", ("face", "speaker"))

Booleans are not numbers here (``True`` is an ``int`` to Python, but never a learning rate), and
NaN is in no interval. scikit-learn's :func:`sklearn.utils.check_scalar` accepts both, which is
why this module exists; estimators may still use it for their own parameters.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Collection
from typing import Any

import numpy as np

__all__ = ["check_choice", "check_int", "check_real", "is_real"]


def is_real(value: Any) -> bool:
    """Whether ``value`` is a real number (numpy scalars included), not a boolean."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)


def _interval(low, high, low_open: bool, high_open: bool) -> str:
    lo = "-inf" if low is None else f"{low:g}"
    hi = "inf" if high is None else f"{high:g}"
    left = "(" if low_open or low is None else "["
    right = ")" if high_open or high is None else "]"
    return f"{left}{lo}, {hi}{right}"


def _inside(value, low, high, low_open: bool, high_open: bool) -> bool:
    if value != value:  # NaN
        return False
    if low is not None and (value < low or (low_open and value == low)):
        return False
    return not (high is not None and (value > high or (high_open and value == high)))


def check_real(
    value: Any,
    name: str,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
    finite: bool = True,
) -> float:
    """Check that ``value`` is a real number in the interval given; return it as a float.

    Parameters
    ----------
    value : object
        The argument to check.
    name : str
        Its name, for the message.
    low, high : float, optional
        The bounds (None: unbounded on that side).
    low_open, high_open : bool, default False
        Exclude the bound itself.
    finite : bool, default True
        Reject infinities even where the interval is unbounded.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        Naming ``name``, the interval and the value, when ``value`` is not a real number (a
        boolean, a string, None) or lies outside the interval (NaN lies outside every one).
    """
    where = _interval(low, high, low_open, high_open)
    if not is_real(value) or not _inside(value, low, high, low_open, high_open):
        raise ValueError(f"{name} must be a real number in {where}, got {value!r}")
    if finite and not math.isfinite(value):
        raise ValueError(f"{name} must be a finite real number in {where}, got {value!r}")
    return float(value)


def check_int(value: Any, name: str, *, low: int | None = None, high: int | None = None) -> int:
    """Check that ``value`` is an integer in ``[low, high]``; return it as an ``int``.

    numpy integers are integers; booleans are not.

    Raises
    ------
    ValueError
        Naming ``name``, the interval and the value.
    """
    if (
        not isinstance(value, numbers.Integral)
        or isinstance(value, bool | np.bool_)
        or not _inside(value, low, high, False, False)
    ):
        raise ValueError(
            f"{name} must be an integer in {_interval(low, high, False, False)}, got {value!r}"
        )
    return int(value)


def check_choice(value: Any, name: str, choices: Collection) -> Any:
    """Check that ``value`` is one of ``choices``; return it.

    Raises
    ------
    ValueError
        Naming ``name``, the choices and the value.
    """
    try:
        known = value in choices
    except TypeError:  # an unhashable value asked of a set
        known = False
    if not known:
        listed = ", ".join(repr(c) for c in choices)
        raise ValueError(f"{name} must be one of {listed}; got {value!r}")
    return value
