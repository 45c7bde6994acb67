"""Checks of notebook ``exercises/04_inverse_regression_exercises``: GLLiM (thesis §4.3–4.4).

- :func:`check_gllim_forward` — the forward parameters θ* of one component from its inverse
  parameters θ (after eq. 4.3);
- :func:`check_gllim_e_step` — the posteriors μ_nk of eq. 4.5–4.6;
- :func:`check_gllim_predict` — the prediction ŷ of eq. 4.4 from the forward parameters.

The hidden cases are GLLiMs fitted by :class:`hri_workbench.regression.GLLiM` (diagonal Σ_k,
the thesis's §4.3 assumption) on small synthetic piecewise-linear data; the expected answers are
its ``forward_params_``, its E-step (:func:`hri_workbench.regression.gllim.em.log_joint`) and its
``predict``.
"""

from __future__ import annotations

from functools import cache

import numpy as np
from scipy.special import logsumexp

from ..regression.gllim import GLLiM, em
from .checking import Case, Mistake, run_check
from .solutions import log_gaussian

__all__ = ["check_gllim_e_step", "check_gllim_forward", "check_gllim_predict", "toy_gllim"]


def toy_data(n: int, D: int, L: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """X = a piecewise-linear function of y in D dimensions, plus noise; y uniform in [−1, 1]ᴸ."""
    rng = np.random.default_rng(seed)
    Y = rng.uniform(-1, 1, size=(n, L))
    A1, A2 = rng.normal(size=(2, D, L))
    X = np.where(Y[:, :1] < 0, Y @ A1.T, Y @ A2.T + 1.0) + 0.1 * rng.normal(size=(n, D))
    return X, Y


@cache
def toy_gllim(n: int = 300, D: int = 4, L: int = 2, K: int = 2, seed: int = 4):
    """A GLLiM fitted on :func:`toy_data`, with its data: ``(model, X, Y)``."""
    X, Y = toy_data(n, D, L, seed)
    model = GLLiM(n_components=K, covariance_type="diag", random_state=seed).fit(X, Y)
    return model, X, Y


def _forward_cases() -> list[Case]:
    cases = []
    for label, kwargs in (("D = 4, L = 2", {}), ("D = 6, L = 1", {"D": 6, "L": 1, "seed": 5})):
        model, _, _ = toy_gllim(**kwargs)
        fp = model.forward_params_
        for k in range(model.n_components):
            args = (
                model.A_[k],
                model.b_[k],
                model.sigma_[k],
                model.means_[k],
                model.covariances_[k],
            )
            expected = (fp.c[k], fp.gamma_dense(k), fp.A[k], fp.b[k], fp.Sigma[k])
            cases.append(Case(f"component {k} of a GLLiM with {label}", args, expected))
    return cases


def _forward_no_gamma_inv(A, b, sigma, c, Gamma):
    si = np.diag(1.0 / np.asarray(sigma, float))
    S = np.linalg.inv(A.T @ si @ A)
    return (
        A @ c + b,
        np.diag(sigma) + A @ Gamma @ A.T,
        S @ A.T @ si,
        S @ (np.linalg.inv(Gamma) @ c - A.T @ si @ b),
        S,
    )


def _forward_sigma_not_inverted(A, b, sigma, c, Gamma):
    s = np.diag(np.asarray(sigma, float))
    gi = np.linalg.inv(Gamma)
    S = np.linalg.inv(gi + A.T @ s @ A)
    return A @ c + b, s + A @ Gamma @ A.T, S @ A.T @ s, S @ (gi @ c - A.T @ s @ b), S


_FORWARD_MISTAKES = (
    Mistake(
        "Σ*_k = (Γ_k⁻¹ + A_kᵀ Σ_k⁻¹ A_k)⁻¹: the prior term Γ_k⁻¹ is missing from your Σ*_k",
        _forward_no_gamma_inv,
    ),
    Mistake(
        "Σ_k⁻¹ is the inverse of diag(sigma): use np.diag(1 / sigma), not np.diag(sigma), in "
        "Σ*_k, A*_k and b*_k",
        _forward_sigma_not_inverted,
    ),
)

_FORWARD_HINT = (
    "after eq. 4.3: c* = A c + b, Γ* = Σ + A Γ Aᵀ, Σ* = (Γ⁻¹ + Aᵀ Σ⁻¹ A)⁻¹, "
    "A* = Σ* Aᵀ Σ⁻¹, b* = Σ* (Γ⁻¹ c − Aᵀ Σ⁻¹ b), with Σ = diag(sigma); return "
    "(c*, Γ*, A*, b*, Σ*) in that order"
)


def check_gllim_forward(fn) -> bool:
    """Check ``fn(A, b, sigma, c, Gamma) -> (c*, Γ*, A*, b*, Σ*)`` of one component.

    ``A`` (D, L), ``b`` (D,), ``sigma`` the diagonal of Σ_k (D,), ``c`` (L,), ``Gamma`` (L, L);
    compared with ``hw.regression.GLLiM(...).forward_params_`` of fitted GLLiMs.
    """
    return run_check(
        "check_gllim_forward",
        fn,
        _forward_cases(),
        hint=_FORWARD_HINT,
        arg_names=("A", "b", "sigma", "c", "Gamma"),
        mistakes=_FORWARD_MISTAKES,
        rtol=1e-6,
        atol=1e-9,
    )


# --------------------------------------------------------------------------------------------


def package_e_step(model: GLLiM, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """μ_nk of eq. 4.5 under a fitted GLLiM's parameters (the package's E-step)."""
    lj = em.log_joint(X, Y, model._inverse_params())
    return np.exp(lj - logsumexp(lj, axis=1, keepdims=True))


def _params(model: GLLiM) -> tuple:
    return (model.weights_, model.means_, model.covariances_, model.A_, model.b_, model.sigma_)


def _e_step_cases() -> list[Case]:
    cases = []
    model, X, Y = toy_gllim()
    cases.append(
        Case(
            "the training data of a K = 2 GLLiM",
            (X[:40], Y[:40], *_params(model)),
            package_e_step(model, X[:40], Y[:40]),
        )
    )
    far_x, far_y = X[:5] * 30.0, Y[:5]
    cases.append(
        Case(
            "far-away features: the densities underflow, the posteriors must not",
            (far_x, far_y, *_params(model)),
            package_e_step(model, far_x, far_y),
        )
    )
    model3, X3, Y3 = toy_gllim(D=3, L=1, K=3, seed=7)
    cases.append(
        Case(
            "a K = 3 GLLiM, D = 3, L = 1",
            (X3[:30], Y3[:30], *_params(model3)),
            package_e_step(model3, X3[:30], Y3[:30]),
        )
    )
    return cases


def _e_step_unnormalised(X, Y, weights, means, covariances, A, b, sigma):
    return np.stack(
        [
            weights[k]
            * np.exp(
                log_gaussian(Y, means[k], covariances[k])
                + log_gaussian(X - Y @ A[k].T, b[k], np.diag(sigma[k]))
            )
            for k in range(len(weights))
        ],
        axis=1,
    )


def _e_step_no_prior(X, Y, weights, means, covariances, A, b, sigma):
    lj = np.stack(
        [
            np.log(weights[k]) + log_gaussian(X - Y @ A[k].T, b[k], np.diag(sigma[k]))
            for k in range(len(weights))
        ],
        axis=1,
    )
    return np.exp(lj - logsumexp(lj, axis=1, keepdims=True))


_E_STEP_MISTAKES = (
    Mistake(
        "the posteriors of each sample must sum to 1: divide π_k p(y_n, x_n | Z_n = k) by its "
        "sum over the K components (eq. 4.5)",
        _e_step_unnormalised,
    ),
    Mistake(
        "eq. 4.6: p(y_n, x_n | Z_n = k) = p(x_n | y_n, Z_n = k) p(y_n | Z_n = k); your answer "
        "leaves out p(y_n | Z_n = k) = N(y_n; c_k, Γ_k)",
        _e_step_no_prior,
    ),
)

_E_STEP_HINT = (
    "eq. 4.5–4.6: μ_nk ∝ π_k N(y_n; c_k, Γ_k) N(x_n; A_k y_n + b_k, Σ_k), normalised over k; "
    "add the logarithms and normalise with log-sum-exp, or far-away samples give 0/0"
)


def check_gllim_e_step(fn) -> bool:
    """Check ``fn(X, Y, weights, means, covariances, A, b, sigma) -> (N, K) posteriors``.

    The E-step of eq. 4.5–4.6 with the inverse parameters of fitted GLLiMs (``sigma`` (K, D),
    the diagonals of the Σ_k); compared with the package's E-step, far-away samples included.
    """
    return run_check(
        "check_gllim_e_step",
        fn,
        _e_step_cases(),
        hint=_E_STEP_HINT,
        arg_names=("X", "Y", "weights", "means", "covariances", "A", "b", "sigma"),
        mistakes=_E_STEP_MISTAKES,
        rtol=1e-5,
        atol=1e-8,
    )


# --------------------------------------------------------------------------------------------


def _forward_args(model: GLLiM) -> tuple:
    fp = model.forward_params_
    gammas = np.stack([fp.gamma_dense(k) for k in range(fp.n_components)])
    return fp.pi, fp.c, gammas, fp.A, fp.b


def _predict_cases() -> list[Case]:
    cases = []
    for label, kwargs in (
        ("K = 2, D = 4, L = 2", {}),
        ("K = 3, D = 3, L = 1", {"D": 3, "L": 1, "K": 3, "seed": 7}),
    ):
        model, X, _ = toy_gllim(**kwargs)
        X_test = X[-25:] + 0.05
        cases.append(
            Case(
                f"held-out features, {label}",
                (X_test, *_forward_args(model)),
                model.predict(X_test).reshape(len(X_test), -1),
            )
        )
    return cases


def _predict_first_component(X, pi, c_star, Gamma_star, A_star, b_star):
    return X @ A_star[0].T + b_star[0]


def _predict_prior_gate(X, pi, c_star, Gamma_star, A_star, b_star):
    means = np.stack([X @ A_star[k].T + b_star[k] for k in range(len(pi))], axis=1)
    return np.einsum("k,nkl->nl", np.asarray(pi, float), means)


_PREDICT_MISTAKES = (
    Mistake(
        "the gate ν*_k depends on x: ν*_k ∝ π_k N(x; c*_k, Γ*_k) (eq. 4.3), not π_k alone",
        _predict_prior_gate,
    ),
    Mistake(
        "ŷ mixes the K affine predictions, Σ_k ν*_k(x) (A*_k x + b*_k) (eq. 4.4); you used one "
        "component only",
        _predict_first_component,
    ),
)

_PREDICT_HINT = (
    "eq. 4.4: ŷ = Σ_k ν*_k(x) (A*_k x + b*_k), with ν*_k(x) = π_k N(x; c*_k, Γ*_k) / Σ_j "
    "π_j N(x; c*_j, Γ*_j) (eq. 4.3); one row of ŷ (L values) per row of X"
)


def check_gllim_predict(fn) -> bool:
    """Check ``fn(X, pi, c_star, Gamma_star, A_star, b_star) -> (N, L) predictions`` (eq. 4.4).

    The forward parameters are those of fitted GLLiMs (``Gamma_star`` (K, D, D)); compared with
    ``GLLiM.predict`` on held-out features.
    """
    return run_check(
        "check_gllim_predict",
        fn,
        _predict_cases(),
        hint=_PREDICT_HINT,
        arg_names=("X", "pi", "c_star", "Gamma_star", "A_star", "b_star"),
        mistakes=_PREDICT_MISTAKES,
        rtol=1e-5,
        atol=1e-8,
    )
