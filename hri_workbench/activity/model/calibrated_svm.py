"""The linear SVMs of the mappings φ₁ and φ₂: calibrated posteriors on oversampled data (§2.7).

Class imbalance (§2.7): the SVMs' training data are oversampled with SMOTE (imbalanced-learn;
the thesis's ref. [20]), and the class weights balance what the oversampling leaves.
"""

from __future__ import annotations

import warnings

import numpy as np
from imblearn.over_sampling import SMOTE, RandomOverSampler
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.calibration import CalibratedClassifierCV
from sklearn.exceptions import ConvergenceWarning
from sklearn.preprocessing import StandardScaler
from sklearn.svm import LinearSVC
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted, validate_data

from ...validation import check_choice

__all__ = ["CalibratedLinearSVM"]

# many joint pose-activity classes with few samples each look like regression targets to
# scikit-learn's and imbalanced-learn's checks of the labels; they are classes
_MANY_CLASSES = "The number of unique classes"


class CalibratedLinearSVM(ClassifierMixin, BaseEstimator):
    """Linear SVM with calibrated posteriors, trained on SMOTE-oversampled data (§2.7).

    Optionally standardises the features, oversamples the classes smaller than the mean class
    size up to it (SMOTE's convex combinations, §2.7, with as many neighbours as the smallest
    class allows; random duplication for a class of one sample) and fits
    ``CalibratedClassifierCV(LinearSVC(class_weight="balanced"), method=calibration)``: the
    class weights balance what the oversampling leaves (balancing by oversampling alone
    multiplied the 3 000 clustered pairs of class data into 18 570 samples). The default
    calibration is temperature scaling (one parameter for all classes, fast with the 40 joint
    pose-activity classes); ``"sigmoid"`` gives Platt's one-vs-rest scaling. A single class
    gives constant posteriors.

    Parameters
    ----------
    C : float, default 1.0
        The SVM's C (scikit-learn's default; the thesis gives none).
    calibration : {"temperature", "sigmoid", "isotonic"}
    calibration_cv : int, default 3
    standardize : bool, default False
        Standardise the features first. Off for HOG (L2-Hys blocks) and improved Fisher vectors
        (power- and L2-normalised), which linear SVMs take as they are: standardising them
        gives every near-constant Fisher-vector coordinate unit variance, and on class data
        (689 persons, 2 176 dimensions) liblinear then needed 116-460 s per fit instead of 1-2 s
        and lost accuracy (58 -> 55 % on the held-out activities). On for features in mixed
        units (the static pairwise variant's metres and cosines).
    oversample : bool, default True
        SMOTE the classes smaller than the mean class size up to it.
    random_state : int or None

    Attributes
    ----------
    classes_ : ndarray
        The training labels, sorted.
    scaler_ : StandardScaler or None
    model_ : CalibratedClassifierCV or None
        None when the training data hold one class.
    n_features_in_ : int
    """

    def __init__(
        self,
        C=1.0,
        calibration="temperature",
        calibration_cv=3,
        standardize=False,
        oversample=True,
        random_state=None,
    ):
        self.C = C
        self.calibration = calibration
        self.calibration_cv = calibration_cv
        self.standardize = standardize
        self.oversample = oversample
        self.random_state = random_state

    def _scale(self, X):
        return self.scaler_.transform(X) if self.scaler_ is not None else X

    def _oversampled(self, X, y):
        """SMOTE (random duplication for a class of one) up to the mean class size."""
        counts = np.bincount(y)
        target = int(np.ceil(counts.mean()))
        strategy = {c: max(int(n), target) for c, n in enumerate(counts)}
        smallest = counts.min()
        sampler = (
            SMOTE(
                sampling_strategy=strategy,
                k_neighbors=min(5, smallest - 1),
                random_state=self.random_state,
            )
            if smallest >= 2
            else RandomOverSampler(sampling_strategy=strategy, random_state=self.random_state)
        )
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=_MANY_CLASSES)
            return sampler.fit_resample(X, y)

    def _calibrated(self, X, y) -> CalibratedClassifierCV:
        """The calibrated SVM fitted on (X, y), Platt's sigmoids where temperature fails."""
        smallest = np.bincount(y).min()
        # dual coordinate descent, capped at liblinear's default 1000 passes (on the oversampled
        # pairs of class data, 18 570 x 2 176: 22 s against the primal solver's 101 s)
        svm = LinearSVC(
            C=self.C,
            class_weight="balanced",
            dual=True,
            max_iter=1000,
            random_state=self.random_state,
        )
        cv = max(2, min(self.calibration_cv, smallest))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            try:
                return CalibratedClassifierCV(svm, method=self.calibration, cv=cv).fit(X, y)
            except RuntimeError:
                if self.calibration != "temperature":
                    raise
                # temperature scaling's scalar search can fail on (nearly) separable folds;
                # Platt's per-class sigmoids do not
                return CalibratedClassifierCV(svm, method="sigmoid", cv=cv).fit(X, y)

    def fit(self, X, y):
        """Fit the scaler, oversample and fit the calibrated SVM.

        Parameters
        ----------
        X : array (n_samples, n_features)
        y : array (n_samples,)
            Class labels (any sortable values).

        Returns
        -------
        self
        """
        check_choice(self.calibration, "calibration", ("temperature", "sigmoid", "isotonic"))
        X, y = validate_data(self, X, y, dtype=np.float64)
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=_MANY_CLASSES)
            check_classification_targets(y)
        self.classes_, y = np.unique(y, return_inverse=True)
        # fitted on the class indices 0..n-1: scikit-learn 1.9's temperature scaling encodes
        # only string labels and reads past its logits for integer labels with a gap (a pose
        # absent from the training data), which made the posteriors differ from run to run
        self.scaler_ = StandardScaler().fit(X) if self.standardize else None
        if len(self.classes_) < 2:
            self.model_ = None
            return self
        X = self._scale(X)
        if self.oversample:
            X, y = self._oversampled(X, y)
        self.model_ = self._calibrated(X, y)
        return self

    def predict_proba(self, X):
        """Posteriors (n_samples, n_classes), columns in the order of ``classes_``."""
        check_is_fitted(self, "classes_")
        X = validate_data(self, X, dtype=np.float64, reset=False)
        if self.model_ is None:
            return np.ones((len(X), 1))
        return self.model_.predict_proba(self._scale(X))

    def predict(self, X):
        """The most probable class of each sample."""
        proba = self.predict_proba(X)  # checks that the model is fitted
        return self.classes_[np.argmax(proba, axis=1)]
