"""Classroom exercises: checks that explain what is wrong, and their reference solutions.

One exercise notebook per chapter (``notebooks/exercises/0N_<chapter>_exercises.ipynb``); each
exercise is a stub that raises ``NotImplementedError`` and a call ``hw.exercises.check_<name>(fn)``
that runs the student's function on hidden cases and prints which case failed, what was
expected, what came back, and a hint tied to the thesis's equation (DESIGN §5: a check returns a
bool and never raises on a wrong answer).

- ``checking`` — how a check runs and explains (``Case``, ``Mistake``, ``run_check``,
  ``save_results``);
- ``solutions`` — the reference solutions, one function per exercise;
- ``activity`` (chapter 2), ``gaze`` (3), ``inverse`` (4), ``robust`` (5), ``stats`` (6) — the
  checks of each notebook;
- ``experiments`` — the experiment that closes each notebook, run with the student's answers
  (sizes: ``sizes``, ``hw.profile().exercises``);
- ``notebooks`` — the exercise notebooks with the reference solutions filled in
  (``hri-workbench exercises solutions OUT_DIR``).

Submodules load on first use, so ``import hri_workbench`` stays cheap.
"""

from __future__ import annotations

from .._lazy import lazy_getattr
from . import sizes as sizes  # registers hw.profile().exercises

# check name → the module of its chapter
_EXPORTS = {
    "check_two_person_geometry": "activity",
    "check_f_distance": "activity",
    "check_per_class_accuracy": "activity",
    "check_gaze_reward": "gaze",
    "check_epsilon": "gaze",
    "check_equal_speed_action": "gaze",
    "check_dqn_targets": "gaze",
    "check_gllim_forward": "inverse",
    "check_gllim_e_step": "inverse",
    "check_gllim_predict": "inverse",
    "check_gum_e_step": "robust",
    "check_gum_gamma": "robust",
    "check_tukey_biweight": "robust",
    "check_median_ci": "stats",
    "check_holm": "stats",
    "check_significance_marks": "stats",
    "results": "checking",
    "save_results": "checking",
}

__all__ = sorted(_EXPORTS)

__getattr__ = lazy_getattr(__name__, _EXPORTS)


def __dir__() -> list[str]:
    return sorted([*__all__, "checking", "experiments", "notebooks", "sizes", "solutions"])
