"""The toy of thesis Fig. 4.2: GLLiM's EM one step at a time, with L = 1, D = 2 and K = 2.

Fig. 4.2 shows deep inverse regression on a toy: a one-dimensional target y mapped onto a plane
by two affine maps. :func:`toy_data` draws such a set, :func:`em_trace` runs the EM of
:class:`~hri_workbench.regression.gllim.GLLiM` one iteration at a time and keeps every
intermediate state (posteriors, mixture and mapping parameters, log-likelihood), and
:func:`~.plots.plot_em_state` (re-exported here) draws one state as the figure does: the
samples coloured by their posteriors and the two lines y ↦ A_k y + b_k. A slider over the
states steps through the EM.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..regression.gllim import GLLiM
from ..validation import check_int
from .plots import plot_em_state

__all__ = ["EMState", "em_trace", "plot_em_state", "toy_data"]


def toy_data(
    n: int = 300, noise: float = 0.05, break_at: float = 0.4, seed: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """Targets y ∈ [−1, 1] (n, 1) and features x ∈ ℝ² (n, 2) from two affine maps.

    y < ``break_at`` is mapped by x = (1, 2)·y, y ≥ ``break_at`` by x = (1, −1)·y + (0, 3·break_at)
    (the branches meet at y = ``break_at``), plus Gaussian noise of std ``noise``. With the break
    away from the middle, K-means in the target space (the initialisation of §4.4) splits the
    samples at the wrong place and the EM iterations have something to correct.
    """
    check_int(n, "n", low=4)
    rng = np.random.default_rng(seed)
    y = rng.uniform(-1.0, 1.0, size=(n, 1))
    low = y * [[1.0, 2.0]]
    high = y * [[1.0, -1.0]] + [[0.0, 3.0 * break_at]]
    x = np.where(y < break_at, low, high) + rng.normal(0.0, noise, size=(n, 2))
    return x, y


@dataclass(frozen=True)
class EMState:
    """The model after one EM iteration: posteriors μ (eq. 4.5), θ, and the log-likelihood."""

    iteration: int
    responsibilities: np.ndarray  # (n, K), the posteriors the M-steps used
    weights: np.ndarray  # π_k
    means: np.ndarray  # c_k (K, 1)
    covariances: np.ndarray  # Γ_k (K, 1, 1)
    A: np.ndarray  # (K, 2, 1)
    b: np.ndarray  # (K, 2)
    log_likelihood: float  # per sample, after the iteration


def em_trace(
    x, y, n_components: int = 2, n_iterations: int = 10, init="kmeans", random_state: int = 0
) -> list[EMState]:
    """Run GLLiM's EM one iteration at a time and return every state.

    State 0 holds the initial posteriors μ⁽⁰⁾ (K-means in the target space by default, §4.4)
    and the parameters of the M-steps run from them; state i the posteriors of the i-th E-step
    and the parameters estimated from them. The last state's parameters equal those of a single
    ``GLLiM(init=..., max_iter=n_iterations)`` fit.
    """
    check_int(n_iterations, "n_iterations", low=1)
    base = GLLiM(
        n_components=n_components,
        covariance_type="full",
        init=init,
        random_state=random_state,
        tol=0.0,
    )
    resp = base.initial_responsibilities(y)
    states = []
    for i in range(n_iterations):
        model = GLLiM(
            n_components=n_components, covariance_type="full", init=resp, max_iter=1, tol=0.0
        ).fit(x, y)
        states.append(
            EMState(
                i,
                resp,
                model.weights_,
                model.means_,
                model.covariances_,
                model.A_,
                model.b_,
                float(model.log_likelihood_[-1]),
            )
        )
        resp = model.responsibilities_
    return states
