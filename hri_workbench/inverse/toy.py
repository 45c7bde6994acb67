"""The toy of thesis Fig. 4.2: GLLiM's EM one step at a time, with L = 1, D = 2 and K = 2.

Fig. 4.2 shows deep inverse regression on a toy: a one-dimensional target y mapped onto a plane
by two affine maps. :func:`toy_data` draws such a set, :func:`em_trace` runs the EM of
:class:`~hri_workbench.regression.gllim.GLLiM` one iteration at a time and keeps every
intermediate state (posteriors, mixture and mapping parameters, log-likelihood), and
:func:`plot_em_state` draws one state as the figure does: the samples coloured by their
posteriors and the two lines y ↦ A_k y + b_k. A slider over the states steps through the EM.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..regression.gllim import GLLiM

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
    if n < 4:
        raise ValueError(f"n must be at least 4, got {n}")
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
    if n_iterations < 1:
        raise ValueError(f"n_iterations must be at least 1, got {n_iterations}")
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


def plot_em_state(x, y, state: EMState, ax=None):
    """Fig. 4.2's panel: samples coloured by their posterior of component 1, the affine maps."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(4, 4))
    share = (
        state.responsibilities[:, -1] if state.responsibilities.shape[1] > 1 else np.zeros(len(x))
    )
    ax.scatter(x[:, 0], x[:, 1], c=share, cmap="coolwarm", vmin=0, vmax=1, s=8)
    owner = state.responsibilities.argmax(axis=1)
    for k, colour in zip(
        range(len(state.weights)), ("tab:blue", "tab:red", "tab:green"), strict=False
    ):
        mine = y[owner == k, 0] if np.any(owner == k) else y[:, 0]
        grid = np.linspace(float(mine.min()), float(mine.max()), 50)[:, None]
        line = grid @ state.A[k].T + state.b[k]  # the map over the targets the component holds
        ax.plot(line[:, 0], line[:, 1], color=colour, lw=2, label=f"A_{k + 1} y + b_{k + 1}")
    ax.set_xlabel("x₁")
    ax.set_ylabel("x₂")
    ax.set_title(f"EM iteration {state.iteration}: log-likelihood {state.log_likelihood:.3f}")
    ax.legend(fontsize=7, loc="lower left")
    return ax
