"""Cross-fitted first-stage posteriors (hri_workbench.activity.model.stacking)."""

from __future__ import annotations

import numpy as np

from hri_workbench.activity.model.calibrated_svm import CalibratedLinearSVM
from hri_workbench.activity.model.stacking import cross_fit, posteriors


def test_cross_fitting_falls_back_when_a_fold_cannot_see_an_activity():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(60, 4))
    y = np.repeat([0, 1, 2], 20)
    X[np.arange(60), y] += 8.0  # class k stands out in feature k
    svm = CalibratedLinearSVM(random_state=0)
    full = svm.fit(X, y)
    # one activity per group (video): every fold misses the activity of its held-out group
    alone = cross_fit(svm, X, y, y.copy(), 3, 3, fitted=full)
    np.testing.assert_allclose(alone, posteriors(full, X, 3))
    assert (alone.argmax(axis=1) == y).mean() > 0.9
    # without the fallback the held-out posteriors never name the held-out activity
    blind = cross_fit(svm, X, y, y.copy(), 3, 3)
    assert (blind.argmax(axis=1) == y).mean() == 0.0
    # mixed groups: every fold sees every activity, so no fold falls back
    groups = np.tile([0, 1, 2], 20)
    np.testing.assert_array_equal(
        cross_fit(svm, X, y, groups, 3, 3, fitted=full), cross_fit(svm, X, y, groups, 3, 3)
    )
