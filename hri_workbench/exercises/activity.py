"""Checks of notebook ``exercises/02_group_activity_exercises`` (thesis §2.4, §2.7.2).

- :func:`check_two_person_geometry` — the distance and the two angles of the interaction
  descriptor (Fig. 2.2);
- :func:`check_f_distance` — the distance f between two descriptors, eq. 2.5–2.6;
- :func:`check_per_class_accuracy` — the average per-class accuracy of Table 2.1.

The expected answers come from :mod:`hri_workbench.activity.pairwise`
(``interaction_descriptor``, ``f``) and
:func:`hri_workbench.activity.experiments.per_class_accuracy`.
"""

from __future__ import annotations

import math

import numpy as np

from ..activity import pairwise
from ..activity.experiments import per_class_accuracy
from .checking import Case, Mistake, run_check

__all__ = ["check_f_distance", "check_per_class_accuracy", "check_two_person_geometry"]

_PI = math.pi


def _geometry_cases() -> list[Case]:
    setups = [
        ("facing each other along the x axis: (2, 0, 0)", (0, 0), (2, 0), 0.0, _PI - 1e-12),
        ("side by side, both looking up the y axis", (0, 0), (1.5, 0), _PI / 2, _PI / 2),
        ("j south-west of i, angles that wrap around ±π", (1, 1), (-2, -3), 2.9, -2.9),
        ("headings given outside (−π, π]", (0, 0), (0, 3), 7.0, -4.0),
        ("one behind the other, both facing +x", (-1, 2), (1.2, 2.4), 0.1, 0.1),
    ]
    cases = []
    for name, P_i, P_j, h_i, h_j in setups:
        desc = pairwise.interaction_descriptor(
            np.array(P_i, float), np.array(P_j, float), h_i, h_j, 0, 0
        )
        expected = (float(desc[0]), float(desc[1]), float(desc[2]))
        cases.append(Case(name, (np.array(P_i, float), np.array(P_j, float), h_i, h_j), expected))
    return cases


def _geometry_unwrapped(P_i, P_j, heading_i, heading_j):
    delta = np.asarray(P_j, float) - np.asarray(P_i, float)
    line = math.atan2(delta[1], delta[0])
    return math.hypot(*delta), heading_i - line, heading_j - (line + _PI)


def _geometry_same_line(P_i, P_j, heading_i, heading_j):
    delta = np.asarray(P_j, float) - np.asarray(P_i, float)
    line = math.atan2(delta[1], delta[0])

    def wrap(a):
        return _PI - (_PI - a) % (2 * _PI)

    return math.hypot(*delta), wrap(heading_i - line), wrap(heading_j - line)


_GEOMETRY_MISTAKES = (
    Mistake(
        "wrap the angles to (−π, π]: an angle and the same angle plus 2π are one direction "
        "(e.g. π − (π − a) % (2π))",
        _geometry_unwrapped,
    ),
    Mistake(
        "θ_j is measured from the direction P_i − P_j (person j looking at person i), that is "
        "the line's angle plus π, not from P_j − P_i",
        _geometry_same_line,
    ),
)

_GEOMETRY_HINT = (
    "Fig. 2.2: d = ‖P_j − P_i‖, θ_i = heading_i − angle(P_j − P_i), θ_j = heading_j − "
    "angle(P_i − P_j), both wrapped to (−π, π]; use math.atan2(dy, dx) for a direction's angle"
)


def check_two_person_geometry(fn) -> bool:
    """Check ``fn(P_i, P_j, heading_i, heading_j) -> (d, theta_i, theta_j)`` (§2.4, Fig. 2.2).

    Ground positions (2,) in metres and headings in radians; the angles as in
    :mod:`hri_workbench.activity.pairwise`. Hidden cases include angles that wrap around ±π.
    """
    return run_check(
        "check_two_person_geometry",
        fn,
        _geometry_cases(),
        hint=_GEOMETRY_HINT,
        arg_names=("P_i", "P_j", "heading_i", "heading_j"),
        mistakes=_GEOMETRY_MISTAKES,
    )


# --------------------------------------------------------------------------------------------


def _f_cases() -> list[Case]:
    pairs = [
        ("a descriptor and itself: f = 0", (2.0, 0.1, -0.2, 1, 3), (2.0, 0.1, -0.2, 1, 3)),
        ("a descriptor and its swap p_ji: f = 0", (2.0, 0.1, -0.2, 1, 3), (2.0, -0.2, 0.1, 3, 1)),
        ("same activities, other distance", (1.0, 0.0, 0.0, 2, 2), (3.5, 0.0, 0.0, 2, 2)),
        (
            "angles on both sides of ±π (eq. 2.6's 2π shift)",
            (1.0, 3.0, -3.0, 0, 1),
            (1.0, -3.1, 3.1, 0, 1),
        ),
        ("different activities, different angles", (1.2, 0.5, 1.5, 0, 4), (2.0, -1.0, 0.2, 1, 4)),
        ("the swapped order is the closer one", (1.0, 0.2, 2.5, 0, 1), (1.1, 2.4, 0.1, 1, 0)),
    ]
    return [
        Case(
            name,
            (np.array(p, float), np.array(q, float)),
            float(pairwise.f(np.array(p, float), np.array(q, float))),
        )
        for name, p, q in pairs
    ]


def _f_no_shift(p, q, lambda1=0.33, lambda2=0.25):
    d1, ti, tj, ai, aj = p
    d2, tk, tl, ak, al = q
    same = 2 - (int(ai == ak) + int(aj == al)) + lambda1 * (abs(ti - tk) + abs(tj - tl))
    swap = 2 - (int(ai == al) + int(aj == ak)) + lambda1 * (abs(ti - tl) + abs(tj - tk))
    return min(same, swap) + lambda2 * abs(d1 - d2)


def _f_no_swap(p, q, lambda1=0.33, lambda2=0.25):
    d1, ti, tj, ai, aj = p
    d2, tk, tl, ak, al = q

    def mu(a, b):
        return min(abs(a - (b + 2 * k * _PI)) for k in (1, 0, -1))

    same = 2 - (int(ai == ak) + int(aj == al)) + lambda1 * (mu(ti, tk) + mu(tj, tl))
    return same + lambda2 * abs(d1 - d2)


def _f_boolean_sum(p, q, lambda1=0.33, lambda2=0.25):
    d1, ti, tj, ai, aj = (np.float64(v) for v in p)
    d2, tk, tl, ak, al = (np.float64(v) for v in q)

    def mu(a, b):
        return min(abs(a - (b + 2 * k * _PI)) for k in (1, 0, -1))

    # numpy booleans: True + True is True (a logical or), so "both match" counts once
    same = 2 - ((ai == ak) + (aj == al)) + lambda1 * (mu(ti, tk) + mu(tj, tl))
    swap = 2 - ((ai == al) + (aj == ak)) + lambda1 * (mu(ti, tl) + mu(tj, tk))
    return min(same, swap) + lambda2 * abs(d1 - d2)


_F_MISTAKES = (
    Mistake(
        "f of a descriptor and itself must be 0: numpy adds two booleans as a logical *or* "
        "(np.True_ + np.True_ is True, i.e. 1), so write int(a_i == a_k) + int(a_j == a_l)",
        _f_boolean_sum,
    ),
    Mistake(
        "μ of eq. 2.6 is invariant to 2π shifts: μ(θ, θ′) = min over k ∈ {1, 0, −1} of "
        "|θ − (θ′ + 2kπ)|, so 3.0 and −3.1 are 0.18 apart, not 6.1",
        _f_no_shift,
    ),
    Mistake(
        "eq. 2.5 takes the min over both orderings of the second pair (k, l) and (l, k), so "
        "that f(p_ij, p_ji) = 0",
        _f_no_swap,
    ),
)

_F_HINT = (
    "eq. 2.5: f = min{2 − (1(a_i = a_k) + 1(a_j = a_l)) + λ₁(μ(θ_i, θ_k) + μ(θ_j, θ_l)), the "
    "same with k and l swapped} + λ₂ |d_ij − d_kl|, λ₁ = 0.33, λ₂ = 0.25 (§2.7)"
)


def check_f_distance(fn) -> bool:
    """Check ``fn(p, q, lambda1=0.33, lambda2=0.25) -> float``, eq. 2.5–2.6.

    Descriptors (d, θ_i, θ_j, a_i, a_j); compared with :func:`hri_workbench.activity.pairwise.f`.
    Hidden cases: a descriptor and itself, and its swap, angles across ±π.
    """
    return run_check(
        "check_f_distance",
        fn,
        _f_cases(),
        hint=_F_HINT,
        arg_names=("p", "q"),
        mistakes=_F_MISTAKES,
    )


# --------------------------------------------------------------------------------------------


def _accuracy_cases() -> list[Case]:
    rng = np.random.default_rng(27)
    truth = rng.choice(5, size=200, p=[0.5, 0.2, 0.15, 0.1, 0.05])
    predicted = np.where(rng.random(200) < 0.7, truth, rng.integers(0, 5, 200))
    setups = [
        ("perfect predictions", np.array([0, 1, 1, 2]), np.array([0, 1, 1, 2])),
        ("imbalanced classes: 200 samples, 5 activities", truth, predicted),
        (
            "a predicted label that never occurs in the truth",
            np.array([0, 0, 1, 1]),
            np.array([0, 3, 1, 1]),
        ),
        ("every sample predicted as the largest class", truth, np.zeros_like(truth)),
    ]
    return [Case(name, (t, p), per_class_accuracy(t, p)) for name, t, p in setups]


def _overall_accuracy(truth, predicted):
    return 100 * float(np.mean(np.asarray(truth) == np.asarray(predicted)))


def _fraction(truth, predicted):
    return per_class_accuracy(truth, predicted) / 100


def _over_predicted_classes(truth, predicted):
    truth, predicted = np.asarray(truth), np.asarray(predicted)
    classes = np.union1d(truth, predicted)
    return 100 * float(
        np.mean(
            [np.mean(predicted[truth == c] == c) if (truth == c).any() else 0.0 for c in classes]
        )
    )


_ACCURACY_MISTAKES = (
    Mistake(
        "that is the overall accuracy: §2.7.2 averages the accuracy of each activity, so that "
        "a rare activity counts as much as a frequent one",
        _overall_accuracy,
    ),
    Mistake("the thesis's tables give the accuracy in %: multiply by 100", _fraction),
    Mistake(
        "average over the activities of the ground truth only: a label that is only predicted "
        "has no recall",
        _over_predicted_classes,
    ),
)

_ACCURACY_HINT = (
    "§2.7.2: for each activity c of the ground truth, the fraction of its samples predicted "
    "as c; average these over the activities, in %"
)


def check_per_class_accuracy(fn) -> bool:
    """Check ``fn(truth, predicted) -> float``: the average per-class accuracy in % (§2.7.2).

    Compared with :func:`hri_workbench.activity.experiments.per_class_accuracy` (scikit-learn's
    balanced accuracy); hidden cases with imbalanced classes and labels absent from the truth.
    """
    return run_check(
        "check_per_class_accuracy",
        fn,
        _accuracy_cases(),
        hint=_ACCURACY_HINT,
        arg_names=("truth", "predicted"),
        mistakes=_ACCURACY_MISTAKES,
    )
