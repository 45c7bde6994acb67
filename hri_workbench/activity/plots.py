"""Figures of notebook 02 (thesis chapter 2): Fig. 2.2, 2.3, 2.5 and 2.6.

Plain matplotlib. The ``plot_*`` and :func:`draw_frame` functions draw what they are given into
the axes they are given (or a new figure) and return them; the ``figure_*`` functions lay out a
thesis figure from a run of :func:`~.experiments.run_table_2_1` and return the figure, so the
notebook can save it.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Arc, Circle, Rectangle
from sklearn.metrics import ConfusionMatrixDisplay

from .experiments import busiest_test_frames
from .labels import ACTIVITIES
from .pairwise import interaction_descriptor

__all__ = [
    "ACTIVITY_COLOURS",
    "draw_frame",
    "figure_2_3",
    "figure_2_5",
    "figure_2_6",
    "plot_confusion",
    "plot_pair_geometry",
    "plot_words",
    "show_test_frame",
]

#: One colour per activity name (A's and B's activities together), as in Fig. 2.5's boxes.
ACTIVITY_COLOURS = {
    "crossing": "tab:blue",
    "waiting": "tab:orange",
    "queueing": "tab:green",
    "walking": "tab:red",
    "talking": "tab:purple",
    "gathering": "tab:brown",
    "dismissal": "tab:pink",
    "walking together": "tab:olive",
    "chasing": "tab:cyan",
}


def _axes(ax, figsize, projection=None):
    if ax is not None:
        return ax
    fig = plt.figure(figsize=figsize)
    return fig.add_subplot(projection=projection)


def plot_pair_geometry(P_i=(0.0, 0.0), P_j=(2.0, 0.6), heading_i=0.9, heading_j=2.6, ax=None):
    r"""Fig. 2.2 (right): the interaction descriptor's geometry seen from above.

    Two persons at ground positions ``P_i``, ``P_j`` (metres) with headings (radians, world
    frame); draws the line :math:`P_iP_j`, the distance :math:`d_{ij}` and the angles
    :math:`\theta_i, \theta_j` as :func:`~.pairwise.interaction_descriptor` measures them
    (from the direction towards the other person to the person's heading, counter-clockwise).
    """
    ax = _axes(ax, (5, 4))
    P_i, P_j = np.asarray(P_i, float), np.asarray(P_j, float)
    d, theta_i, theta_j, _, _ = interaction_descriptor(P_i, P_j, heading_i, heading_j, 0, 0)
    ax.plot(*np.stack([P_i, P_j]).T, "k--", lw=1)
    for P, h, other, theta, name in (
        (P_i, heading_i, P_j, theta_i, "i"),
        (P_j, heading_j, P_i, theta_j, "j"),
    ):
        ax.add_patch(_person_patch(P))
        ax.annotate(
            "",
            xy=P + 0.8 * np.array([np.cos(h), np.sin(h)]),
            xytext=P,
            arrowprops={"arrowstyle": "->", "lw": 2, "color": "tab:red"},
        )
        line = np.degrees(np.arctan2(*(other - P)[::-1]))
        lo, hi = sorted((line, line + np.degrees(theta)))
        ax.add_patch(Arc(P, 0.9, 0.9, theta1=lo, theta2=hi, color="tab:blue", lw=1.5))
        mid = np.radians(line + np.degrees(theta) / 2)
        ax.text(
            *(P + 0.62 * np.array([np.cos(mid), np.sin(mid)])),
            f"θ_{name} = {np.degrees(theta):.0f}°",
            color="tab:blue",
            ha="center",
            va="center",
        )
        ax.text(P[0], P[1] - 0.45, f"P_{name}", ha="center")
    mid = (P_i + P_j) / 2
    ax.text(mid[0], mid[1] - 0.25, f"d_ij = {d:.2f} m", ha="center")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    span = np.stack([P_i, P_j])
    ax.set_xlim(span[:, 0].min() - 1.2, span[:, 0].max() + 1.2)
    ax.set_ylim(span[:, 1].min() - 1.2, span[:, 1].max() + 1.2)
    return ax


def _person_patch(P):
    return Circle(P, 0.22, facecolor="0.85", edgecolor="k")


def plot_words(descriptors, words, activity: int, ax=None, names=None, max_points=2000, seed=0):
    r"""Fig. 2.3: the pose-activity words of the pairs where both persons do ``activity``.

    Parameters
    ----------
    descriptors : array (N, 5)
        Interaction descriptors :math:`(d_{ij}, \theta_i, \theta_j, a_i, a_j)` of the
        clustered training pairs (``GroupActivityModel.word_descriptors_``).
    words : array (N,)
        Their words (``GroupActivityModel.words_.labels_``).
    activity : int
        Activity label index; the pairs with :math:`a_i = a_j =` ``activity`` are drawn in
        :math:`(\theta_i, \theta_j, d_{ij})`, one colour per word.
    names : sequence of str, optional
        Activity names for the title.
    """
    ax = _axes(ax, (5, 4), projection="3d")
    desc = np.asarray(descriptors, float)
    words = np.asarray(words)
    sel = np.flatnonzero((desc[:, 3] == activity) & (desc[:, 4] == activity))
    if len(sel) > max_points:
        sel = np.sort(np.random.default_rng(seed).choice(sel, max_points, replace=False))
    cmap = plt.get_cmap("tab10")
    present = np.unique(words[sel])
    for k, w in enumerate(present):
        pts = desc[sel[words[sel] == w]]
        ax.scatter(
            np.degrees(pts[:, 1]),
            np.degrees(pts[:, 2]),
            pts[:, 0],
            s=8,
            color=cmap(k % 10),
            label=f"word {w}",
        )
    ax.set_xlabel("θ_i (°)")
    ax.set_ylabel("θ_j (°)")
    ax.set_zlabel("d_ij (m)")
    name = names[activity] if names is not None else str(activity)
    ax.set_title(f"{name}: {len(sel)} pairs, {len(present)} words")
    return ax


def draw_frame(image, boxes, labels, names, truth=None, ax=None, title=None):
    """Fig. 2.5: a frame with each person's box coloured by its (predicted) activity.

    Parameters
    ----------
    image : array (H, W, 3)
    boxes : array (I, 4)
        ``x0, y0, x1, y1`` in pixels.
    labels : array (I,)
        Activity indices to colour by.
    names : sequence of str
        Activity names of the data set (``labels`` index them).
    truth : array (I,), optional
        True labels: a wrong prediction gets a dashed box and the true name after a slash.
    """
    ax = _axes(ax, (6, 4.5))
    ax.imshow(image)
    boxes = np.asarray(boxes, float)
    for k, (box, lab) in enumerate(zip(boxes, np.asarray(labels), strict=True)):
        name = names[int(lab)]
        colour = ACTIVITY_COLOURS.get(name, "white")
        wrong = truth is not None and int(truth[k]) != int(lab)
        ax.add_patch(
            Rectangle(
                box[:2],
                box[2] - box[0],
                box[3] - box[1],
                fill=False,
                edgecolor=colour,
                lw=2,
                ls="--" if wrong else "-",
            )
        )
        text = name + (f" / {names[int(truth[k])]}" if wrong else "")
        ax.text(box[0], box[1] - 2, text, color=colour, fontsize=7, va="bottom")
    ax.set_axis_off()
    if title:
        ax.set_title(title, fontsize=9)
    return ax


def plot_confusion(truth, predicted, names, ax=None, title=None):
    """Fig. 2.6: row-normalised confusion matrix (% of each true activity).

    Drawn by scikit-learn's :class:`~sklearn.metrics.ConfusionMatrixDisplay`.
    """
    ax = _axes(ax, (4.5, 4))
    labels = np.arange(len(names))
    ConfusionMatrixDisplay.from_predictions(
        np.asarray(truth),
        np.asarray(predicted),
        labels=labels,
        display_labels=list(names),
        normalize="true",
        values_format=".0%",
        colorbar=False,
        cmap="Blues",
        ax=ax,
        xticks_rotation=45,
    )
    if title:
        ax.set_title(title, fontsize=9)
    return ax


def _test_image(run, dataset: str, scene: dict):
    return run.data[dataset]["images"][(scene["sequence"], int(scene["frame"]))]


def figure_2_5(run, dataset: str = "A", n_frames: int = 3, variants=("single", "full")):
    """Fig. 2.5: the most crowded test frames, boxes coloured by the truth and by each variant.

    One row per frame (:func:`~.experiments.busiest_test_frames`, at most one per video), one
    column for the truth and one per variant (dashed: wrong, with the true activity after the
    slash).
    """
    names = ACTIVITIES[dataset]
    test = run.data[dataset]["test"]
    crowded = busiest_test_frames(run, dataset, n_frames)
    columns = 1 + len(variants)
    fig, axes = plt.subplots(
        len(crowded), columns, figsize=(4 * columns, 3.2 * len(crowded)), squeeze=False
    )
    for row, k in zip(axes, crowded, strict=True):
        scene = test[k]
        image = _test_image(run, dataset, scene)
        title = f"{scene['sequence']} frame {scene['frame']}"
        draw_frame(image, scene["boxes"], scene["activity"], names, ax=row[0],
                   title=f"{title}: truth")  # fmt: skip
        for ax, variant in zip(row[1:], variants, strict=True):
            labels = run.predictions[dataset][variant][k]
            draw_frame(image, scene["boxes"], labels, names, truth=scene["activity"], ax=ax,
                       title=f"{title}: {variant}")  # fmt: skip
    return fig


def figure_2_3(run, dataset: str = "A'", activities=("talking", "queueing"), variant="full"):
    """Fig. 2.3: the pose-activity words of the training pairs of ``activities``, side by side.

    The words and descriptors are those of the ``variant`` model fitted on ``dataset``.
    """
    model = run.models[dataset][variant]
    names = ACTIVITIES[dataset]
    fig = plt.figure(figsize=(5.5 * len(activities), 4.5))
    for k, activity in enumerate(activities):
        ax = fig.add_subplot(1, len(activities), k + 1, projection="3d")
        plot_words(model.word_descriptors_, model.words_.labels_, names.index(activity), ax=ax,
                   names=names)  # fmt: skip
    return fig


def figure_2_6(run, variant: str = "full"):
    """Fig. 2.6: the confusion matrix of ``variant`` on the test persons of each data set."""
    fig, axes = plt.subplots(1, len(run.data), figsize=(5 * len(run.data), 4.6), squeeze=False)
    for ax, dataset in zip(axes[0], run.data, strict=True):
        truth = np.concatenate([s["activity"] for s in run.data[dataset]["test"]])
        predicted = np.concatenate(run.predictions[dataset][variant])
        plot_confusion(truth, predicted, ACTIVITIES[dataset], ax=ax,
                       title=f"dataset {dataset}, {variant} model")  # fmt: skip
    fig.tight_layout()
    return fig


def show_test_frame(run, dataset: str = "A", variant: str = "full", index: int = 0):
    """One test frame of ``dataset`` with the labels of ``variant`` (dashed where wrong).

    ``index`` is clipped to the test frames. Returns the axes, or None (saying why) when Table
    2.1 has no such cell.
    """
    if variant not in run.predictions[dataset]:
        print(f"Table 2.1 has no {variant} cell for {dataset}: {list(run.predictions[dataset])}")
        return None
    scenes = run.data[dataset]["test"]
    index = min(index, len(scenes) - 1)
    scene = scenes[index]
    _, ax = plt.subplots(figsize=(7, 5))
    return draw_frame(
        _test_image(run, dataset, scene),
        scene["boxes"],
        run.predictions[dataset][variant][index],
        ACTIVITIES[dataset],
        truth=scene["activity"],
        ax=ax,
        title=f"{dataset}, {variant}: {scene['sequence']} frame {scene['frame']}",
    )
