"""The shared argument checks (hri_workbench.validation)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hri_workbench.validation import check_choice, check_int, check_real, is_real


@pytest.mark.parametrize("value", [0, 1.5, -3, np.float32(2.0), np.int64(4), math.inf])
def test_real_numbers_are_real(value):
    assert is_real(value)


@pytest.mark.parametrize("value", [True, np.bool_(False), "1", None, 1j, [1.0]])
def test_booleans_strings_and_containers_are_not(value):
    assert not is_real(value)


def test_check_real_returns_a_float_inside_the_interval():
    out = check_real(np.float32(0.5), "rate", low=0, high=1)
    assert out == 0.5 and type(out) is float
    assert check_real(0, "rate", low=0, high=1) == 0.0  # closed by default


@pytest.mark.parametrize(
    ("value", "kw", "interval"),
    [
        (0.0, {"low": 0, "low_open": True}, r"\(0, inf\)"),
        (1.0, {"low": 0, "high": 1, "high_open": True}, r"\[0, 1\)"),
        (-0.1, {"low": 0, "high": 1}, r"\[0, 1\]"),
        (math.nan, {}, r"\(-inf, inf\)"),
        (True, {"low": 0}, r"\[0, inf\)"),
        ("0.1", {"low": 0}, r"\[0, inf\)"),
    ],
)
def test_check_real_names_the_argument_the_interval_and_the_value(value, kw, interval):
    with pytest.raises(ValueError, match=rf"^lr must be a real number in {interval}, got "):
        check_real(value, "lr", **kw)


def test_check_real_rejects_infinity_unless_asked():
    with pytest.raises(ValueError, match="lr must be a finite real number"):
        check_real(math.inf, "lr", low=0)
    assert check_real(math.inf, "lr", low=0, finite=False) == math.inf
    with pytest.raises(ValueError, match=r"in \[0, inf\)"):
        check_real(math.inf, "lr", low=0, high=math.inf, high_open=True, finite=False)


def test_check_int():
    assert check_int(np.int32(3), "n_envs", low=1) == 3
    for bad in (0, 2.0, True, "3"):
        with pytest.raises(ValueError, match=r"^n_envs must be an integer in \[1, 8\], got "):
            check_int(bad, "n_envs", low=1, high=8)


def test_check_choice():
    assert check_choice("face", "reward", ("face", "speaker")) == "face"
    with pytest.raises(ValueError, match=r"reward must be one of 'face', 'speaker'; got 'body'"):
        check_choice("body", "reward", ("face", "speaker"))
    with pytest.raises(ValueError, match="got \\[1\\]"):
        check_choice([1], "kind", {"a", "b"})
