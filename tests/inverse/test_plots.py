"""Chapter 4's figures (hri_workbench.inverse.plots)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

from hri_workbench.inverse import plots, thesis, toy


def test_em_state_shows_one_line_per_map():
    x, y = toy.toy_data(50)
    ax = plots.plot_em_state(x, y, toy.em_trace(x, y, n_iterations=2)[1])
    assert len(ax.lines) == 2 and "iteration 1" in ax.get_title()
    assert toy.plot_em_state is plots.plot_em_state  # still importable from the toy


def test_table_4_2_by_k_draws_a_curve_per_data_set_on_each_side():
    mean = thesis.THESIS_TABLE_4_2["mean"]
    fig = plots.plot_table_4_2_by_k(mean + 1.0, mean)
    this_run, printed = fig.axes
    assert len(this_run.lines) == len(printed.lines) == 3
    assert (this_run.get_title(), printed.get_title()) == ("this run", "thesis")
    assert list(printed.lines[0].get_xdata()) == [1, 2, 5, 10]
