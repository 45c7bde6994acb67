"""The closing experiments run with the student's answers, and say so when they cannot."""

from __future__ import annotations

import numpy as np
import pytest

import hri_workbench as hw
from hri_workbench.exercises import experiments, solutions


@pytest.mark.parametrize(
    ("experiment", "answers", "yours", "theirs"),
    [
        (
            "accuracy_experiment",
            ("per_class_accuracy",),
            "your per-class accuracy (%)",
            "reference (%)",
        ),
        ("reward_experiment", ("gaze_reward",), "your mean reward", "simulator's"),
        (
            "gllim_experiment",
            ("gllim_forward", "gllim_predict"),
            "your test MAE",
            "GLLiM.predict's",
        ),
        ("gum_experiment", ("gum_e_step", "gum_gamma"), "your π", "package's π"),
        ("coverage_experiment", ("median_ci",), "your coverage", "package's"),
    ],
)
def test_with_the_reference_answers_an_experiment_matches_the_package(
    experiment, answers, yours, theirs
):
    table = getattr(experiments, experiment)(*(getattr(solutions, a) for a in answers))
    np.testing.assert_allclose(table[yours], table[theirs], rtol=1e-3, atol=1e-3)


def test_the_experiments_show_the_thesis_s_points():
    accuracy = experiments.accuracy_experiment(solutions.per_class_accuracy)
    majority = accuracy.loc["always the majority activity"]
    assert majority["your per-class accuracy (%)"] == pytest.approx(20.0)
    assert majority["overall accuracy (%)"] > 30
    rewards = experiments.reward_experiment(solutions.gaze_reward)
    assert rewards.loc["Ban+Body", "simulator's"] > rewards.loc["Random", "simulator's"]
    gum = experiments.gum_experiment(solutions.gum_e_step, solutions.gum_gamma)
    np.testing.assert_allclose(gum["your π"], gum.index, atol=0.05)


def test_an_unanswered_stub_stops_the_experiment_in_one_line(capsys):
    def median_ci(x, level=0.95):
        raise NotImplementedError

    assert experiments.coverage_experiment(median_ci) is None
    assert capsys.readouterr().out == (
        "… experiment not run: answer median_ci first (it still raises NotImplementedError).\n"
    )


def test_an_answer_that_raises_is_named(capsys):
    def gum_gamma(residuals, responsibilities):
        return 1 / 0

    assert experiments.gum_experiment(solutions.gum_e_step, gum_gamma) is None
    assert "gum_gamma raised ZeroDivisionError: division by zero; run its check" in (
        capsys.readouterr().out
    )


def test_the_sizes_come_from_the_profile():
    assert (
        hw.profile("ci").exercises.coverage_trials < hw.profile("class").exercises.coverage_trials
    )
    assert hw.profile("full").exercises.coverage_n >= 1000
