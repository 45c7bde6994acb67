"""How an exercise check runs a student's function and explains what is wrong (DESIGN §5).

A check (``hw.exercises.check_median_ci(fn)`` …) is a list of hidden :class:`Case` objects —
arguments and the expected answer, computed by the package's own implementation — handed to
:func:`run_check`, which calls the student's function on each case and

- returns True and prints one line when every case passes;
- prints ``not answered yet`` and returns False when the function raises
  ``NotImplementedError`` (the stub as handed out), so that a notebook as handed out still runs
  to the end, as Neuromatch Academy's do;
- otherwise prints the first failing case — its name, its input, what was expected, what came
  back, and a hint tied to the thesis's equation — and returns False. A wrong type, a wrong
  shape, NaN, or an exception raised inside the student's code are explained the same way: a
  check never raises on a wrong answer.

The hint is the case's own, or the check's, unless the answer matches a known mistake
(:class:`Mistake`, a typical wrong answer written as a function): then that mistake's
message is shown, which names what was done wrong ("you took the j-th value 0-based").

Each result is kept (:func:`results`) so that the notebook's last cell can save them with
:func:`save_results` (``reports/<notebook>/exercise_results.json``), which the tests read.

Written by hand: no testing library explains a numerical answer this way to a student
(``numpy.testing`` raises, nbgrader needs a grading server).
"""

from __future__ import annotations

import copy
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "Case",
    "Mistake",
    "compare_values",
    "results",
    "run_check",
    "save_results",
]

#: Outcomes recorded by :func:`run_check`.
PASSED, FAILED, NOT_ANSWERED = "passed", "failed", "not answered"

_RESULTS: dict[str, str] = {}
_RAISED = object()  # stands for the answer of a function that raised


@dataclass(frozen=True)
class Case:
    """One hidden case: the arguments, the expected answer and what to say when it fails.

    Attributes
    ----------
    name : str
        What the case tests, in words ("ties: 9 values, 4 of them equal to the median").
    args : tuple
        Positional arguments of the student's function (deep-copied before each call, so that a
        function that sorts in place changes nothing for the next case).
    expected : object
        The answer of the package's implementation: a number, an array, a tuple of them.
    kwargs : dict
        Keyword arguments.
    hint : str
        Said when this case fails (in place of the check's general hint), unless a
        :class:`Mistake` matches.
    """

    name: str
    args: tuple
    expected: Any
    kwargs: dict = field(default_factory=dict)
    hint: str = ""


@dataclass(frozen=True)
class Mistake:
    """A typical wrong answer: ``fn`` computes it, ``message`` says what was done wrong."""

    message: str
    fn: Callable[..., Any]


def _short(value: Any, limit: int = 160) -> str:
    """A one-line repr of an input or an answer, cut at ``limit`` characters."""
    try:
        text = _repr(value, limit)
    except Exception:  # a student's object whose repr raises
        text = f"<{type(value).__name__}>"
    text = " ".join(text.split())
    return text if len(text) <= limit else text[: limit - 1] + "…"


def _repr(value: Any, limit: int) -> str:
    if isinstance(value, np.ndarray):
        with np.printoptions(precision=4, suppress=True, threshold=12, edgeitems=3):
            text = f"array(shape={value.shape}, {np.array2string(value, separator=', ')})"
    elif isinstance(value, tuple):
        text = "(" + ", ".join(_short(v, limit) for v in value) + ")"
    elif isinstance(value, float | np.floating):
        text = f"{float(value):.6g}"
    else:
        text = repr(value)
    return text


def _as_float_array(value: Any) -> np.ndarray | None:
    try:
        arr = np.asarray(value, dtype=float)
    except Exception:  # a ragged list, a dict, a torch tensor that requires grad, ...
        return None
    return arr


