"""The figures of chapter 6: Figs. 6.1–6.2 (loss curves), 6.3 (pre-processed examples), 6.4."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ..data.bodies import show_body
from ..data.faces import show_head
from .preprocessing import LABELS
from .problems import PREPROCESSING, PROBLEMS, load_problem

__all__ = ["figure_6_3", "figure_6_4", "loss_figure"]

_PROBLEM_NAMES = {"biwi": "Biwi", "fld": "FLD", "parse": "Parse"}
_COLOURS = {"VGG-16": "tab:green", "ResNet-50": "tab:red"}


def loss_figure(curves: pd.DataFrame, factor: str, title: str):
    """Figs. 6.1 / 6.2: the training loss per epoch, one panel per network and problem.

    Parameters
    ----------
    curves : DataFrame
        :func:`hri_workbench.analysis.tables.loss_curves`; the curve of each value of
        ``factor`` is the mean over its seeds.
    factor : {"optimizer", "batch_size"}
    title : str

    Returns
    -------
    matplotlib.figure.Figure
    """
    networks = list(dict.fromkeys(curves["network"])) or ["VGG-16"]
    problems = [p for p in PROBLEMS if p in set(curves["problem"])] or ["biwi"]
    fig, axes = plt.subplots(
        len(networks), len(problems), figsize=(3.3 * len(problems), 2.6 * len(networks)),
        squeeze=False,
    )  # fmt: skip
    for i, network in enumerate(networks):
        for j, problem in enumerate(problems):
            ax = axes[i, j]
            mine = curves[(curves["network"] == network) & (curves["problem"] == problem)]
            for value, group in mine.groupby(factor, sort=True):
                mean = group.groupby("epoch")["train_loss"].mean()
                ax.plot(mean.index, mean.to_numpy(), marker=".", label=str(value))
            ax.set_title(f"{network}, {_PROBLEM_NAMES[problem]}", fontsize=9)
            ax.set_xlabel("epoch")
            ax.set_ylabel("training loss (standardised MSE)", fontsize=7)
            if len(mine):
                ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def figure_6_3(image_size: int | None = None, sizes=None, *, datasets=None):
    """Fig. 6.3: one test image of each problem under every pre-processing of §6.6, labelled.

    Uses the figures of :mod:`hri_workbench.data.faces` and :mod:`hri_workbench.data.bodies`
    (``show_head``, ``show_body``) on the pre-processed inputs. ``datasets``: the problems shown
    on their registered real set (``{"fld": "lfw_net"}``, as :func:`~.problems.load_problem`'s
    ``dataset``), named in the titles.
    """
    datasets = datasets or {}
    n_cols = max(len(v) for v in PREPROCESSING.values())
    fig, axes = plt.subplots(3, n_cols, figsize=(1.6 * n_cols, 5.2), squeeze=False)
    for i, problem in enumerate(PROBLEMS):
        for j in range(n_cols):
            ax = axes[i, j]
            if j >= len(PREPROCESSING[problem]):
                ax.set_axis_off()
                continue
            variant = PREPROCESSING[problem][j]
            dataset = datasets.get(problem)
            data = load_problem(
                problem, variant, sizes=sizes, image_size=image_size, dataset=dataset
            )
            image, target = data.test.images[0], data.test.targets[0]
            name = f"{_PROBLEM_NAMES[problem]}{f' ({dataset})' if dataset else ''}"
            title = f"{name} {LABELS.get(variant, variant)}"
            if problem == "biwi":
                show_head(ax, image, pose=target, title=title)
            elif problem == "fld":
                show_head(ax, image, landmarks=target.reshape(-1, 2), title=title)
            else:
                show_body(ax, image, joints=target.reshape(-1, 2), title=title)
    fig.tight_layout()
    return fig


def figure_6_4(data: pd.DataFrame):
    """Fig. 6.4: best minus worst median run per factor, per problem (a panel each) and network.

    Parameters
    ----------
    data : DataFrame
        :func:`hri_workbench.analysis.tables.figure_6_4_data`.
    """
    problems = [p for p in PROBLEMS if p in set(data.get("problem", []))] or ["biwi"]
    units = {"biwi": "MAE (°)", "fld": "failure rate (%)", "parse": "strict PCP (%)"}
    fig, axes = plt.subplots(1, len(problems), figsize=(3.6 * len(problems), 3), squeeze=False)
    for ax, problem in zip(axes[0], problems, strict=True):
        mine = data[data["problem"] == problem] if len(data) else data
        factors = list(dict.fromkeys(mine["factor"])) if len(mine) else []
        x = np.arange(len(factors))
        for k, network in enumerate(("VGG-16", "ResNet-50")):
            values = [
                mine[(mine["factor"] == f) & (mine["network"] == network)]["improvement"].sum()
                for f in factors
            ]
            ax.bar(x + (k - 0.5) * 0.38, values, 0.38, color=_COLOURS[network], label=network)
        ax.set_xticks(x, factors)
        ax.set_title(_PROBLEM_NAMES[problem], fontsize=9)
        ax.set_ylabel(f"best − worst median, {units[problem]}", fontsize=7)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig
