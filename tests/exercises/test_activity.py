"""Chapter 2's checks accept the reference solutions and reject typical wrong answers."""

from __future__ import annotations

import math

import numpy as np

import hri_workbench as hw
from hri_workbench.activity import pairwise
from hri_workbench.exercises import solutions


def test_the_reference_solutions_pass(shown):
    assert shown(hw.exercises.check_two_person_geometry, solutions.two_person_geometry)[0]
    assert shown(hw.exercises.check_f_distance, solutions.f_distance)[0]
    assert shown(hw.exercises.check_per_class_accuracy, solutions.per_class_accuracy)[0]


def test_the_reference_geometry_and_f_are_the_packages_on_random_descriptors():
    rng = np.random.default_rng(2)
    for _ in range(50):
        P_i, P_j = rng.uniform(-5, 5, size=(2, 2))
        h_i, h_j = rng.uniform(-7, 7, size=2)
        desc = pairwise.interaction_descriptor(P_i, P_j, h_i, h_j, 1, 2)
        np.testing.assert_allclose(solutions.two_person_geometry(P_i, P_j, h_i, h_j), desc[:3])
        other = np.r_[rng.uniform(0, 5), rng.uniform(-np.pi, np.pi, 2), rng.integers(0, 3, 2)]
        assert math.isclose(solutions.f_distance(desc, other), pairwise.f(desc, other))


def _unwrapped(P_i, P_j, heading_i, heading_j):
    dx, dy = np.asarray(P_j) - np.asarray(P_i)
    line = math.atan2(dy, dx)
    return math.hypot(dx, dy), heading_i - line, heading_j - line - math.pi


def test_angles_that_are_not_wrapped_are_named(shown):
    ok, out = shown(hw.exercises.check_two_person_geometry, _unwrapped)
    assert not ok and "angles that wrap around ±π" in out and "wrap the angles to (−π, π]" in out


def test_theta_j_from_the_wrong_direction_is_named(shown):
    def geometry(P_i, P_j, heading_i, heading_j):
        d, t_i, _ = solutions.two_person_geometry(P_i, P_j, heading_i, heading_j)
        return d, t_i, solutions.two_person_geometry(P_i, P_j, heading_j, 0.0)[1]

    ok, out = shown(hw.exercises.check_two_person_geometry, geometry)
    assert not ok and "θ_j is measured from the direction P_i − P_j" in out


def test_a_geometry_returning_a_list_of_two_is_explained(shown):
    ok, out = shown(hw.exercises.check_two_person_geometry, lambda *a: [1.0, 2.0])
    assert not ok and "expected 3 values (a tuple), got list with 2 values" in out


def test_f_without_the_2pi_shift_or_without_the_swap_is_named(shown):
    def no_shift(p, q, lambda1=0.33, lambda2=0.25):
        d1, ti, tj, ai, aj = p
        d2, tk, tl, ak, al = q
        same = 2 - (int(ai == ak) + int(aj == al)) + lambda1 * (abs(ti - tk) + abs(tj - tl))
        swap = 2 - (int(ai == al) + int(aj == ak)) + lambda1 * (abs(ti - tl) + abs(tj - tk))
        return min(same, swap) + lambda2 * abs(d1 - d2)

    ok, out = shown(hw.exercises.check_f_distance, no_shift)
    assert not ok and "μ of eq. 2.6 is invariant to 2π shifts" in out

    def no_swap(p, q, lambda1=0.33, lambda2=0.25):
        d1, ti, tj, ai, aj = p
        d2, tk, tl, ak, al = q

        def mu(a, b):
            return abs(math.remainder(a - b, 2 * math.pi))

        same = 2 - (int(ai == ak) + int(aj == al)) + lambda1 * (mu(ti, tk) + mu(tj, tl))
        return same + lambda2 * abs(d1 - d2)  # one ordering of (k, l) only

    ok, out = shown(hw.exercises.check_f_distance, no_swap)
    assert not ok and "a descriptor and its swap p_ji: f = 0" in out


def test_overall_accuracy_and_fractions_are_named(shown):
    ok, out = shown(
        hw.exercises.check_per_class_accuracy, lambda t, p: 100 * np.mean(np.asarray(t) == p)
    )
    assert not ok and "that is the overall accuracy" in out
    ok, out = shown(
        hw.exercises.check_per_class_accuracy, lambda t, p: solutions.per_class_accuracy(t, p) / 100
    )
    assert not ok and "multiply by 100" in out


def test_numpy_booleans_added_as_a_logical_or_are_named(shown):
    def f_distance(p, q, lambda1=0.33, lambda2=0.25):
        same = 2 - ((p[3] == q[3]) + (p[4] == q[4]))  # np.True_ + np.True_ is True
        swap = 2 - ((p[3] == q[4]) + (p[4] == q[3]))

        def mu(a, b):
            return abs(math.remainder(a - b, 2 * math.pi))

        same += lambda1 * (mu(p[1], q[1]) + mu(p[2], q[2]))
        swap += lambda1 * (mu(p[1], q[2]) + mu(p[2], q[1]))
        return min(same, swap) + lambda2 * abs(p[0] - q[0])

    ok, out = shown(hw.exercises.check_f_distance, f_distance)
    assert not ok and "case 'a descriptor and itself: f = 0' fails" in out
    assert "numpy adds two booleans as a logical *or*" in out
