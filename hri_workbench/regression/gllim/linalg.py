"""The numerics of GLLiM: regularised Cholesky factors, Gaussian log-densities, whitening.

A covariance that is numerically singular gets extra regularisation on its diagonal (10×, 100×,
… :data:`REG_TRIES` times) with a :class:`GLLiMWarning`, and then a ``LinAlgError`` that says
what was singular (DESIGN §8: EM guards against singular covariances).
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy import linalg

__all__ = [
    "LOG_2PI",
    "GLLiMWarning",
    "cholesky",
    "gauss_logpdf_chol",
    "positive_variances",
    "residuals",
    "whiten",
]

LOG_2PI = float(np.log(2.0 * np.pi))
REG_TRIES = 4  # a failed Cholesky is retried with 10×, 100×, 1000×, 10000× the regularisation


class GLLiMWarning(UserWarning):
    """A degenerate situation that GLLiM handled (component removed, extra regularisation)."""


def cholesky(M: np.ndarray, reg: float, what: str, floor: float = 0.0) -> tuple[np.ndarray, float]:
    """Lower Cholesky factor of M and the extra diagonal that had to be added (0 if none).

    The factorisation fails when LAPACK refuses M or when a pivot (a squared diagonal entry
    of the factor) is ≤ ``floor`` (numerically singular). It is then retried with
    max(``reg``, ``floor``) (or 1e-10 of the mean diagonal when both are 0) times 10, 100, …
    added to the diagonal, with a :class:`GLLiMWarning`; after :data:`REG_TRIES` failures a
    :class:`numpy.linalg.LinAlgError` says what was singular.
    """

    def attempt(extra):
        try:
            chol = linalg.cholesky(M + extra * eye, lower=True, check_finite=False)
        except linalg.LinAlgError:
            return None
        return chol if np.min(np.diag(chol)) ** 2 > floor else None

    eye = np.eye(len(M))
    chol = attempt(0.0)
    if chol is not None:
        return chol, 0.0
    scale = float(np.mean(np.abs(np.diag(M)))) or 1.0
    base = max(reg if reg > 0 else 1e-10 * scale, floor)
    for j in range(1, REG_TRIES + 1):
        extra = base * 10.0**j
        chol = attempt(extra)
        if chol is not None:
            warnings.warn(
                f"{what} is singular; added {extra:.3g} to its diagonal",
                GLLiMWarning,
                stacklevel=7,  # GLLiM.fit, from its M-step
            )
            return chol, extra
    raise np.linalg.LinAlgError(
        f"{what} is not positive definite even after adding {extra:.3g} to its diagonal; "
        "increase reg_covar, use fewer components or remove constant features"
    )


def positive_variances(
    v: np.ndarray, reg: float, what: str, floor: float = 0.0
) -> tuple[np.ndarray, float]:
    """Diagonal (or isotropic) variances kept above ``floor``, like :func:`cholesky`."""
    if np.all(v > floor):
        return v, 0.0
    scale = float(np.mean(np.abs(v))) or 1.0
    extra = 10.0 * max(reg if reg > 0 else 1e-10 * scale, floor)
    warnings.warn(
        f"{what} has (near-)zero variances; added {extra:.3g} to them",
        GLLiMWarning,
        stacklevel=7,  # GLLiM.fit, from its M-step
    )
    return v + extra, extra


def residuals(X: np.ndarray, Y: np.ndarray, A: np.ndarray, b: np.ndarray, out: np.ndarray):
    """x_n − A y_n − b for all n, written into ``out`` (N, D) to spare N×D temporaries."""
    Y1 = np.column_stack([Y, np.ones(len(Y))])
    np.matmul(Y1, np.ascontiguousarray(np.column_stack([A, b]).T), out=out)  # one GEMM
    np.subtract(X, out, out=out)
    return out


def gauss_logpdf_chol(diff: np.ndarray, chol: np.ndarray) -> np.ndarray:
    """Log-density log N(diff; 0, C) for the rows of ``diff`` (n, p), with C = chol cholᵀ."""
    z = linalg.solve_triangular(chol, diff.T, lower=True, check_finite=False)
    logdet = 2.0 * np.sum(np.log(np.diag(chol)))
    return -0.5 * (diff.shape[1] * LOG_2PI + logdet + np.einsum("ij,ij->j", z, z))


def whiten(sigma_sqrt: np.ndarray, covariance_type: str, M: np.ndarray, *, transpose=False):
    """Σ^{-1/2} M for M of shape (D, m); Σ^{-1/2} = L⁻¹ for "full" (Σ = L Lᵀ).

    With ``transpose`` it applies Σ^{-ᵀ/2} (L⁻ᵀ), so that two calls give Σ⁻¹ M.
    """
    if covariance_type == "full":
        return linalg.solve_triangular(
            sigma_sqrt, M, lower=True, trans="T" if transpose else "N", check_finite=False
        )
    s = np.asarray(sigma_sqrt)
    return M / (s[:, None] if s.ndim else s)
