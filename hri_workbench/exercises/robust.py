"""Checks of notebook ``exercises/05_deepgum_exercises``: DeepGUM's mixture (thesis §5.3.1, §5.4).

- :func:`check_gum_e_step` — the inlier posteriors r_n of eq. 5.2;
- :func:`check_gum_gamma` — the uniform's density γ from the outliers' moments, eq. 5.4–5.6;
- :func:`check_tukey_biweight` — Tukey's biweight ρ and its weight function, the Biweight
  baseline of §5.4.

The expected answers come from :mod:`hri_workbench.regression.gum` (its E-step, and its M-step
with ``cap_gamma=False``, eq. 5.4 as printed) and :mod:`hri_workbench.regression.biweight` (ρ;
the weight w = ρ'/u is the reference solution, held equal to the derivative of the package's ρ in
the tests).
"""

from __future__ import annotations

import numpy as np

from ..regression import biweight, gum
from . import solutions
from .checking import Case, Mistake, run_check

__all__ = ["check_gum_e_step", "check_gum_gamma", "check_tukey_biweight"]


def _theta(pi, covariance, gamma) -> gum._Theta:
    with np.errstate(divide="ignore"):
        return gum._Theta(
            log_pi=np.array([np.log(pi)]),
            log_1mpi=np.array([np.log1p(-pi)]),
            var=np.asarray(covariance, dtype=float)[None, :],
            log_gamma=np.array([np.log(gamma)]),
        )


def package_e_step(residuals, pi, covariance, gamma) -> np.ndarray:
    """The package's eq. 5.2 (image-wise): r_n for each row of ``residuals`` (N, D)."""
    X = np.asarray(residuals, dtype=float)[:, None, :]
    log_r, _, _ = gum._e_step(X, _theta(pi, covariance, gamma))
    return np.exp(log_r[:, 0])


def package_gamma(residuals, responsibilities) -> float:
    """The package's eq. 5.4–5.6 (``cap_gamma=False``, no variance floor hit) for given r_n."""
    X = np.asarray(residuals, dtype=float)[:, None, :]
    r = np.asarray(responsibilities, dtype=float)[:, None]
    model = gum.GaussianUniformMixture(cap_gamma=False, reg_covar=1e-12)
    cap = np.full(1, np.inf)
    with np.errstate(divide="ignore"):
        theta = model._m_step(X, X * X, np.log(r), np.log1p(-r), _theta(0.5, [1.0], 1.0), cap)
    return float(np.exp(theta.log_gamma[0]))


def _mixture(rng, n_in: int, n_out: int, d: int, spread: float) -> np.ndarray:
    return np.vstack([rng.normal(size=(n_in, d)), rng.uniform(-spread, spread, size=(n_out, d))])


def _e_step_cases() -> list[Case]:
    rng = np.random.default_rng(52)
    two_d = _mixture(rng, 8, 4, 2, 20.0)
    setups = [
        ("2-d residuals, 8 inliers and 4 uniform outliers", two_d, 0.7, [1.0, 2.0], 1 / 1600),
        ("1-d residuals (one column)", _mixture(rng, 10, 3, 1, 10.0), 0.8, [0.5], 1 / 20),
        ("10-d residuals, a small γ", _mixture(rng, 15, 5, 10, 20.0), 0.75, np.ones(10), 1e-13),
        (
            "a huge residual: r must be 0, not NaN",
            np.array([[0.1, 0.0], [1e3, -2e3]]),
            0.9,
            [1.0, 1.0],
            1e-4,
        ),
        ("π = 1 (an empty outlier component): every r_n = 1", two_d, 1.0, [1.0, 2.0], 1e-3),
        ("a zero residual", np.zeros((3, 2)), 0.5, [2.0, 0.5], 0.01),
    ]
    return [
        Case(
            name,
            (res, pi, np.asarray(cov, dtype=float), gamma),
            package_e_step(res, pi, cov, gamma),
        )
        for name, res, pi, cov, gamma in setups
    ]


def _e_step_unnormalised(residuals, pi, covariance, gamma):
    res, cov = np.asarray(residuals, float), np.asarray(covariance, float)
    dens = np.exp(-0.5 * np.sum(res**2 / cov, axis=1)) / np.sqrt(np.prod(2 * np.pi * cov))
    return pi * dens


