"""Chapter 4's checks accept the reference solutions and reject typical wrong answers."""

from __future__ import annotations

import numpy as np

import hri_workbench as hw
from hri_workbench.exercises import inverse, solutions


def test_the_reference_solutions_pass(shown):
    assert shown(hw.exercises.check_gllim_forward, solutions.gllim_forward)[0]
    assert shown(hw.exercises.check_gllim_e_step, solutions.gllim_e_step)[0]
    assert shown(hw.exercises.check_gllim_predict, solutions.gllim_predict)[0]


def test_the_package_e_step_is_the_estimators():
    model, X, Y = inverse.toy_gllim()
    _, resp = model._e_step(X, Y)
    np.testing.assert_allclose(inverse.package_e_step(model, X, Y), resp, rtol=1e-10)


def test_a_sigma_star_without_the_prior_term_is_named(shown):
    def gllim_forward(A, b, sigma, c, Gamma):
        si = np.diag(1 / sigma)
        S = np.linalg.inv(A.T @ si @ A)  # Γ⁻¹ forgotten
        gi = np.linalg.inv(Gamma)
        return (
            A @ c + b,
            np.diag(sigma) + A @ Gamma @ A.T,
            S @ A.T @ si,
            S @ (gi @ c - A.T @ si @ b),
            S,
        )

    ok, out = shown(hw.exercises.check_gllim_forward, gllim_forward)
    assert not ok and "the prior term Γ_k⁻¹ is missing" in out


def test_sigma_used_where_its_inverse_belongs_is_named(shown):
    def gllim_forward(A, b, sigma, c, Gamma):
        s = np.diag(sigma)
        gi = np.linalg.inv(Gamma)
        S = np.linalg.inv(gi + A.T @ s @ A)
        return A @ c + b, s + A @ Gamma @ A.T, S @ A.T @ s, S @ (gi @ c - A.T @ s @ b), S

    ok, out = shown(hw.exercises.check_gllim_forward, gllim_forward)
    assert not ok and "use np.diag(1 / sigma)" in out


def test_an_unnormalised_e_step_is_named(shown):
    def gllim_e_step(X, Y, weights, means, covariances, A, b, sigma):
        return np.stack(
            [
                weights[k]
                * np.exp(
                    solutions.log_gaussian(Y, means[k], covariances[k])
                    + solutions.log_gaussian(X - Y @ A[k].T, b[k], np.diag(sigma[k]))
                )
                for k in range(len(weights))
            ],
            axis=1,
        )

    ok, out = shown(hw.exercises.check_gllim_e_step, gllim_e_step)
    assert not ok and "the posteriors of each sample must sum to 1" in out


def test_an_e_step_outside_log_space_fails_on_far_samples(shown):
    def gllim_e_step(X, Y, weights, means, covariances, A, b, sigma):
        joint = np.stack(
            [
                weights[k]
                * np.exp(
                    solutions.log_gaussian(Y, means[k], covariances[k])
                    + solutions.log_gaussian(X - Y @ A[k].T, b[k], np.diag(sigma[k]))
                )
                for k in range(len(weights))
            ],
            axis=1,
        )
        return joint / joint.sum(axis=1, keepdims=True)

    ok, out = shown(hw.exercises.check_gllim_e_step, gllim_e_step)
    assert not ok and "far-away features" in out and "the answer holds NaN" in out


def test_a_prediction_with_a_constant_gate_is_named(shown):
    def gllim_predict(X, pi, c_star, Gamma_star, A_star, b_star):
        return sum(pi[k] * (X @ A_star[k].T + b_star[k]) for k in range(len(pi)))

    ok, out = shown(hw.exercises.check_gllim_predict, gllim_predict)
    assert not ok and "the gate ν*_k depends on x" in out


def test_a_prediction_of_the_wrong_orientation_is_explained(shown):
    ok, out = shown(
        hw.exercises.check_gllim_predict, lambda *args: solutions.gllim_predict(*args).T
    )
    assert (
        not ok
        and "the answer is an array of shape (2, 25); expected an array of shape (25, 2)" in out
    )
