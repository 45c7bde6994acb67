"""Experiment sizes of notebook 04 per profile (DESIGN §3): ``hw.profile().inverse``."""

from __future__ import annotations

from dataclasses import dataclass

from ..profiles import register_sizes

__all__ = ["Chapter4Sizes"]


@dataclass(frozen=True)
class Chapter4Sizes:
    """Sizes of notebook 04 (``hw.profile().inverse``).

    The images of Table 4.1 and the backbone come from ``hw.profile().regression``.

    Attributes
    ----------
    runs : int
        Runs of Table 4.1 (an identity split and a seed each; mean ± std over them).
    hog_ir_components, vgg_ir_components : int
        K of HOG-IR and VGG-IR (50 in the thesis).
    proposal_components : int
        K of VGG-IR-FT in Table 4.1 (2, "the best performing number of Gaussians").
    max_outer, frozen_e_steps, outer_patience, step_epochs : int
        :class:`~hri_workbench.regression.deep_ir.DeepIRConfig`'s ``max_outer`` (thesis code:
        12), ``frozen_e_steps``, ``patience`` and the epochs of each M-network step (thesis
        code: 3).
    k_images, k_identities : int
        Rendered heads per data set of Table 4.2 (the thesis: about 20 000 per synthetic set).
    k_values : tuple of int
        Table 4.2's K.
    k_runs : int
        Runs of each cell of Table 4.2.
    fractions : tuple of float
        Table 4.4's training-set fractions.
    fraction_runs : int
        Runs of each row of Table 4.4.
    fraction_images : int or None
        Table 4.4 down-samples the training set of Table 4.1 (None, as the thesis), or, to
        save time, that of Table 4.2's ``biwi`` set (this many images of ``k_identities``
        people; equal to ``k_images``, it is the same render and its K = 2 cell is Table 4.4's
        100 % row).
    folds : int or None
        The fold protocol of §4.5 with this many identity-disjoint folds (the thesis: 8), or
        None for one random identity split per run.
    """

    runs: int
    hog_ir_components: int
    vgg_ir_components: int
    proposal_components: int
    max_outer: int
    frozen_e_steps: int
    outer_patience: int
    step_epochs: int
    k_images: int
    k_identities: int
    k_values: tuple[int, ...]
    k_runs: int
    fractions: tuple[float, ...]
    fraction_runs: int
    fraction_images: int | None
    folds: int | None


register_sizes(
    "inverse",
    {
        "ci": Chapter4Sizes(
            runs=2,
            hog_ir_components=5,
            vgg_ir_components=5,
            proposal_components=2,
            max_outer=2,
            frozen_e_steps=1,
            outer_patience=2,
            step_epochs=1,
            k_images=300,
            k_identities=10,
            k_values=(1, 2, 5, 10),
            k_runs=1,
            fractions=(0.2, 0.6, 1.0),
            fraction_runs=1,
            fraction_images=None,
            folds=None,
        ),
        "class": Chapter4Sizes(
            runs=2,
            hog_ir_components=50,
            vgg_ir_components=50,
            proposal_components=2,
            max_outer=12,
            frozen_e_steps=2,
            outer_patience=3,
            step_epochs=3,
            k_images=1500,
            k_identities=50,
            k_values=(1, 2, 5, 10),
            k_runs=1,
            fractions=(0.2, 0.4, 0.6, 0.8, 1.0),
            fraction_runs=1,
            fraction_images=1500,
            folds=None,
        ),
        "full": Chapter4Sizes(
            runs=5,
            hog_ir_components=50,
            vgg_ir_components=50,
            proposal_components=2,
            max_outer=12,
            frozen_e_steps=2,
            outer_patience=3,
            step_epochs=3,
            k_images=20_000,
            k_identities=50,
            k_values=(1, 2, 5, 10),
            k_runs=3,
            fractions=(0.2, 0.4, 0.6, 0.8, 1.0),
            fraction_runs=3,
            fraction_images=None,
            folds=8,
        ),
    },
)
