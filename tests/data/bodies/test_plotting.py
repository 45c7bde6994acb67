"""The body gallery (Fig. 6.3): one panel per image, with its skeleton."""

from __future__ import annotations

import matplotlib

from hri_workbench.data import bodies

matplotlib.use("Agg")


def test_gallery_draws_the_images_and_their_sticks(small_bodies):
    fig = bodies.gallery(small_bodies, n=5, ncols=3)
    axes = fig.axes
    assert len(axes) == 6
    shown = [ax for ax in axes if ax.images]
    assert len(shown) == 5
    assert len(shown[0].lines) == 10 + 2  # ten limbs, visible and hidden joints
    import matplotlib.pyplot as plt

    plt.close(fig)
