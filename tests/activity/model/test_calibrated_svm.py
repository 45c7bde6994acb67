"""The calibrated linear SVM of φ1 and φ2 (hri_workbench.activity.model.calibrated_svm)."""

from __future__ import annotations

import numpy as np
from sklearn.utils.estimator_checks import parametrize_with_checks

from hri_workbench.activity.model.calibrated_svm import CalibratedLinearSVM


def test_calibrated_svm_posteriors_and_standardisation():
    rng = np.random.default_rng(0)
    y = np.repeat([0, 1, 2], [60, 15, 6])  # imbalanced
    X = rng.normal(size=(len(y), 5))
    X[np.arange(len(y)), y] += 3.0
    svm = CalibratedLinearSVM(random_state=0).fit(X, y)
    proba = svm.predict_proba(X)
    np.testing.assert_allclose(proba.sum(axis=1), 1.0)
    np.testing.assert_array_equal(svm.predict(X), svm.classes_[proba.argmax(axis=1)])
    assert svm.scaler_ is None and (svm.predict(X) == y).mean() > 0.9
    # a feature in other units: standardising puts it back on the others' scale
    Xs = X * [1e-3, 1, 1, 1, 1]
    scaled = CalibratedLinearSVM(standardize=True, random_state=0).fit(Xs, y)
    assert scaled.scaler_ is not None
    assert (scaled.predict(Xs)[y == 0] == 0).mean() > 0.8
    # one class: constant posteriors
    one = CalibratedLinearSVM().fit(X[:10], np.zeros(10, int))
    np.testing.assert_array_equal(one.predict_proba(X[:3]), np.ones((3, 1)))


def test_calibrated_svm_labels_with_a_gap_calibrate_like_their_indices():
    # a pose absent from the training data leaves a gap in the integer labels; scikit-learn's
    # temperature scaling then read past its logits and gave posteriors that changed per fit
    rng = np.random.default_rng(1)
    codes = np.repeat([0, 1, 2, 3], [12, 4, 9, 5])
    X = rng.normal(size=(len(codes), 6))
    X[np.arange(len(codes)), codes] += 1.5
    gappy = np.array([0, 2, 5, 7])[codes]
    dense = CalibratedLinearSVM(random_state=3).fit(X, codes).predict_proba(X)
    for _ in range(3):
        svm = CalibratedLinearSVM(random_state=3).fit(X, gappy)
        np.testing.assert_array_equal(svm.classes_, [0, 2, 5, 7])
        np.testing.assert_array_equal(svm.predict_proba(X), dense)


@parametrize_with_checks([CalibratedLinearSVM(random_state=0)])
def test_scikit_learn_estimator_checks(estimator, check):
    check(estimator)