def _form_problem(got: Any, arr: np.ndarray | None, expected: np.ndarray) -> str | None:
    """What is wrong with the answer's type or shape, or None."""
    if got is None:
        return "came back as None: does the function end with a `return`?"
    if arr is None or arr.dtype == object:
        return f"came back as {type(got).__name__}, which is not an array of numbers"
    if arr.shape != expected.shape:
        what = "a number" if arr.ndim == 0 else f"an array of shape {arr.shape}"
        wanted = "a number" if expected.ndim == 0 else f"an array of shape {expected.shape}"
        return f"the answer is {what}; expected {wanted}"
    return None


def _compare_array(got: Any, expected: np.ndarray, rtol: float, atol: float) -> str | None:
    arr = _as_float_array(got) if got is not None else None
    problem = _form_problem(got, arr, expected)
    if problem is not None:
        return problem
    missing = np.isnan(arr) & ~np.isnan(expected)
    if missing.any():
        return f"the answer holds NaN at {_first_index(missing)}, where a number was expected"
    close = np.isclose(arr, expected, rtol=rtol, atol=atol, equal_nan=True)
    if close.all():
        return None
    if expected.ndim == 0:
        return "the value is not the expected one"
    where = _first_index(~close)
    return (
        f"{int((~close).sum())} of {close.size} entries differ, first at {where}: "
        f"expected {expected[where]:.6g}, got {arr[where]:.6g}"
    )


def _first_index(mask: np.ndarray) -> tuple[int, ...] | str:
    if mask.ndim == 0:
        return "()"
    return tuple(int(i) for i in np.argwhere(mask)[0])


def _length(got: Any) -> int | None:
    """How many values a sequence answer holds; None for a number or another object."""
    if isinstance(got, tuple | list) or (isinstance(got, np.ndarray) and got.ndim >= 1):
        return len(got)
    return None


def compare_values(got: Any, expected: Any, rtol: float = 1e-6, atol: float = 1e-9) -> str | None:
    """What is wrong with ``got`` against ``expected``, or None when they agree.

    ``expected`` is a number, a string, an array, or a tuple of them (compared entry by entry:
    an answer ``(low, high)`` must be a pair). Never raises: a wrong type or shape is described.
    """
    if isinstance(expected, tuple):
        size = _length(got)
        if size != len(expected):
            return (
                f"expected {len(expected)} values (a tuple), got {type(got).__name__} with "
                f"{'no' if size is None else size} values"
            )
        for i, (g, e) in enumerate(zip(got, expected, strict=True)):
            problem = compare_values(g, e, rtol, atol)
            if problem is not None:
                return f"value {i} of the answer: {problem}"
        return None
    if isinstance(expected, str):
        if not isinstance(got, str):
            return f"came back as {type(got).__name__}; expected a string"
        return None if got == expected else "the answer is not the expected one"
    return _compare_array(got, np.asarray(expected, dtype=float), rtol, atol)


def _call(fn: Callable, case: Case) -> tuple[str, Any]:
    """``("ok", answer)``, ``("stub", None)`` or ``("raised", message)``."""
    args, kwargs = copy.deepcopy(case.args), copy.deepcopy(case.kwargs)
    try:
        with np.errstate(all="ignore"):
            return "ok", fn(*args, **kwargs)
    except NotImplementedError:
        return "stub", None
    except Exception as exc:  # the student's code may raise anything: explain it, never raise
        frames = traceback.extract_tb(exc.__traceback__)
        line = f" (line {frames[-1].lineno}: {frames[-1].line})" if len(frames) > 1 else ""
        return "raised", f"{type(exc).__name__}: {exc}{line}"


def _matching_mistake(case: Case, got: Any, mistakes: Sequence[Mistake], rtol, atol) -> str:
    for mistake in mistakes:
        status, wrong = _call(mistake.fn, case)
        if status == "ok" and compare_values(got, wrong, rtol, atol) is None:
            return mistake.message
    return ""


