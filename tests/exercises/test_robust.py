"""Chapter 5's checks accept the reference solutions and reject typical wrong answers."""

from __future__ import annotations

import numpy as np
import pytest

import hri_workbench as hw
from hri_workbench.exercises import robust, solutions
from hri_workbench.regression import GaussianUniformMixture, biweight


def test_the_reference_solutions_pass(shown):
    assert shown(hw.exercises.check_gum_e_step, solutions.gum_e_step)[0]
    assert shown(hw.exercises.check_gum_gamma, solutions.gum_gamma)[0]
    assert shown(hw.exercises.check_tukey_biweight, solutions.tukey_biweight)[0]


def test_the_package_e_step_is_the_fitted_mixtures_posteriors():
    rng = np.random.default_rng(1)
    res = np.vstack([rng.normal(size=(300, 2)), rng.uniform(-20, 20, size=(60, 2))])
    gum = GaussianUniformMixture(bic_check=False).fit(res)
    r = robust.package_e_step(res, gum.pi_, gum.covariance_, gum.gamma_)
    np.testing.assert_allclose(r, gum.responsibilities_, rtol=1e-10)
    np.testing.assert_allclose(solutions.gum_e_step(res, gum.pi_, gum.covariance_, gum.gamma_), r)


def test_the_package_gamma_is_one_em_iteration_of_the_mixture_uncapped():
    rng = np.random.default_rng(2)
    res = np.vstack([rng.normal(size=(200, 2)), rng.uniform(-10, 10, size=(50, 2))])
    gum = GaussianUniformMixture(cap_gamma=False, bic_check=False, max_iter=1, tol=0).fit(res)
    theta0 = GaussianUniformMixture(cap_gamma=False, max_iter=1)._initial_theta(
        res[:, None, :], 1e-6
    )[0]
    r0 = np.exp(hw.regression.gum._e_step(res[:, None, :], theta0)[0][:, 0])
    assert robust.package_gamma(res, r0) == pytest.approx(gum.gamma_, rel=1e-6)
    assert solutions.gum_gamma(res, r0) == pytest.approx(gum.gamma_, rel=1e-6)


def test_the_weight_is_the_derivative_of_the_packages_rho_over_u():
    u = np.linspace(-7, 7, 141)
    u = u[np.abs(u) > 1e-3]
    h = 1e-6
    drho = (biweight.tukey_biweight(u + h) - biweight.tukey_biweight(u - h)) / (2 * h)
    rho, weight = solutions.tukey_biweight(u)
    np.testing.assert_allclose(rho, biweight.tukey_biweight(u))
    np.testing.assert_allclose(weight, drho / u, atol=1e-6)


def test_an_e_step_that_forgets_the_normalisation_is_named(shown):
    def gum_e_step(residuals, pi, covariance, gamma):
        dens = np.exp(-0.5 * np.sum(residuals**2 / covariance, axis=1))
        return pi * dens / np.sqrt(np.prod(2 * np.pi * covariance))

    ok, out = shown(hw.exercises.check_gum_e_step, gum_e_step)
    assert not ok and "eq. 5.2 divides it by the whole density" in out


def test_a_naive_e_step_gives_nan_on_a_huge_residual(shown):
    def gum_e_step(residuals, pi, covariance, gamma):
        dens = np.exp(-0.5 * np.sum(residuals**2 / covariance, axis=1) * 1e300)
        dens = dens / np.sqrt(np.prod(2 * np.pi * covariance))
        return pi * dens / (pi * dens + 0.0 * gamma)  # 0/0 where the density underflows

    ok, out = shown(hw.exercises.check_gum_e_step, gum_e_step)
    assert not ok and "the answer holds NaN" in out


def test_an_e_step_with_standard_deviations_is_named(shown):
    def gum_e_step(residuals, pi, covariance, gamma):
        return solutions.gum_e_step(residuals, pi, np.asarray(covariance) ** 2, gamma)

    ok, out = shown(hw.exercises.check_gum_e_step, gum_e_step)
    assert not ok and "holds the variances" in out


def test_an_e_step_of_the_wrong_shape_is_explained(shown):
    ok, out = shown(
        hw.exercises.check_gum_e_step,
        lambda residuals, pi, covariance, gamma: solutions.gum_e_step(
            residuals, pi, covariance, gamma
        )[:, None],
    )
    assert (
        not ok
        and "the answer is an array of shape (12, 1); expected an array of shape (12,)" in out
    )


def test_gamma_from_unweighted_moments_is_named(shown):
    def gum_gamma(residuals, responsibilities):
        var = residuals.var(axis=0)
        return 1 / np.prod(2 * np.sqrt(3 * var))

    ok, out = shown(hw.exercises.check_gum_gamma, gum_gamma)
    assert not ok and "γ from unweighted moments" in out


def test_gamma_from_inlier_weights_or_uncentred_moments_is_named(shown):
    ok, out = shown(
        hw.exercises.check_gum_gamma, lambda res, r: solutions.gum_gamma(res, 1 - np.asarray(r))
    )
    assert not ok and "the uniform's moments are the *outliers'*" in out

    def uncentred(residuals, responsibilities):
        w = (1 - responsibilities) / (1 - responsibilities).sum()
        return 1 / np.prod(2 * np.sqrt(3 * (w @ residuals**2)))

    ok, out = shown(hw.exercises.check_gum_gamma, uncentred)
    assert not ok and "the centred second moment" in out


def test_a_biweight_without_its_cap_is_named(shown):
    def tukey_biweight(u, c=4.685):
        inside = 1 - (u / c) ** 2
        return c**2 / 6 * (1 - inside**3), inside**2

    ok, out = shown(hw.exercises.check_tukey_biweight, tukey_biweight)
    assert not ok and "beyond |u| = c the biweight is flat" in out


def test_a_biweight_returning_rho_alone_is_explained(shown):
    ok, out = shown(
        hw.exercises.check_tukey_biweight, lambda u, c=4.685: biweight.tukey_biweight(u, c)
    )
    assert not ok and "expected 2 values (a tuple), got ndarray with 11 values" in out
