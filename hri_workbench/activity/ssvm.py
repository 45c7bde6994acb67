r"""Structured SVM learning of the energy's weights, eq. 2.8 — block-coordinate Frank-Wolfe.

Thesis §2.5 learns :math:`\mathbf w` of eq. 2.7 with a margin-rescaled structured SVM (its ref.
[121], pystruct):

.. math::
    \mathbf w^* = \arg\min_{\mathbf w} \tfrac12 \|\mathbf w\|^2
        + C \sum_{n=1}^N H_n(\mathbf w),
    \quad H_n(\mathbf w) = \max_{\mathbf A} \mathbf w^\top
        \phi(\tilde{\mathbf X}^{(n)}, \tilde{\mathbf Y}^{(n)}, \mathbf A)
      - \mathbf w^\top \phi(\dots, \tilde{\mathbf A}^{(n)})
      + \Delta(\tilde{\mathbf A}^{(n)}, \mathbf A).

pystruct does not install on Python 3.11, so the solver is written here: the block-coordinate
Frank-Wolfe algorithm with exact line search of Lacoste-Julien, Jaggi, Schmidt & Pletscher,
"Block-Coordinate Frank-Wolfe Optimization for Structural SVMs", ICML 2013 (their Algorithm 3).
It works on the dual of the n-slack problem: each pass visits the examples in random order, calls
the loss-augmented oracle once per example and moves that example's block of dual variables
toward the oracle's corner with the step that maximises the dual. The dual objective therefore
never decreases, and the Frank-Wolfe duality gap (primal minus dual; it needs one more oracle pass)
bounds the primal suboptimality of the current :math:`\mathbf w`, which gives a stopping rule.
With the paper's :math:`\lambda = 1 / (C N)` its objective is the one above divided by
:math:`C N`; the objectives stored here are in the thesis's scaling (eq. 2.8).
With an approximate oracle (ICM for large groups, :func:`~hri_workbench.activity.energy.infer`)
the primal objective, hence the gap, can be underestimated.

A *problem* gives the model's structure: ``joint_feature(x, y)`` (:math:`\phi`),
``loss_augmented(x, y, w)`` (:math:`\arg\max_{\mathbf A} \mathbf w^\top \phi + \Delta`),
``inference(x, w)`` (for :meth:`StructuredSVM.predict`) and optionally ``loss(y, y_hat)``
(default: the unnormalised Hamming loss of §2.5). Without a problem object, each example may be a
mapping holding these callables (:class:`CallableProblem`).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.utils import check_random_state

from ..validation import check_real

__all__ = ["CallableProblem", "StructuredSVM", "hamming"]


def hamming(y, y_hat) -> float:
    r"""Unnormalised Hamming loss :math:`\sum_i \mathbb 1(y_i \neq \hat y_i)` (thesis §2.5)."""
    return float(np.sum(np.asarray(y) != np.asarray(y_hat)))


class CallableProblem:
    """Problem whose examples carry their own callables.

    Each example ``x`` is a mapping with ``"joint_feature"`` (``y -> ndarray``),
    ``"loss_augmented"`` (``(y, w) -> y_hat``), optionally ``"inference"`` (``w -> y_hat``) and
    ``"loss"`` (``(y, y_hat) -> float``).
    """

    @staticmethod
    def _get(x, key):
        if not isinstance(x, Mapping) or key not in x:
            raise ValueError(f"without a problem, each example must be a mapping with {key!r}")
        return x[key]

    def joint_feature(self, x, y):
        """The example's ``joint_feature(y)``."""
        return self._get(x, "joint_feature")(y)

    def loss_augmented(self, x, y, w):
        """The example's ``loss_augmented(y, w)``."""
        return self._get(x, "loss_augmented")(y, w)

    def inference(self, x, w):
        """The example's ``inference(w)``."""
        return self._get(x, "inference")(w)

    def loss(self, x, y, y_hat):
        """The example's ``loss(y, y_hat)``, else the Hamming loss."""
        return x["loss"](y, y_hat) if "loss" in x else hamming(y, y_hat)


