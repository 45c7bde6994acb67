"""Sizes of the exercise notebooks' experiments per profile (DESIGN §3): ``hw.profile().exercises``.

The checks themselves run on small fixed hidden cases; only the experiment that closes each
exercise notebook (:mod:`.experiments`) grows with the profile.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..profiles import register_sizes

__all__ = ["ExerciseSizes"]


@dataclass(frozen=True)
class ExerciseSizes:
    """Sizes of the experiments of ``notebooks/exercises/`` (``hw.profile().exercises``).

    Attributes
    ----------
    accuracy_samples : int
        Test samples of the chapter-2 experiment (per-class against overall accuracy).
    gaze_envs, gaze_steps : int
        Simulated environments and steps of the chapter-3 experiment (the reward of random
        gazes, Appendix A.1's simulator).
    gllim_samples : int
        Training samples of the chapter-4 experiment (a GLLiM on piecewise-linear toy data).
    gum_samples, gum_iterations : int
        Residuals and EM iterations of the chapter-5 experiment (an EM built from the answers).
    coverage_n, coverage_trials : int
        Sample size and number of samples of the chapter-6 experiment (the coverage of the
        median interval, §6.4.2; the thesis's test sets have thousands of samples).
    """

    accuracy_samples: int
    gaze_envs: int
    gaze_steps: int
    gllim_samples: int
    gum_samples: int
    gum_iterations: int
    coverage_n: int
    coverage_trials: int


register_sizes(
    "exercises",
    {
        "ci": ExerciseSizes(
            accuracy_samples=300,
            gaze_envs=16,
            gaze_steps=200,
            gllim_samples=300,
            gum_samples=500,
            gum_iterations=10,
            coverage_n=50,
            coverage_trials=200,
        ),
        "class": ExerciseSizes(
            accuracy_samples=2_000,
            gaze_envs=16,
            gaze_steps=500,
            gllim_samples=2_000,
            gum_samples=2_000,
            gum_iterations=50,
            coverage_n=100,
            coverage_trials=2_000,
        ),
        "full": ExerciseSizes(
            accuracy_samples=20_000,
            gaze_envs=16,
            gaze_steps=5_000,
            gllim_samples=10_000,
            gum_samples=20_000,
            gum_iterations=100,
            coverage_n=1_000,
            coverage_trials=10_000,
        ),
    },
)
