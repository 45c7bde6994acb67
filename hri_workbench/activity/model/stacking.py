"""Stacking: the first-stage fits of the model and their held-out (cross-fitted) posteriors.

The structured SVM is trained on *held-out* posteriors — each training frame's φ₁, φ₂ come from
SVMs that did not see its sequence (:func:`cross_fit`) — so that the second stage does not
learn the weights of overfit first-stage outputs that test frames never have. The thesis does
not say how it did this; the SVMs used at test time are refitted on all the data.

The ``fit_*`` stages are module-level functions of their inputs alone so that
``GroupActivityModel(memory=...)`` can cache them (joblib), as scikit-learn's
``Pipeline(memory=...)`` caches its transformers.
"""

from __future__ import annotations

import numpy as np
from sklearn.base import clone
from sklearn.model_selection import GroupKFold

from ..pairwise import PoseActivityWords

__all__ = [
    "cross_fit",
    "fit_pair_mapping",
    "fit_pose_mapping",
    "fit_single_mapping",
    "fit_words",
    "posteriors",
]


def posteriors(clf, X, n_classes):
    """Posteriors of a fitted classifier laid out over all ``n_classes`` (zeros if unseen)."""
    out = np.zeros((len(X), n_classes))
    if len(X):
        out[:, clf.classes_.astype(int)] = clf.predict_proba(X)
    return out


def cross_fit(estimator, X, y, groups, n_classes, n_folds, fitted=None, require=None):
    """Held-out posteriors: each row predicted by a clone not trained on its group.

    A fold whose training part lacks one of the ``require`` labels (default ``y``; for the
    joint pose-activity classes, the activities) that the data hold would give its held-out
    rows posteriors that can never name it, and the structured SVM would learn that a high
    posterior means "not this activity" (seen with 3 training videos, one activity each).
    Such a fold's rows get the posteriors of ``fitted`` (the classifier trained on all the
    data; in-sample, so optimistic, but not misleading) when it is given.
    """
    n_groups = len(np.unique(groups))
    if n_groups < 2:
        raise ValueError("cross-fitting needs at least two sequences (or frames) in the data")
    out = np.zeros((len(X), n_classes))
    require = np.asarray(y if require is None else require)
    classes = np.unique(require)
    for train, test in GroupKFold(n_splits=min(n_folds, n_groups)).split(X, y, groups):
        if fitted is not None and len(np.unique(require[train])) < len(classes):
            out[test] = posteriors(fitted, X[test], n_classes)
            continue
        out[test] = posteriors(clone(estimator).fit(X[train], y[train]), X[test], n_classes)
    return out


def fit_single_mapping(svm, hog, traj, joint, act, groups, n_joint, n_folds):
    """φ1's SVMs on all the data, and the training persons' cross-fitted φ1 (I, 2 · n_joint)."""
    hog_svm = clone(svm).fit(hog, joint)
    traj_svm = clone(svm).fit(traj, joint)
    phi1 = np.hstack(
        [
            cross_fit(svm, hog, joint, groups, n_joint, n_folds, hog_svm, act),
            cross_fit(svm, traj, joint, groups, n_joint, n_folds, traj_svm, act),
        ]
    )
    return hog_svm, traj_svm, phi1


def fit_words(n_words, lambda1, lambda2, seed, descriptors):
    """Pose-activity words of the training pairs' descriptors (cached like the SVMs)."""
    return PoseActivityWords(n_words, lambda1, lambda2, seed).fit(descriptors)


def fit_pair_mapping(svm, feats, words, groups, activity, n_words, n_folds):
    """φ2's SVM on the clustered pairs and their cross-fitted word posteriors."""
    pair_svm = clone(svm).fit(feats, words)
    held_out = cross_fit(svm, feats, words, groups, n_words, n_folds, pair_svm, activity)
    return pair_svm, held_out


def fit_pose_mapping(svm, hog, pose, groups, n_poses, n_folds):
    """The static pairwise variant's pose SVM and its cross-fitted pose posteriors."""
    return clone(svm).fit(hog, pose), cross_fit(svm, hog, pose, groups, n_poses, n_folds)