def _e_step_std(residuals, pi, covariance, gamma):
    return solutions.gum_e_step(residuals, pi, np.asarray(covariance, float) ** 2, gamma)


def _e_step_outliers(residuals, pi, covariance, gamma):
    return 1.0 - solutions.gum_e_step(residuals, pi, covariance, gamma)


_E_STEP_MISTAKES = (
    Mistake(
        "you returned π N(δ_n; 0, Σ) alone: eq. 5.2 divides it by the whole density "
        "π N(δ_n; 0, Σ) + (1 − π) γ, so that r_n is a probability",
        _e_step_unnormalised,
    ),
    Mistake(
        "`covariance` holds the variances (the diagonal of Σ), not standard deviations: "
        "N(δ; 0, Σ) has exp(−δ²/(2σ²)) with σ² = covariance",
        _e_step_std,
    ),
    Mistake(
        "you returned the outlier posteriors 1 − r_n: r_n is the posterior of the *inlier* "
        "(Gaussian) component, π N / (π N + (1 − π) γ)",
        _e_step_outliers,
    ),
)

_E_STEP_HINT = (
    "eq. 5.2: r_n = π N(δ_n; 0, Σ) / (π N(δ_n; 0, Σ) + (1 − π) γ) with Σ = diag(covariance); "
    "work with logarithms (np.logaddexp) so that a huge residual gives r_n = 0 and not 0/0"
)


def check_gum_e_step(fn) -> bool:
    """Check ``fn(residuals, pi, covariance, gamma) -> responsibilities`` (eq. 5.2).

    One r_n per row of ``residuals`` (N, D); ``covariance`` is the diagonal of Σ (D,). Compared
    with the E-step of :class:`hri_workbench.regression.GaussianUniformMixture` on hidden cases:
    1-, 2- and 10-d residuals, a huge residual, π = 1 (no outliers), zero residuals.
    """
    return run_check(
        "check_gum_e_step",
        fn,
        _e_step_cases(),
        hint=_E_STEP_HINT,
        arg_names=("residuals", "pi", "covariance", "gamma"),
        mistakes=_E_STEP_MISTAKES,
    )


# --------------------------------------------------------------------------------------------


def _gamma_cases() -> list[Case]:
    rng = np.random.default_rng(54)
    res2 = _mixture(rng, 30, 10, 2, 20.0)
    r2 = np.r_[rng.uniform(0.8, 1.0, 30), rng.uniform(0.0, 0.1, 10)]
    res1 = _mixture(rng, 20, 5, 1, 8.0)
    r1 = np.r_[np.full(20, 0.95), np.full(5, 0.02)]
    res3 = _mixture(rng, 40, 20, 3, 5.0) + np.array([1.0, -2.0, 0.5])
    r3 = rng.uniform(0.05, 0.95, 60)
    setups = [
        ("2-d, 30 inliers (r ≈ 0.9) and 10 outliers (r ≈ 0.05)", res2, r2),
        ("1-d residuals", res1, r1),
        ("3-d, off-centre residuals (C_d1 ≠ 0), mixed posteriors", res3, r3),
        ("every r_n = 0: all samples weigh alike", res2, np.zeros(len(res2))),
    ]
    return [Case(name, (res, r), package_gamma(res, r)) for name, res, r in setups]


def _gamma_unweighted(residuals, responsibilities):
    return solutions.gum_gamma(residuals, np.zeros(len(residuals)))


def _gamma_inlier_weights(residuals, responsibilities):
    return solutions.gum_gamma(residuals, 1.0 - np.asarray(responsibilities, float))


def _gamma_uncentred(residuals, responsibilities):
    res = np.asarray(residuals, float)
    w = 1.0 - np.asarray(responsibilities, float)
    c2 = (w / w.sum()) @ res**2
    return 1.0 / np.prod(2.0 * np.sqrt(3.0 * c2))


def _gamma_unnormalised(residuals, responsibilities):
    res = np.asarray(residuals, float)
    w = 1.0 - np.asarray(responsibilities, float)
    c1, c2 = w @ res, w @ res**2
    return 1.0 / np.prod(2.0 * np.sqrt(3.0 * np.abs(c2 - c1**2)))


