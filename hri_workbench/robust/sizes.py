"""Experiment sizes of notebook 05 per profile (DESIGN §3): ``hw.profile().robust``."""

from __future__ import annotations

from dataclasses import dataclass

from ..profiles import register_sizes

__all__ = ["Chapter5Sizes"]


@dataclass(frozen=True)
class Chapter5Sizes:
    """Sizes of notebook 05 (``hw.profile().robust``).

    The backbone and the pretext pretraining come from ``hw.profile().regression``.

    Attributes
    ----------
    landmark_images, landmark_identities : int
        Synthetic faces of §5.4.4 (the thesis: LFW + NET, 13 466 faces).
    rates : tuple of float
        Outlier rates of Fig. 5.8 (the thesis: 0 … 50 %).
    outlier_types : tuple of str
        Of :data:`~.outliers.OUTLIER_TYPES`.
    safeguard_rates : tuple of float
        The rates of Fig. 5.8 at which DeepGUM with the mixture's safeguards (not in the thesis)
        is also trained, beside the thesis's DeepGUM (``class``: 30 % only, for the budget;
        ``full``: every rate).
    clean_seeds : int
        Trainings of L2 and Biweight on Fig. 5.8's clean labels, one per seed
        (:func:`~.experiments.run_clean_seeds`; the first is Fig. 5.8's own).
    yaw_images, yaw_identities, folds : int
        The McGill-like set of §5.4.3 and its k-fold cross-validation (the thesis: 7 folds).
    yaw_outlier_rate, yaw_noise_std : float
        :func:`~.outliers.two_step_labels`'s share of far-off labels and its small noise (°).
    lr, batch_size, max_epochs, patience : float, int
        Every SGD phase (§5.4: mini-batch 128, patience 5; the learning rate: see the notebook).
    max_outer : int
        DeepGUM's most EM + SGD iterations.
    age_images, age_people, age_years : int
        The CACD-like set of §5.4.2 (:func:`~hri_workbench.data.faces.ages.render_aged_heads`):
        images, people, successive ages per person (the thesis: 163 446 images of 2 000
        celebrities over 10 years).
    fashion_images, fashion_identities : int
        Rendered humanoids of the FLD-like sets of §5.4.1, shared by the three subsets (the
        thesis: about 40K training images per subset).
    fashion_misplaced, fashion_swapped : float
        :func:`~hri_workbench.data.bodies.fashion.crowd_noise`'s shares of misplaced landmarks
        and of images with left and right swapped (the thesis gives none).
    age_outlier_rate : float
        :func:`~.outliers.web_age_labels`'s share of far-off training labels (DeepGUM called
        7 % of CACD's training images outliers, §5.4.2).
    """

    landmark_images: int
    landmark_identities: int
    rates: tuple[float, ...]
    outlier_types: tuple[str, ...]
    safeguard_rates: tuple[float, ...]
    clean_seeds: int
    yaw_images: int
    yaw_identities: int
    folds: int
    yaw_outlier_rate: float
    yaw_noise_std: float
    lr: float
    batch_size: int
    max_epochs: int
    patience: int
    max_outer: int
    fashion_images: int
    fashion_identities: int
    fashion_misplaced: float
    fashion_swapped: float
    age_images: int
    age_people: int
    age_years: int
    age_outlier_rate: float


register_sizes(
    "robust",
    {
        "ci": Chapter5Sizes(
            landmark_images=300,
            landmark_identities=10,
            rates=(0.3,),
            outlier_types=("l-UGO", "g-UGO", "NGO"),
            safeguard_rates=(0.3,),
            clean_seeds=2,
            yaw_images=240,
            yaw_identities=9,
            folds=3,
            yaw_outlier_rate=0.2,
            yaw_noise_std=3.0,
            lr=1e-3,
            batch_size=64,
            max_epochs=2,
            patience=1,
            max_outer=2,
            fashion_images=240,
            fashion_identities=12,
            fashion_misplaced=0.1,
            fashion_swapped=0.05,
            age_images=240,
            age_people=24,
            age_years=10,
            age_outlier_rate=0.1,
        ),
        "class": Chapter5Sizes(
            landmark_images=2000,
            landmark_identities=40,
            rates=(0.0, 0.3, 0.5),
            outlier_types=("l-UGO", "g-UGO", "NGO"),
            safeguard_rates=(0.3,),
            clean_seeds=3,
            yaw_images=2400,
            yaw_identities=48,
            folds=3,
            yaw_outlier_rate=0.2,
            yaw_noise_std=3.0,
            lr=1e-3,
            batch_size=64,
            max_epochs=30,
            patience=5,
            max_outer=5,
            fashion_images=1_000,
            fashion_identities=60,
            fashion_misplaced=0.1,
            fashion_swapped=0.05,
            age_images=2_000,
            age_people=200,
            age_years=10,
            age_outlier_rate=0.1,
        ),
        "full": Chapter5Sizes(
            landmark_images=13_466,
            landmark_identities=200,
            rates=(0.0, 0.1, 0.2, 0.3, 0.4, 0.5),
            outlier_types=("l-UGO", "g-UGO", "NGO"),
            safeguard_rates=(0.0, 0.1, 0.2, 0.3, 0.4, 0.5),
            clean_seeds=5,
            yaw_images=20_000,
            yaw_identities=35,
            folds=7,
            yaw_outlier_rate=0.2,
            yaw_noise_std=3.0,
            lr=1e-4,
            batch_size=128,
            max_epochs=100,
            patience=5,
            max_outer=10,
            fashion_images=15_000,
            fashion_identities=300,
            fashion_misplaced=0.1,
            fashion_swapped=0.05,
            age_images=20_000,
            age_people=2_000,
            age_years=10,
            age_outlier_rate=0.1,
        ),
    },
)
