"""Figures of rendered heads: the image, its five landmarks (visible or hidden), box and pose."""

from __future__ import annotations

import numpy as np

__all__ = ["gallery", "show_head"]

_LANDMARK_COLOURS = ("tab:green", "tab:olive", "tab:cyan", "tab:pink", "tab:purple")


def show_head(ax, image, landmarks=None, visible=None, bbox=None, pose=None, title=None):
    """Draw one head on ``ax``: visible landmarks as dots, hidden ones as crosses, the face box."""
    # matplotlib loads on first drawing: hw.data.faces (which re-exports these) stays light
    from matplotlib.patches import Rectangle

    ax.imshow(image, interpolation="nearest")
    if landmarks is not None:
        vis = np.ones(len(landmarks), bool) if visible is None else np.asarray(visible)
        for (x, y), v, colour in zip(landmarks, vis, _LANDMARK_COLOURS, strict=True):
            # landmarks are in continuous pixel coordinates; imshow centres pixel i at i
            ax.plot(x - 0.5, y - 0.5, "o" if v else "x", color=colour, ms=3, mew=1)
    if bbox is not None:
        x0, y0, x1, y1 = np.asarray(bbox) - 0.5
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec="yellow", lw=0.8))
    if title is None and pose is not None:
        title = "p {:.0f}° y {:.0f}° r {:.0f}°".format(*pose)
    if title:
        ax.set_title(title, fontsize=7)
    ax.set_axis_off()
    return ax


def gallery(data, n: int = 12, ncols: int = 6, size: float = 1.5, labels: bool = True):
    """A grid of the first ``n`` heads of a :class:`~hri_workbench.data.faces.HeadPoseData`."""
    import matplotlib.pyplot as plt  # on first use, as in show_head

    n = min(n, len(data))
    nrows = max(1, int(np.ceil(n / ncols)))
    fig, axes = plt.subplots(
        nrows, ncols, figsize=(size * ncols, size * nrows + 0.3), squeeze=False
    )
    for k, ax in enumerate(axes.flat):
        if k >= n:
            ax.set_axis_off()
            continue
        show_head(
            ax,
            data.images[k],
            data.landmarks[k] if labels else None,
            data.visible[k] if labels else None,
            data.bbox[k] if labels else None,
            data.pose[k],
        )
    fig.tight_layout()
    return fig