_GAMMA_MISTAKES = (
    Mistake(
        "γ from unweighted moments: eq. 5.5–5.6 weight each residual by its outlier posterior "
        "1 − r_n, divided by N − N_r = Σ_n (1 − r_n)",
        _gamma_unweighted,
    ),
    Mistake(
        "you weighted by r_n: the uniform's moments are the *outliers'*, weights 1 − r_n "
        "(eq. 5.5–5.6)",
        _gamma_inlier_weights,
    ),
    Mistake(
        "eq. 5.4 uses the centred second moment C_d2 − C_d1², not C_d2 alone",
        _gamma_uncentred,
    ),
    Mistake(
        "the moments C_d1, C_d2 are divided by N − N_r = Σ_n (1 − r_n) (eq. 5.5–5.6): you "
        "forgot the normalisation",
        _gamma_unnormalised,
    ),
)

_GAMMA_HINT = (
    "eq. 5.4–5.6: with w_n = (1 − r_n) / Σ_m (1 − r_m), C_d1 = Σ_n w_n δ_nd and "
    "C_d2 = Σ_n w_n δ_nd²; then 1/γ = Π_d 2 √(3 (C_d2 − C_d1²)) (the side lengths of the box "
    "whose uniform has those moments)"
)


def check_gum_gamma(fn) -> bool:
    """Check ``fn(residuals, responsibilities) -> gamma``, the γ update of eq. 5.4–5.6.

    Compared with the M-step of :class:`~hri_workbench.regression.GaussianUniformMixture` with
    ``cap_gamma=False`` (eq. 5.4 as printed) on 1-, 2- and 3-d residuals, off-centre ones, and
    posteriors all 0.
    """
    return run_check(
        "check_gum_gamma",
        fn,
        _gamma_cases(),
        hint=_GAMMA_HINT,
        arg_names=("residuals", "responsibilities"),
        mistakes=_GAMMA_MISTAKES,
        rtol=1e-5,
        atol=0.0,
    )


# --------------------------------------------------------------------------------------------


def _biweight_cases() -> list[Case]:
    u = np.array([-6.0, -4.685, -2.0, -0.5, 0.0, 0.5, 1.0, 3.0, 4.685, 5.0, 100.0])
    cases = []
    for name, uu, c in (
        ("u on both sides of c = 4.685, c itself included", u, biweight.BIWEIGHT_C),
        ("another tuning constant, c = 2", u, 2.0),
        ("a 2-d array of residuals keeps its shape", u[:10].reshape(2, 5), biweight.BIWEIGHT_C),
    ):
        expected = (biweight.tukey_biweight(uu, c), solutions.tukey_biweight(uu, c)[1])
        cases.append(Case(name, (uu, c), expected))
    return cases


def _biweight_uncapped(u, c=4.685):
    u = np.asarray(u, float)
    inside = 1.0 - (u / c) ** 2
    return c**2 / 6.0 * (1.0 - inside**3), inside**2


def _biweight_weight_linear(u, c=4.685):
    rho, _ = solutions.tukey_biweight(u, c)
    inside = np.clip(1.0 - (np.asarray(u, float) / c) ** 2, 0.0, None)
    return rho, inside


_BIWEIGHT_MISTAKES = (
    Mistake(
        "beyond |u| = c the biweight is flat: ρ = c²/6 and w = 0 (the sample is ignored); clip "
        "1 − (u/c)² at 0",
        _biweight_uncapped,
    ),
    Mistake(
        "the weight is w(u) = ρ'(u)/u = (1 − (u/c)²)², squared",
        _biweight_weight_linear,
    ),
)

_BIWEIGHT_HINT = (
    "ρ_c(u) = c²/6 (1 − (1 − (u/c)²)³) for |u| ≤ c and c²/6 beyond; its weight "
    "w(u) = ρ'(u)/u = (1 − (u/c)²)² for |u| ≤ c and 0 beyond; return (ρ, w), arrays of u's shape"
)


def check_tukey_biweight(fn) -> bool:
    """Check ``fn(u, c=4.685) -> (rho, weight)``: Tukey's biweight and its weight function.

    ρ is compared with :func:`hri_workbench.regression.biweight.tukey_biweight`; the weight
    w = ρ'/u with the reference solution. Hidden cases: u on both sides of c and at c, another
    c, a 2-d array.
    """
    return run_check(
        "check_tukey_biweight",
        fn,
        _biweight_cases(),
        hint=_BIWEIGHT_HINT,
        arg_names=("u", "c"),
        mistakes=_BIWEIGHT_MISTAKES,
    )