def _inputs(case: Case, arg_names: Sequence[str]) -> str:
    names = list(arg_names) + [f"arg{i}" for i in range(len(arg_names), len(case.args))]
    parts = [f"{n} = {_short(v, 90)}" for n, v in zip(names, case.args, strict=False)]
    parts += [f"{k} = {_short(v, 90)}" for k, v in case.kwargs.items()]
    return ", ".join(parts)


def _report_failure(title, case, got, problem, hint, n_failed, n_cases, arg_names) -> None:
    print(f"✗ {title}: case {case.name!r} fails ({n_failed} of {n_cases} cases fail)")
    print(f"  input:    {_inputs(case, arg_names)}")
    if got is not _RAISED:
        print(f"  expected: {_short(case.expected)}")
        print(f"  got:      {_short(got)}")
    print(f"  problem:  {problem}")
    if hint:
        print(f"  hint:     {hint}")


def run_check(
    title: str,
    fn: Any,
    cases: Sequence[Case],
    *,
    hint: str,
    arg_names: Sequence[str] = (),
    mistakes: Sequence[Mistake] = (),
    rtol: float = 1e-6,
    atol: float = 1e-9,
) -> bool:
    """Run ``fn`` on every case; print what passed or what failed and why; never raise.

    Parameters
    ----------
    title : str
        The check's name as the student calls it (``"check_median_ci"``).
    fn : callable
        The student's answer.
    cases : sequence of Case
        The hidden cases; ``expected`` comes from the package's implementation.
    hint : str
        The general hint, tied to the thesis's equation, said when a case without a hint of its
        own fails and no mistake matches.
    arg_names : sequence of str
        Names of the positional arguments, to print a failing case's input.
    mistakes : sequence of Mistake
        Typical wrong answers; when the answer equals one's, its message is the hint.
    rtol, atol : float
        Tolerances of the comparison (:func:`compare_values`).

    Returns
    -------
    bool
        True when every case passes.
    """
    if not callable(fn):
        print(f"✗ {title}: expected a function, got {type(fn).__name__} ({_short(fn, 60)}).")
        print(f"  Pass the function itself, without calling it: {title}(my_function).")
        _RESULTS[title] = FAILED
        return False
    failures = []
    for case in cases:
        status, got = _call(fn, case)
        if status == "stub":
            name = getattr(fn, "__name__", "the function")
            print(
                f"… {title}: not answered yet — {name} still raises NotImplementedError. "
                "Write its body, run its cell, then run this cell again."
            )
            _RESULTS[title] = NOT_ANSWERED
            return False
        if status == "raised":
            failures.append((case, _RAISED, f"your function raised {got}"))
            continue
        try:
            problem = compare_values(got, case.expected, rtol, atol)
        except Exception as exc:  # an answer of a type nobody foresaw: say so, never raise
            problem = f"the answer ({type(got).__name__}) cannot be compared: {exc}"
        if problem is not None:
            failures.append((case, got, problem))
    if not failures:
        print(f"✓ {title}: all {len(cases)} cases pass.")
        _RESULTS[title] = PASSED
        return True
    case, got, problem = failures[0]
    matched = _matching_mistake(case, got, mistakes, rtol, atol) if got is not _RAISED else ""
    text = matched or case.hint or hint
    _report_failure(title, case, got, problem, text, len(failures), len(cases), arg_names)
    _RESULTS[title] = FAILED
    return False


def results() -> dict[str, str]:
    """Each check run in this session and its last outcome: passed, failed or not answered."""
    return dict(_RESULTS)


def save_results(name: str = "exercise_results"):
    """Save :func:`results` under ``reports/<notebook>/<name>.json``; returns the path.

    Also prints a one-line summary (how many exercises passed, failed, are not answered yet).
    """
    from .. import reports  # local: reports loads pandas, which a check alone does not need

    outcome = results()
    counts = {s: sum(v == s for v in outcome.values()) for s in (PASSED, FAILED, NOT_ANSWERED)}
    print(", ".join(f"{n} {s}" for s, n in counts.items()) + f" (of {len(outcome)} checks)")
    return reports.save_metrics(name, {"checks": outcome, **counts})
