"""Shared fixtures of the exercise tests: run a check and capture what the student would see."""

from __future__ import annotations

import pytest


@pytest.fixture
def shown(capsys):
    """``shown(check, fn) -> (result, printed text)``."""

    def run(check, fn):
        result = check(fn)
        return result, capsys.readouterr().out

    return run