class StructuredSVM(BaseEstimator):
    """Margin-rescaled n-slack structured SVM (eq. 2.8) trained by block-coordinate Frank-Wolfe.

    Parameters
    ----------
    problem : object or None
        Supplies ``joint_feature(x, y)``, ``loss_augmented(x, y, w)``, ``inference(x, w)`` and
        optionally ``loss(y, y_hat)`` (module docstring); None: :class:`CallableProblem`.
    C : float, default 1.0
        Weight of the slack sum in eq. 2.8.
    max_iter : int, default 100
        Maximum number of passes over the examples.
    tol : float, default 1e-3
        Stop when the duality gap is at most ``tol`` times the primal objective.
    gap_every : int, default 1
        Compute the primal objective and the duality gap (one extra oracle pass) every this many
        passes, and after the last.
    random_state : int, RandomState or None
        Order in which the examples are visited.

    Attributes
    ----------
    w_ : ndarray
        Learned weights.
    objective_ : ndarray
        Primal objective of eq. 2.8 at ``w`` after each checked pass (not monotone in BCFW).
    dual_objective_ : ndarray
        Dual objective after each checked pass, never decreasing (the quantity BCFW ascends), a
        lower bound of the optimum of eq. 2.8.
    gap_ : ndarray
        Duality gap ``objective_ - dual_objective_`` (>= 0 with exact loss-augmented inference).
    passes_ : ndarray of int
        The passes (1-based) at which these were recorded.
    n_iter_ : int
        Passes run.

    References
    ----------
    Lacoste-Julien, Jaggi, Schmidt, Pletscher, ICML 2013, Algorithm 3 (BCFW with line search).
    """

    def __init__(self, problem=None, C=1.0, max_iter=100, tol=1e-3, gap_every=1, random_state=None):
        self.problem = problem
        self.C = C
        self.max_iter = max_iter
        self.tol = tol
        self.gap_every = gap_every
        self.random_state = random_state

    def _problem(self):
        return CallableProblem() if self.problem is None else self.problem

    def _loss(self, problem, x, y, y_hat):
        if isinstance(problem, CallableProblem):
            return problem.loss(x, y, y_hat)
        if hasattr(problem, "loss"):
            return float(problem.loss(y, y_hat))
        return hamming(y, y_hat)

    def fit(self, X, Y):
        """Learn ``w_`` from examples ``X`` and their true labels ``Y`` (equal-length sequences)."""
        X, Y = list(X), list(Y)
        if len(X) != len(Y):
            raise ValueError(f"X has {len(X)} examples but Y has {len(Y)} labels")
        if not X:
            raise ValueError("fit needs at least one example")
        check_real(self.C, "C", low=0.0, low_open=True)
        problem = self._problem()
        rng = check_random_state(self.random_state)
        n = len(X)
        psi_true = np.stack(
            [np.asarray(problem.joint_feature(x, y), float) for x, y in zip(X, Y, strict=True)]
        )
        d = psi_true.shape[1]
        lam = 1.0 / (self.C * n)
        scale = self.C * n  # BCFW objective * C N = objective of eq. 2.8
        w = np.zeros(d)
        w_blocks = np.zeros((n, d))
        loss_blocks = np.zeros(n)
        ell = 0.0
        objective, dual, gap, passes = [], [], [], []
        self.n_iter_ = 0
        for k in range(self.max_iter):
            for i in rng.permutation(n):
                y_hat = problem.loss_augmented(X[i], Y[i], w)
                psi = psi_true[i] - np.asarray(problem.joint_feature(X[i], y_hat), float)
                w_s = psi / (lam * n)
                ell_s = self._loss(problem, X[i], Y[i], y_hat) / n
                diff = w_blocks[i] - w_s
                denom = lam * float(diff @ diff)
                numer = lam * float(diff @ w) - loss_blocks[i] + ell_s
                if denom > 0:
                    step = min(max(numer / denom, 0.0), 1.0)
                else:
                    step = 1.0 if numer > 0 else 0.0
                new_block = (1.0 - step) * w_blocks[i] + step * w_s
                new_loss = (1.0 - step) * loss_blocks[i] + step * ell_s
                w += new_block - w_blocks[i]
                ell += new_loss - loss_blocks[i]
                w_blocks[i] = new_block
                loss_blocks[i] = new_loss
            self.n_iter_ = k + 1
            last = k == self.max_iter - 1
            if (k + 1) % self.gap_every and not last:
                continue
            primal = self._primal(problem, X, Y, psi_true, w, lam)
            dual_value = -0.5 * lam * float(w @ w) + ell
            objective.append(scale * primal)
            dual.append(scale * dual_value)
            gap.append(scale * (primal - dual_value))
            passes.append(k + 1)
            if gap[-1] <= self.tol * max(objective[-1], np.finfo(float).tiny):
                break
        self.w_ = w
        self.objective_ = np.array(objective)
        self.dual_objective_ = np.array(dual)
        self.gap_ = np.array(gap)
        self.passes_ = np.array(passes)
        return self

    def _primal(self, problem, X, Y, psi_true, w, lam):
        hinge = 0.0
        for i, (x, y) in enumerate(zip(X, Y, strict=True)):
            y_hat = problem.loss_augmented(x, y, w)
            margin = self._loss(problem, x, y, y_hat) - float(
                w @ (psi_true[i] - np.asarray(problem.joint_feature(x, y_hat), float))
            )
            hinge += max(margin, 0.0)  # the truth itself scores 0: H_n >= 0
        return 0.5 * lam * float(w @ w) + hinge / len(X)

    def decision_function(self, X, Y):
        r"""Energies :math:`\mathbf w^\top \phi(x, y)` of given labellings."""
        problem = self._problem()
        return np.array(
            [float(self.w_ @ problem.joint_feature(x, y)) for x, y in zip(X, Y, strict=True)]
        )

    def predict(self, X):
        r""":math:`\arg\max_y \mathbf w^\top \phi(x, y)` for each example (``inference``)."""
        if not hasattr(self, "w_"):
            raise ValueError("this StructuredSVM is not fitted yet; call fit first")
        problem = self._problem()
        return [problem.inference(x, self.w_) for x in X]
