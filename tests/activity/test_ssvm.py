"""Structured SVM by block-coordinate Frank-Wolfe (hri_workbench.activity.ssvm): eq. 2.8."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.activity import energy as E
from hri_workbench.activity.ssvm import StructuredSVM


class AgreementProblem:
    """Toy frames: noisy unary one-hots plus a constant pair feature (an agreement bonus)."""

    n_labels, i_max = 3, 3

    def joint_feature(self, x, y):
        return E.joint_feature(x["phi1"], x["phi2"], y, self.n_labels, self.i_max)

    def _infer(self, x, w, truth):
        pots = E.potentials(w, x["phi1"], x["phi2"], self.n_labels, self.i_max)
        return E.infer_exact(*pots, truth=truth)[0]

    def loss_augmented(self, x, y, w):
        return self._infer(x, w, y)

    def inference(self, x, w):
        return self._infer(x, w, None)


def agreement_data(rng, n_frames=40, n=5, m=3):
    """Frames where everyone does one activity but up to two persons' unary features show
    another: separable by agreement (the plurality label is always right)."""
    X, Y = [], []
    for _ in range(n_frames):
        y = np.full(n, rng.integers(0, m))
        seen = y.copy()
        wrong = rng.permutation(n)[: rng.integers(0, 3)]
        seen[wrong] = (y[wrong] + rng.integers(1, m, len(wrong))) % m
        phi1 = np.eye(m)[seen] + 0.05 * rng.random((n, m))
        phi2 = np.ones((n, n, 1)) - np.eye(n)[:, :, None]
        X.append({"phi1": phi1, "phi2": phi2})
        Y.append(y)
    return X, Y


def test_ssvm_optimises_eq_2_8_and_separates_an_agreement_problem():
    rng = np.random.default_rng(11)
    X, Y = agreement_data(rng)
    ssvm = StructuredSVM(AgreementProblem(), C=1.0, max_iter=60, tol=1e-4, random_state=0)
    ssvm.fit(X, Y)
    # BCFW ascends the dual: never decreasing; the primal stays above it (weak duality) and
    # the duality gap, the bound on the primal's suboptimality, shrinks
    assert np.all(np.diff(ssvm.dual_objective_) >= -1e-9)
    assert np.all(ssvm.objective_ >= ssvm.dual_objective_ - 1e-9)
    np.testing.assert_allclose(ssvm.gap_, ssvm.objective_ - ssvm.dual_objective_)
    assert ssvm.objective_[-1] < 0.2 * ssvm.objective_[0]
    assert ssvm.gap_[-1] < 0.1 * ssvm.gap_[0]
    truth = np.concatenate(Y)
    error = np.mean(np.concatenate(ssvm.predict(X)) != truth)
    unary_error = np.mean(np.concatenate([x["phi1"].argmax(1) for x in X]) != truth)
    assert unary_error > 0.1  # the unary features alone mislabel some persons
    assert error <= 0.01
    # predict maximises the energy that decision_function gives (exact inference here)
    best = ssvm.decision_function(X, ssvm.predict(X))
    assert np.all(best >= ssvm.decision_function(X, Y) - 1e-9)
    rivals = [np.roll(y, 1) for y in ssvm.predict(X)]
    assert np.all(best >= ssvm.decision_function(X, rivals) - 1e-9)


def test_ssvm_accepts_examples_that_carry_their_callables():
    rng = np.random.default_rng(12)
    X, Y = agreement_data(rng, n_frames=20)
    problem = AgreementProblem()
    examples = [
        {
            "joint_feature": lambda y, x=x: problem.joint_feature(x, y),
            "loss_augmented": lambda y, w, x=x: problem.loss_augmented(x, y, w),
            "inference": lambda w, x=x: problem.inference(x, w),
        }
        for x in X
    ]
    a = StructuredSVM(C=10.0, max_iter=10, random_state=0).fit(examples, Y)
    b = StructuredSVM(problem, C=10.0, max_iter=10, random_state=0).fit(X, Y)
    np.testing.assert_allclose(a.w_, b.w_)
    with pytest.raises(ValueError, match="2 labels"):
        StructuredSVM(problem).fit(X[:3], Y[:2])


def test_follows_the_estimator_api(check_estimator_api):
    # fit takes structured examples and a problem object, not an array X: the data-free checks
    check_estimator_api(StructuredSVM(AgreementProblem()))
    check_estimator_api(StructuredSVM())


def test_c_must_be_positive():
    X, Y = agreement_data(np.random.default_rng(0), n_frames=3)
    with pytest.raises(ValueError, match=r"C must be a real number in \(0, inf\), got 0"):
        StructuredSVM(AgreementProblem(), C=0).fit(X, Y)
