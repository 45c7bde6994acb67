"""Experiment sizes of notebook 02 per profile (DESIGN §3): ``hw.profile().activity``."""

from __future__ import annotations

from dataclasses import dataclass

from ..profiles import register_sizes
from ..validation import check_int, check_real

__all__ = ["Chapter2Sizes"]


@dataclass(frozen=True)
class Chapter2Sizes:
    """Sizes of notebook 02 (``hw.profile().activity``).

    Attributes
    ----------
    sequences, frames : int
        Videos per data set (A′ shares A's) and frames per video (10 frames/s).
    image_size : (int, int)
        Rendered frames (W, H).
    test_fraction : float
        Share of the videos held out for testing (split by video, as the thesis splits [22]).
    fisher_components : int
        κ of the Fisher vectors (§2.7: 128).
    ssvm_max_iter : int
        Passes of the structured SVM's solver.
    runs : int
        Seeds (videos, split and fits) per cell of Table 2.1.
    """

    sequences: int
    frames: int
    image_size: tuple[int, int]
    test_fraction: float
    fisher_components: int
    ssvm_max_iter: int
    runs: int

    def __post_init__(self) -> None:
        check_real(self.test_fraction, "test_fraction", low=0.0, high=1.0, low_open=True,
                   high_open=True)  # fmt: skip
        check_int(self.sequences, "sequences", low=3)  # videos to train and test on


register_sizes(
    "activity",
    {
        "ci": Chapter2Sizes(
            sequences=4,
            frames=40,
            image_size=(160, 120),
            test_fraction=0.25,
            fisher_components=4,
            ssvm_max_iter=5,
            runs=1,
        ),
        "class": Chapter2Sizes(
            sequences=24,
            frames=90,
            image_size=(320, 240),
            test_fraction=0.3,
            fisher_components=16,
            ssvm_max_iter=20,
            runs=2,
        ),
        "full": Chapter2Sizes(
            sequences=44,
            frames=300,
            image_size=(320, 240),
            test_fraction=0.3,
            fisher_components=128,
            ssvm_max_iter=100,
            runs=5,
        ),
    },
)
