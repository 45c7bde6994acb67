"""The experiment that closes each exercise notebook, run with the student's own answers.

Each function takes the student's functions, runs a small experiment of the thesis's chapter
with them (sizes from ``hw.profile().exercises``, :mod:`.sizes`) beside the package's own
implementation, and returns a table of both. An answer that is still a stub, or that raises,
is said so in one line and the function returns None, so that a notebook as handed out still
runs to the end.

- :func:`accuracy_experiment` (chapter 2) — a majority-class predictor scored by overall and
  per-class accuracy;
- :func:`reward_experiment` (chapter 3) — random gazes against Ban + Body, rewarded by eq. 3.1;
- :func:`gllim_experiment` (chapter 4) — a GLLiM's predictions through the student's forward
  parameters and eq. 4.4;
- :func:`gum_experiment` (chapter 5) — an EM built from the student's E-step and γ update;
- :func:`coverage_experiment` (chapter 6) — how often the student's median interval holds the
  true median.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pandas as pd

from ..gaze.env import SimulatedGazeEnv
from ..gaze.evaluation import evaluate
from ..gaze.policies import BanBody, RandomPolicy
from ..profiles import profile
from ..regression.gllim import GLLiM
from ..regression.gum import GaussianUniformMixture
from ..stats import median_ci_coverage
from . import solutions
from .inverse import toy_data

__all__ = [
    "accuracy_experiment",
    "coverage_experiment",
    "gllim_experiment",
    "gum_experiment",
    "reward_experiment",
]


class _NotReady(Exception):
    """An answer is a stub or raises: the experiment cannot run."""


def _answer(fn: Callable, *args, **kwargs):
    """``fn(*args, **kwargs)``, or :class:`_NotReady` saying why not."""
    name = getattr(fn, "__name__", "your function")
    try:
        return fn(*args, **kwargs)
    except NotImplementedError:
        raise _NotReady(f"answer {name} first (it still raises NotImplementedError)") from None
    except Exception as exc:  # the student's code may raise anything
        raise _NotReady(f"{name} raised {type(exc).__name__}: {exc}; run its check") from None


def _run(experiment: Callable[[], pd.DataFrame]) -> pd.DataFrame | None:
    try:
        return experiment()
    except _NotReady as exc:
        print(f"… experiment not run: {exc}.")
        return None


def accuracy_experiment(per_class_accuracy, seed: int = 0) -> pd.DataFrame | None:
    """Chapter 2: always predicting the most frequent activity, scored two ways (§2.7.2).

    Five activities with the imbalance of a collective-activity test set; the overall accuracy
    rewards the majority guess, the per-class accuracy of Table 2.1 does not (20 % = chance).
    """
    n = profile().exercises.accuracy_samples

    def experiment():
        rng = np.random.default_rng(seed)
        truth = rng.choice(5, size=n, p=[0.45, 0.25, 0.15, 0.1, 0.05])
        rows = []
        for name, predicted in (
            ("always the majority activity", np.zeros_like(truth)),
            ("right 70 % of the time", np.where(rng.random(n) < 0.7, truth, rng.integers(0, 5, n))),
        ):
            rows.append(
                {
                    "predictor": name,
                    "overall accuracy (%)": 100 * float(np.mean(truth == predicted)),
                    "your per-class accuracy (%)": _answer(per_class_accuracy, truth, predicted),
                    "reference (%)": solutions.per_class_accuracy(truth, predicted),
                }
            )
        return pd.DataFrame(rows).set_index("predictor")

    return _run(experiment)


def reward_experiment(gaze_reward, seed: int = 0) -> pd.DataFrame | None:
    """Chapter 3: random gazes against *Ban + Body* at equal speed, scored by the student's eq. 3.1.

    Both policies of Table 3.5's protocol (:func:`hri_workbench.gaze.evaluation.evaluate`) run in
    :class:`hri_workbench.gaze.SimulatedGazeEnv` (Appendix A.1) with the speaker reward,
    ``gaze_envs`` environments for ``gaze_steps`` steps; the student's reward of each step, from
    the faces seen and the speaker in view, is set beside the simulator's.
    """
    sizes = profile().exercises

    def experiment():
        rows = []
        for policy in (RandomPolicy(seed=seed), BanBody(seed=seed)):
            env = SimulatedGazeEnv(n_envs=sizes.gaze_envs, reward="speaker", seed=seed)
            run = evaluate(policy, env, sizes.gaze_steps, seed=seed, speed="equal")
            mine = [
                _answer(gaze_reward, run.faces_per_step[t], run.speaker_per_step[t], env.alpha)
                for t in range(sizes.gaze_steps)
            ]
            rows.append(
                {
                    "policy (equal speed)": run.policy,
                    "faces per step": run.faces,
                    "speaker in view (%)": 100 * run.speaker_in_view,
                    "your mean reward": float(np.mean(mine)),
                    "simulator's": float(np.mean(run.rewards)),
                }
            )
        return pd.DataFrame(rows).set_index("policy (equal speed)")

    return _run(experiment)


def gllim_experiment(gllim_forward, gllim_predict, seed: int = 4) -> pd.DataFrame | None:
    """Chapter 4: a GLLiM's test error through the student's θ* and eq. 4.4, against ``predict``.

    ``hw.regression.GLLiM`` (K = 1, 2, 4) is fitted on piecewise-linear toy data
    (``gllim_samples`` samples, D = 4, L = 2); the student's functions turn its inverse
    parameters into predictions on held-out data.
    """
    n = profile().exercises.gllim_samples

    def experiment():
        X, Y = toy_data(n + 500, 4, 2, seed)
        rows = []
        for K in (1, 2, 4):
            model = GLLiM(n_components=K, covariance_type="diag", random_state=seed)
            model.fit(X[:n], Y[:n])
            forward = [
                _answer(
                    gllim_forward,
                    model.A_[k],
                    model.b_[k],
                    model.sigma_[k],
                    model.means_[k],
                    model.covariances_[k],
                )
                for k in range(K)
            ]
            c, gamma, A, b, _ = (np.stack(part) for part in zip(*forward, strict=True))
            mine = _answer(gllim_predict, X[n:], model.weights_, c, gamma, A, b)
            rows.append(
                {
                    "K": K,
                    "your test MAE": float(np.mean(np.abs(np.asarray(mine) - Y[n:]))),
                    "GLLiM.predict's": float(np.mean(np.abs(model.predict(X[n:]) - Y[n:]))),
                }
            )
        return pd.DataFrame(rows).set_index("K")

    return _run(experiment)


def gum_experiment(gum_e_step, gum_gamma, seed: int = 5) -> pd.DataFrame | None:
    """Chapter 5: outlier detection by an EM of the student's eq. 5.2 and eq. 5.4–5.6.

    2-d residuals, N(0, I) inliers and uniform outliers over [−20, 20]² at rates 10 %, 30 %,
    50 % (``gum_samples`` each); ``gum_iterations`` iterations of E-step, Σ (eq. 5.3), γ and π
    (eq. 5.7). π̂ is set beside the true inlier rate and the package's
    :class:`~hri_workbench.regression.GaussianUniformMixture` (eq. 5.4 as printed:
    ``cap_gamma=False, bic_check=False``).
    """
    sizes = profile().exercises

    def experiment():
        rng = np.random.default_rng(seed)
        rows = []
        for rate in (0.1, 0.3, 0.5):
            n_out = int(rate * sizes.gum_samples)
            res = np.vstack(
                [
                    rng.normal(size=(sizes.gum_samples - n_out, 2)),
                    rng.uniform(-20, 20, size=(n_out, 2)),
                ]
            )
            pi, var = 0.9, res.var(axis=0)
            gamma = _answer(gum_gamma, res, np.zeros(len(res)))
            for _ in range(sizes.gum_iterations):
                r = np.asarray(_answer(gum_e_step, res, pi, var, gamma), dtype=float)
                var = (r @ res**2) / r.sum() + 1e-6  # eq. 5.3, diagonal
                gamma = _answer(gum_gamma, res, r)
                pi = r.mean()  # eq. 5.7
            package = GaussianUniformMixture(cap_gamma=False, bic_check=False).fit(res)
            rows.append(
                {
                    "true inlier rate": 1 - rate,
                    "your π": float(pi),
                    "package's π": float(package.pi_),
                    "outliers found (r < ½)": int(np.sum(r < 0.5)),
                    "true outliers": n_out,
                }
            )
        return pd.DataFrame(rows).set_index("true inlier rate")

    return _run(experiment)


def coverage_experiment(median_ci, seed: int = 6) -> pd.DataFrame | None:
    """Chapter 6: how often the student's 95 % interval of the median holds the true median.

    ``coverage_trials`` samples of size ``coverage_n`` from three error distributions (the
    interval is distribution-free, §6.4.2), beside the package's
    :func:`hri_workbench.stats.median_ci_coverage`.
    """
    sizes = profile().exercises
    laws = {
        "exponential": (lambda g, s: g.exponential(size=s), np.log(2)),
        "|Gaussian|": (lambda g, s: np.abs(g.normal(size=s)), 0.6744897501960817),
        "Student t, 2 dof": (lambda g, s: g.standard_t(2, size=s), 0.0),
    }

    def experiment():
        rows = []
        for name, (draw, median) in laws.items():
            rng = np.random.default_rng(seed)
            samples = draw(rng, (sizes.coverage_trials, sizes.coverage_n))
            held = []
            for x in samples:
                low, high = _answer(median_ci, x)
                held.append(low <= median <= high)
            package = median_ci_coverage(
                draw, median, n=sizes.coverage_n, trials=sizes.coverage_trials, seed=seed
            )
            rows.append(
                {"errors": name, "your coverage": float(np.mean(held)), "package's": package}
            )
        return pd.DataFrame(rows).set_index("errors")

    return _run(experiment)
