"""How a check runs a student's function: it explains, and never raises on a wrong answer."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hri_workbench.exercises import checking
from hri_workbench.exercises.checking import Case, Mistake, compare_values, run_check

CASES = [
    Case("two numbers", (np.array([1.0, 2.0]),), np.array([2.0, 4.0])),
    Case("three numbers", (np.array([0.0, 1.0, 3.0]),), np.array([0.0, 2.0, 6.0]), hint="×2"),
]


def check(fn):
    return run_check(
        "check_double",
        fn,
        CASES,
        hint="multiply by 2",
        arg_names=("x",),
        mistakes=[Mistake("you added 2 instead", lambda x: x + 2)],
    )


def test_a_right_answer_passes_in_one_line(shown):
    ok, out = shown(check, lambda x: 2 * x)
    assert ok is True
    assert out == "✓ check_double: all 2 cases pass.\n"
    assert checking.results()["check_double"] == "passed"


def test_a_stub_is_not_answered_yet_and_does_not_raise(shown):
    def double(x):
        raise NotImplementedError

    ok, out = shown(check, double)
    assert ok is False
    assert "not answered yet" in out and "double" in out
    assert checking.results()["check_double"] == "not answered"


def test_a_wrong_answer_names_the_case_expected_got_and_hint(shown):
    ok, out = shown(check, lambda x: 3 * x)
    assert ok is False
    assert "case 'two numbers' fails (2 of 2 cases fail)" in out
    assert "expected: array(shape=(2,), [2., 4.])" in out
    assert "got:      array(shape=(2,), [3., 6.])" in out
    assert "hint:     multiply by 2" in out
    assert checking.results()["check_double"] == "failed"


def test_a_known_mistake_gets_its_own_message(shown):
    ok, out = shown(check, lambda x: x + 2)
    assert not ok and "hint:     you added 2 instead" in out


def test_a_case_hint_replaces_the_general_one(shown):
    ok, out = shown(check, lambda x: 2 * x if len(x) == 2 else x)
    assert not ok and "case 'three numbers'" in out and "hint:     ×2" in out


@pytest.mark.parametrize(
    ("fn", "says"),
    [
        (lambda x: "twice", "came back as str, which is not an array of numbers"),
        (lambda x: 2 * x[:1], "the answer is an array of shape (1,); expected an array of shape"),
        (lambda x: float(x.sum()), "the answer is a number; expected an array of shape (2,)"),
        (lambda x: np.full(x.shape, np.nan), "the answer holds NaN at (0,)"),
        (lambda x: None, "came back as None: does the function end with a `return`?"),
        (lambda x: 1 / 0, "your function raised ZeroDivisionError: division by zero"),
        (lambda x: x.no_such_thing, "your function raised AttributeError"),
    ],
)
def test_wrong_types_shapes_and_exceptions_are_explained_not_raised(shown, fn, says):
    ok, out = shown(check, fn)
    assert ok is False and says in out


def test_something_that_is_not_a_function_is_explained(shown):
    ok, out = shown(check, np.array([2.0, 4.0]))
    assert ok is False and "expected a function, got ndarray" in out


def test_the_students_input_is_not_changed_for_the_next_case(shown):
    def sorts_in_place(x):
        x.sort()
        x[:] = x * 2
        return x

    assert shown(check, sorts_in_place)[0] is True
    assert CASES[0].args[0].tolist() == [1.0, 2.0]


def test_compare_values_on_tuples_and_strings():
    assert compare_values((1.0, 2.0), (1.0, 2.0)) is None
    assert "expected 2 values" in compare_values(1.0, (1.0, 2.0))
    assert compare_values((1.0, 3.0), (1.0, 2.0)).startswith("value 1 of the answer")
    assert compare_values("**", "**") is None
    assert "expected a string" in compare_values(2, "**")
    assert compare_values(np.float32(0.1), 0.1, rtol=1e-6) is None


def test_save_results_writes_each_checks_outcome(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("HRI_REPORTS_DIR", str(tmp_path))
    monkeypatch.setattr(checking, "_RESULTS", {"check_a": "passed", "check_b": "not answered"})
    from hri_workbench import reports

    reports.set_notebook("ex")
    path = checking.save_results()
    saved = json.loads(path.read_text())["metrics"]
    assert saved["checks"] == {"check_a": "passed", "check_b": "not answered"}
    assert (saved["passed"], saved["failed"], saved["not answered"]) == (1, 0, 1)
    assert "1 passed, 0 failed, 1 not answered (of 2 checks)" in capsys.readouterr().out


class _Awkward:
    def __repr__(self):
        raise RuntimeError("no repr")

    def __array__(self, dtype=None, copy=None):
        raise RuntimeError("no array")


@pytest.mark.parametrize(
    ("answer", "says"),
    [
        (_Awkward(), "came back as _Awkward, which is not an array of numbers"),
        ({"a": 1}, "came back as dict, which is not an array of numbers"),
        ([[1.0], [2.0, 3.0]], "came back as list, which is not an array of numbers"),
    ],
)
def test_answers_of_unforeseen_types_are_explained(shown, answer, says):
    ok, out = shown(check, lambda x: answer)
    assert ok is False and says in out


def test_a_torch_tensor_is_an_array_of_numbers(shown):
    torch = pytest.importorskip("torch")
    assert shown(check, lambda x: 2 * torch.as_tensor(x))[0] is True


def pair_check(fn):
    return run_check("check_pair", fn, [Case("a pair", (1.0,), (1.0, 2.0))], hint="h")


@pytest.mark.parametrize(
    ("answer", "says"),
    [
        (np.float64(1.0), "expected 2 values (a tuple), got float64 with no values"),
        (np.array(1.0), "expected 2 values (a tuple), got ndarray with no values"),
        ([1.0, 2.0, 3.0], "expected 2 values (a tuple), got list with 3 values"),
        (np.array([1.0, 2.0]), None),
    ],
)
def test_pairs_of_every_kind_are_compared_or_explained(shown, answer, says):
    ok, out = shown(pair_check, lambda x: answer)
    assert ok is (says is None) and (says is None or says in out)


def test_a_string_answer_against_an_array_is_explained(shown):
    marks = [Case("p = 0.2", (0.2,), "")]
    ok, out = shown(
        lambda fn: run_check("check_marks", fn, marks, hint="h"), lambda p: np.array(["*"])
    )
    assert ok is False and "came back as ndarray; expected a string" in out


def test_a_wrong_signature_is_explained(shown):
    ok, out = shown(check, lambda: 1)
    assert ok is False and "your function raised TypeError" in out and "positional argument" in out
