"""Figures of rendered bodies: images with their 14-joint skeletons (thesis Fig. 6.3, bottom)."""

from __future__ import annotations

import numpy as np

from .skeleton import PCP_LIMBS

__all__ = ["gallery", "show_body"]

#: Colour of each Table 6.12 part's sticks.
_PART_COLOURS = {
    "head": "white",
    "torso": "yellow",
    "upper_legs": "tab:blue",
    "lower_legs": "tab:cyan",
    "upper_arms": "tab:red",
    "lower_arms": "tab:orange",
}


def _endpoint(joints: np.ndarray, spec) -> np.ndarray:
    return joints[list(spec) if isinstance(spec, tuple) else [spec]].mean(axis=0)


def show_body(ax, image, joints=None, visible=None, title=None):
    """Draw an image on ``ax`` with its skeleton: visible joints as dots, hidden ones as crosses."""
    ax.imshow(image, interpolation="nearest")
    if joints is not None:
        pts = np.asarray(joints, dtype=float) - 0.5  # imshow centres pixel i at i
        for part, limbs in PCP_LIMBS.items():
            for a, b in limbs:
                (x0, y0), (x1, y1) = _endpoint(pts, a), _endpoint(pts, b)
                ax.plot([x0, x1], [y0, y1], "-", color=_PART_COLOURS[part], lw=1)
        vis = np.ones(len(pts), bool) if visible is None else np.asarray(visible, bool)
        ax.plot(pts[vis, 0], pts[vis, 1], "o", color="lime", ms=2)
        ax.plot(pts[~vis, 0], pts[~vis, 1], "x", color="magenta", ms=3, mew=1)
    if title:
        ax.set_title(title, fontsize=7)
    ax.set_axis_off()
    return ax


def gallery(data, n: int = 12, ncols: int = 6, size: float = 1.5, labels: bool = True):
    """A grid of the first ``n`` images of a :class:`~.dataset.BodyPoseData`, with skeletons."""
    import matplotlib.pyplot as plt  # loaded on first drawing: hw.data.bodies stays light

    n = min(int(n), len(data))
    nrows = max(1, int(np.ceil(n / ncols)))
    fig, axes = plt.subplots(nrows, ncols, figsize=(size * ncols, size * nrows), squeeze=False)
    for k, ax in enumerate(axes.flat):
        if k >= n:
            ax.set_axis_off()
            continue
        show_body(
            ax,
            data.images[k],
            data.joints[k] if labels else None,
            data.visible[k] if labels else None,
            title=f"person {int(data.identity[k])}",
        )
    fig.tight_layout()
    return fig
