"""Progress bars that end well (hri_workbench.progress)."""

from __future__ import annotations

from hri_workbench.progress import finish, progress_bar


def test_a_loop_that_stops_early_ends_with_a_full_bar():
    bar = progress_bar(total=10, desc="epochs")
    for _ in range(4):  # early stopping after 4 of 10
        bar.update(1)
    finish(bar)
    assert bar.total == bar.n == 4
    assert bar.leave  # stays in the notebook instead of leaving a dead widget behind


def test_a_complete_bar_is_left_as_it_is():
    bar = progress_bar(range(3), desc="runs")
    for _ in bar:
        pass
    finish(bar)
    assert bar.total == bar.n == 3


def test_a_disabled_bar_is_untouched():
    bar = progress_bar(total=5, disable=True)
    finish(bar)
    assert bar.total == 5
