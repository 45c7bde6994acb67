"""Figures of notebook 02 (hri_workbench.activity.plots): they draw what they are given."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.patches import Rectangle

from hri_workbench.activity import plots
from hri_workbench.activity.labels import ACTIVITIES


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def test_pair_geometry_labels_the_descriptor_it_computes():
    ax = plots.plot_pair_geometry((0.0, 0.0), (2.0, 0.0), np.pi / 2, np.pi)
    texts = [t.get_text() for t in ax.texts]
    # i heads 90° left of the line to j; j faces i: θ_j = 0
    assert "θ_i = 90°" in texts and "θ_j = 0°" in texts and "d_ij = 2.00 m" in texts


def test_draw_frame_draws_one_box_per_person_and_marks_the_wrong_ones():
    image = np.zeros((60, 80, 3), np.uint8)
    boxes = np.array([[5, 5, 20, 40], [30, 10, 45, 50], [50, 5, 70, 55]], float)
    names = ACTIVITIES["A"]
    ax = plots.draw_frame(image, boxes, [0, 4, 4], names, truth=np.array([0, 4, 1]))
    rects = [p for p in ax.patches if isinstance(p, Rectangle)]
    assert len(rects) == 3
    assert [r.get_linestyle() for r in rects] == ["-", "-", "--"]
    assert rects[1].get_edgecolor() == matplotlib.colors.to_rgba(plots.ACTIVITY_COLOURS["talking"])
    assert "talking / waiting" in [t.get_text() for t in ax.texts]


def test_confusion_rows_are_normalised_per_true_activity():
    names = ACTIVITIES["A"]
    truth = np.array([0, 0, 0, 0, 1, 1])
    pred = np.array([0, 0, 0, 2, 1, 3])
    ax = plots.plot_confusion(truth, pred, names)
    shown = ax.images[0].get_array()
    np.testing.assert_allclose(shown[0, [0, 2]], [0.75, 0.25])
    np.testing.assert_allclose(shown[1, [1, 3]], [0.5, 0.5])
    assert shown.shape == (5, 5)


def test_words_plot_shows_only_the_pairs_of_the_activity():
    rng = np.random.default_rng(0)
    desc = np.column_stack(
        [rng.uniform(0.5, 3, 50), rng.uniform(-3, 3, 50), rng.uniform(-3, 3, 50)]
        + [np.repeat([4, 2], 25)] * 2
    )
    words = np.tile([0, 1, 2, 3, 4], 10)
    fig = plt.figure()
    ax = plots.plot_words(
        desc, words, 4, ax=fig.add_subplot(projection="3d"), names=ACTIVITIES["A"]
    )
    assert sum(len(c.get_offsets()) for c in ax.collections) == 25
    assert ax.get_title() == "talking: 25 pairs, 5 words"


def _boxes(ax):
    return [p for p in ax.patches if isinstance(p, Rectangle)]


def test_figure_2_5_shows_the_truth_and_each_variant_on_the_busiest_frames(fake_run):
    fig = plots.figure_2_5(fake_run, "A", n_frames=2, variants=("single", "full"))
    axes = np.array(fig.axes).reshape(2, 3)
    assert [ax.get_title() for ax in axes[:, 0]] == ["A000 frame 20: truth", "A001 frame 20: truth"]
    assert axes[1, 2].get_title() == "A001 frame 20: full"
    # the truth and the single model (which predicts the truth here) draw no dashed box; the
    # full model (activity 1 for everyone) is wrong on A001's queue
    assert {r.get_linestyle() for ax in axes[:, :2].ravel() for r in _boxes(ax)} == {"-"}
    assert [r.get_linestyle() for r in _boxes(axes[1, 2])] == ["--"] * 3


def test_figure_2_3_draws_one_3d_panel_per_activity(fake_run):
    fig = plots.figure_2_3(fake_run, "A", activities=("talking", "queueing"))
    assert [ax.get_title() for ax in fig.axes] == [
        "talking: 2 pairs, 2 words",
        "queueing: 0 pairs, 0 words",
    ]


def test_figure_2_6_has_one_confusion_matrix_per_dataset(fake_run):
    fig = plots.figure_2_6(fake_run)
    assert [ax.get_title() for ax in fig.axes] == ["dataset A, full model", "dataset B, full model"]
    shown = fig.axes[0].images[0].get_array()
    np.testing.assert_allclose(shown[:, 1], [1.0, 1.0, 1.0, 1.0, 1.0])  # always "waiting"


def test_show_test_frame_says_when_table_2_1_has_no_such_cell(fake_run, capsys):
    assert plots.show_test_frame(fake_run, "B", "single") is None
    assert "no single cell for B" in capsys.readouterr().out
    ax = plots.show_test_frame(fake_run, "A", "full", index=99)  # clipped to the last frame
    assert ax.get_title() == "A, full: A001 frame 20"
