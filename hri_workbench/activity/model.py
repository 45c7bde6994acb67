"""Group-activity recognition with single- and two-person descriptors — thesis chapter 2.

:class:`GroupActivityModel` is the pipeline of Fig. 2.1 on precomputed features:

1. *Single-person mapping* :math:`\\phi_1` (§2.3, §2.6): two linear SVMs, one on HOG and one on
   trajectory features, calibrated into posteriors :math:`P(b_i = \\pi_q, a_i = l_m \\mid
   \\mathbf x_i)` of the joint (pose, activity) classes; :math:`\\phi_1` concatenates the two.
2. *Two-person mapping* :math:`\\phi_2` (§2.4): interaction descriptors :math:`\\tilde{\\mathbf
   p}_{ij}` of the training pairs (ground positions from the boxes, the labelled poses and
   activities) are clustered into pose-activity words :math:`\\tilde\\xi_{ij}`
   (:class:`~hri_workbench.activity.pairwise.PoseActivityWords`); a calibrated linear SVM on the
   pairwise features :math:`\\mathbf y_{ij}` then gives :math:`\\phi_2(\\mathbf y_{ij}) =
   (P(\\xi_{ij} = k \\mid \\mathbf y_{ij}))_k` (eq. 2.4). Poses are never needed at test time.
3. *Energy and learning* (§2.3, §2.5): :math:`\\mathbf w` of eq. 2.7 by a structured SVM (eq. 2.8,
   :class:`~hri_workbench.activity.ssvm.StructuredSVM`), labels by eq. 2.1
   (:func:`~hri_workbench.activity.energy.infer`).

Class imbalance (§2.7): the SVMs' training data are oversampled with SMOTE (imbalanced-learn;
the thesis's ref. [20]); the structured examples that contain a minority activity are copied
with Gaussian noise added to their :math:`\\phi_1, \\phi_2`.

Stacking: the structured SVM is trained on *held-out* (cross-fitted) posteriors — each training
frame's :math:`\\phi_1, \\phi_2` come from SVMs that did not see its sequence — so that the second
stage does not learn the weights of overfit first-stage outputs that test frames never have. The
thesis does not say how it did this; the SVMs used at test time are refitted on all the data.

A scene is one frame's persons, a dict with ``x_hog`` (I, Dh), ``x_traj`` (I, Dt), ``y``
(I, I, Dy) pairwise trajectory features (None allowed when not used), ``boxes`` (I, 4),
``camera`` (dict), ``pose`` (I,) and ``activity`` (I,) labels (training only), ``sequence``
(str) and ``frame`` (int).
"""

from __future__ import annotations

import time
import warnings

import numpy as np
from imblearn.over_sampling import SMOTE, RandomOverSampler
from sklearn.base import BaseEstimator, ClassifierMixin, clone
from sklearn.calibration import CalibratedClassifierCV
from sklearn.exceptions import ConvergenceWarning
from sklearn.metrics import balanced_accuracy_score
from sklearn.model_selection import GroupKFold
from sklearn.preprocessing import StandardScaler
from sklearn.svm import LinearSVC
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_memory

from .energy import infer, joint_feature, potentials
from .pairwise import (
    LAMBDA1,
    LAMBDA2,
    PoseActivityWords,
    ground_positions,
    interaction_descriptor,
    pose_heading,
)
from .ssvm import StructuredSVM

__all__ = [
    "VARIANTS",
    "CalibratedLinearSVM",
    "GroupActivityModel",
    "causal_mode_filter",
    "static_pair_features",
]

VARIANTS = {
    "single": "Single person: only the individual terms are used, namely the first double sum of "
    "(2.2)",
    "static_pairwise": "Static pairwise: HOG features and a linear SVM estimate person poses, an "
    "interaction descriptor p_ij is deduced and a second SVM estimates the word posteriors; only "
    "one frame is used to extract the pairwise features",
    "no_regularisation": "Without regularization: the regularization term in (2.2) is omitted",
    "full": "Full model: the full model, as proposed",
    "threshold_4m": "4 meter threshold: the full model where only person pairs whose distance is "
    "less than 4 meters are summed up in (2.3)",
    "temporal_smoothing": "Temporal smoothing: a median filter on the full model's output; only "
    "the past predictions within a 12-frame window are used",
}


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

    def fit(self, X, y):
        X = np.asarray(X, dtype=float)
        self.classes_, y = np.unique(np.asarray(y), return_inverse=True)
        # fitted on the class indices 0..n-1: scikit-learn 1.9's temperature scaling encodes
        # only string labels and reads past its logits for integer labels with a gap (a pose
        # absent from the training data), which made the posteriors differ from run to run
        self.scaler_ = StandardScaler().fit(X) if self.standardize else None
        if len(self.classes_) < 2:
            self.model_ = None
            return self
        Xs = self._scale(X)
        if self.oversample:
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
                # many joint pose-activity classes with few samples each look like regression
                # targets to imbalanced-learn's check; they are classes
                warnings.filterwarnings("ignore", message="The number of unique classes")
                Xs, y = sampler.fit_resample(Xs, y)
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
                self.model_ = CalibratedClassifierCV(svm, method=self.calibration, cv=cv)
                self.model_.fit(Xs, y)
            except RuntimeError:
                if self.calibration != "temperature":
                    raise
                # temperature scaling's scalar search can fail on (nearly) separable folds;
                # Platt's per-class sigmoids do not
                self.model_ = CalibratedClassifierCV(svm, method="sigmoid", cv=cv)
                self.model_.fit(Xs, y)
        return self

    def predict_proba(self, X):
        X = np.asarray(X, dtype=float)
        if self.model_ is None:
            return np.ones((len(X), 1))
        return self.model_.predict_proba(self._scale(X))

    def predict(self, X):
        return self.classes_[np.argmax(self.predict_proba(X), axis=1)]


def _posteriors(clf, X, n_classes):
    """Posteriors of a fitted classifier laid out over all ``n_classes`` (zeros if unseen)."""
    out = np.zeros((len(X), n_classes))
    if len(X):
        out[:, clf.classes_.astype(int)] = clf.predict_proba(X)
    return out


def _cross_fit(estimator, X, y, groups, n_classes, n_folds, fitted=None, require=None):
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
            out[test] = _posteriors(fitted, X[test], n_classes)
            continue
        out[test] = _posteriors(clone(estimator).fit(X[train], y[train]), X[test], n_classes)
    return out


def _fit_single_mapping(svm, hog, traj, joint, act, groups, n_joint, n_folds):
    """φ1's SVMs on all the data and the cross-fitted posteriors (I, 2 · n_joint) of the
    training persons (module-level so that ``GroupActivityModel(memory=...)`` can cache it)."""
    hog_svm = clone(svm).fit(hog, joint)
    traj_svm = clone(svm).fit(traj, joint)
    phi1 = np.hstack(
        [
            _cross_fit(svm, hog, joint, groups, n_joint, n_folds, hog_svm, act),
            _cross_fit(svm, traj, joint, groups, n_joint, n_folds, traj_svm, act),
        ]
    )
    return hog_svm, traj_svm, phi1


def _fit_words(n_words, lambda1, lambda2, seed, descriptors):
    """Pose-activity words of the training pairs' descriptors (cached like the SVMs)."""
    return PoseActivityWords(n_words, lambda1, lambda2, seed).fit(descriptors)


def _fit_pair_mapping(svm, feats, words, groups, activity, n_words, n_folds):
    """φ2's SVM on the clustered pairs and their cross-fitted word posteriors."""
    pair_svm = clone(svm).fit(feats, words)
    held_out = _cross_fit(svm, feats, words, groups, n_words, n_folds, pair_svm, activity)
    return pair_svm, held_out


def _fit_pose_mapping(svm, hog, pose, groups, n_poses, n_folds):
    """The static pairwise variant's pose SVM and its cross-fitted pose posteriors."""
    return clone(svm).fit(hog, pose), _cross_fit(svm, hog, pose, groups, n_poses, n_folds)


def static_pair_features(descriptors) -> np.ndarray:
    """Features of the static pairwise variant from descriptor geometry (d, θ_i, θ_j) (§2.7.1).

    ``[d, cos θ_i, sin θ_i, cos θ_j, sin θ_j, cos(θ_i ± θ_j), sin(θ_i ± θ_j)]``: the angles enter
    through their first- and second-order Fourier terms, so that a linear SVM can separate
    relative poses such as *facing each other* or *side by side*. NaN geometry gives zeros.
    """
    desc = np.asarray(descriptors, dtype=float)
    d, ti, tj = desc[..., 0], desc[..., 1], desc[..., 2]
    first = [np.cos(ti), np.sin(ti), np.cos(tj), np.sin(tj)]
    second = [np.cos(ti - tj), np.sin(ti - tj), np.cos(ti + tj), np.sin(ti + tj)]
    feats = np.stack([d, *first, *second], axis=-1)
    return np.nan_to_num(feats, nan=0.0)


def causal_mode_filter(sequences, frames, predictions, window=12):
    """Temporal smoothing of §2.7.1: causal median (mode) filter of frame-level labels.

    Each frame's label is the most frequent of its persons' predicted labels; each frame then
    takes the most frequent frame label among the frames of its sequence in
    ``(frame - window, frame]`` (its past within a ``window``-frame window, itself included; ties
    go to the most recent of the tied labels), for all its persons. The thesis applies it on
    datasets A' and B only, where all the persons of a frame share one activity, since persons
    are not tracked.

    Parameters
    ----------
    sequences : sequence of str
        Sequence of each scene.
    frames : sequence of int
        Frame number of each scene.
    predictions : list of (I,) int arrays
    window : int, default 12

    Returns
    -------
    list of (I,) int arrays
    """
    sequences = np.array([str(s) for s in sequences])
    frames = np.asarray(frames, dtype=int)
    if not len(sequences) == len(frames) == len(predictions):
        raise ValueError(
            f"sequences ({len(sequences)}), frames ({len(frames)}) and predictions "
            f"({len(predictions)}) must have one entry per scene"
        )
    frame_label = np.array([np.bincount(np.asarray(p, int)).argmax() for p in predictions])
    out = list(predictions)
    for seq in np.unique(sequences):
        idx = np.flatnonzero(sequences == seq)
        for k in idx:
            past = idx[(frames[idx] <= frames[k]) & (frames[idx] > frames[k] - window)]
            past = past[np.argsort(frames[past], kind="stable")]
            votes = np.bincount(frame_label[past])
            tied = np.flatnonzero(votes == votes.max())
            recent = next(frame_label[j] for j in past[::-1] if frame_label[j] in tied)
            out[k] = np.full(len(predictions[k]), recent)
    return out


class _FrameProblem:
    """The structured problem of one frame for :class:`StructuredSVM` (eq. 2.7, 2.1, 2.8)."""

    def __init__(self, n_labels, i_max, regulariser, single_activity, seed):
        self.n_labels = n_labels
        self.i_max = i_max
        self.regulariser = regulariser
        self.single_activity = single_activity
        self.seed = seed

    def joint_feature(self, x, y):
        return joint_feature(
            x["phi1"], x["phi2"], y, self.n_labels, self.i_max, x["mask"], self.regulariser
        )

    def _infer(self, x, w, truth):
        pots = potentials(
            w, x["phi1"], x["phi2"], self.n_labels, self.i_max, x["mask"], self.regulariser
        )
        return infer(*pots, truth=truth, seed=self.seed, single_activity=self.single_activity)[0]

    def loss_augmented(self, x, y, w):
        return self._infer(x, w, np.asarray(y))

    def inference(self, x, w):
        return self._infer(x, w, None)


class GroupActivityModel(BaseEstimator):
    """Group-activity model of thesis chapter 2, in the variants of Table 2.1 (§2.7.1).

    Parameters
    ----------
    variant : str, default "full"
        One of :data:`VARIANTS`: ``"single"`` (only the individual terms of eq. 2.2),
        ``"static_pairwise"`` (word posteriors from a second SVM on the interaction geometry of
        HOG-estimated poses instead of the trajectory pairwise features), ``"no_regularisation"``
        (eq. 2.2 without :math:`\\Psi_3`), ``"full"``, ``"threshold_4m"`` (only pairs closer than
        ``distance_threshold`` summed in eq. 2.3) and ``"temporal_smoothing"`` (the full model,
        then a causal mode filter over the past ``smoothing_window`` frames of each sequence,
        applied to the frame-level label: the thesis uses it only on A' and B, where everyone
        in a frame has the same label, because persons are not tracked).
    n_words : int, default 30
        Pose-activity dictionary size K (§2.7: 30 for A, 12 for A' and B).
    C : float, default 1.0
        Structured SVM's C (eq. 2.8).
    lambda1, lambda2 : float
        Weights of eq. 2.5 (§2.7: 0.33, 0.25).
    distance_threshold : float, default 4.0
        Metres, for ``"threshold_4m"``.
    smoothing_window : int, default 12
        Frames, for ``"temporal_smoothing"``.
    n_activities : int or None
        M; default: largest training label + 1.
    n_poses : int, default 8
        Q (§2.7: eight poses).
    svm_C : float, default 1.0
        C of the linear SVMs of :math:`\\phi_1, \\phi_2` (:class:`CalibratedLinearSVM`).
    n_folds : int, default 3
        Folds (grouped by sequence) of the cross-fitted posteriors.
    max_word_pairs : int, default 3000
        At most this many training pairs are clustered (the affinity matrix is quadratic) and
        train the :math:`\\phi_2` SVM; a random subset when there are more.
    augment_noise : float, default 0.05
        Standard deviation of the Gaussian noise of the copied minority examples.
    augment_max_copies : int, default 3
        Most noisy copies of one structured example.
    single_activity : bool, default False
        Restrict inference to one activity per frame (the prior of §2.7.1 for dataset B).
    ssvm_max_iter, ssvm_tol, ssvm_gap_every : int, float, int
        Passes, relative duality-gap tolerance of the structured SVM and how often (in passes)
        the gap is computed (each check costs one more pass of loss-augmented inference).
    memory : None, str or joblib.Memory
        Cache of the first- and second-stage fits (the SVMs of φ1 and φ2, the words), as in
        scikit-learn's ``Pipeline(memory=...)``: the variants of Table 2.1 trained on the same
        scenes share their φ1 (and all but *static pairwise* their φ2), which are then fitted
        once. None: no caching.
    random_state : int or None

    Attributes
    ----------
    n_activities_, hog_svm_, traj_svm_, words_, pair_svm_, pose_svm_, ssvm_, w_
    word_descriptors_ : ndarray (N, 5) or None
        The interaction descriptors that were clustered into ``words_`` (Fig. 2.3).
    seconds_ : dict
        Wall-clock seconds of ``fit``'s stages: ``"single"`` (φ1), ``"pairwise"`` (words and
        φ2; zero without), ``"ssvm"`` (eq. 2.8). Stages taken from ``memory`` take ~0 s.
    """

    def __init__(
        self,
        variant="full",
        n_words=30,
        C=1.0,
        lambda1=LAMBDA1,
        lambda2=LAMBDA2,
        distance_threshold=4.0,
        smoothing_window=12,
        n_activities=None,
        n_poses=8,
        svm_C=1.0,
        n_folds=3,
        max_word_pairs=3000,
        augment_noise=0.05,
        augment_max_copies=3,
        single_activity=False,
        ssvm_max_iter=50,
        ssvm_tol=1e-3,
        ssvm_gap_every=5,
        memory=None,
        random_state=0,
    ):
        self.variant = variant
        self.n_words = n_words
        self.C = C
        self.lambda1 = lambda1
        self.lambda2 = lambda2
        self.distance_threshold = distance_threshold
        self.smoothing_window = smoothing_window
        self.n_activities = n_activities
        self.n_poses = n_poses
        self.svm_C = svm_C
        self.n_folds = n_folds
        self.max_word_pairs = max_word_pairs
        self.augment_noise = augment_noise
        self.augment_max_copies = augment_max_copies
        self.single_activity = single_activity
        self.ssvm_max_iter = ssvm_max_iter
        self.ssvm_tol = ssvm_tol
        self.ssvm_gap_every = ssvm_gap_every
        self.memory = memory
        self.random_state = random_state

    # ------------------------------------------------------------------ helpers
    @property
    def _pairwise(self):
        return self.variant != "single"

    def _validate(self, scenes, training):
        if self.variant not in VARIANTS:
            raise ValueError(f"variant must be one of {sorted(VARIANTS)}; got {self.variant!r}")
        scenes = list(scenes)
        if not scenes:
            raise ValueError("scenes is empty")
        keys = ["x_hog", "x_traj", "boxes", "camera", "sequence", "frame"]
        if training:
            keys += ["pose", "activity"]
        for k, s in enumerate(scenes):
            missing = [key for key in keys if key not in s]
            if missing:
                raise ValueError(f"scene {k} lacks {missing}")
            n = len(s["boxes"])
            if n < 1:
                raise ValueError(f"scene {k} has no persons")
            shapes = {"x_hog": 2, "x_traj": 2, "boxes": 2} | (
                {"pose": 1, "activity": 1} if training else {}
            )
            for key, ndim in shapes.items():
                a = np.asarray(s[key])
                if a.ndim != ndim or a.shape[0] != n:
                    raise ValueError(f"scene {k}: {key} has shape {a.shape}; expected I={n} rows")
            if not np.all(np.isfinite(np.asarray(s["boxes"], float))):
                raise ValueError(f"scene {k}: boxes contain NaN (keep present persons only)")
            if self.variant not in ("single", "static_pairwise") and n > 1:
                y = s.get("y")
                if y is None or np.shape(y)[:2] != (n, n):
                    raise ValueError(
                        f"scene {k}: variant {self.variant!r} needs y of shape ({n}, {n}, Dy); "
                        f"got {None if y is None else np.shape(y)}"
                    )
        return scenes

    def _phi1(self, scenes):
        n_joint = self.n_poses * self.n_activities_
        hog = np.concatenate([np.asarray(s["x_hog"], float) for s in scenes])
        traj = np.concatenate([np.asarray(s["x_traj"], float) for s in scenes])
        return np.hstack(
            [_posteriors(self.hog_svm_, hog, n_joint), _posteriors(self.traj_svm_, traj, n_joint)]
        )

    @staticmethod
    def _pairs(scenes):
        """(scene index, i, j) of every ordered pair i != j, scene by scene (row-major), the
        offset of each scene's first pair and each scene's ground positions."""
        rows, positions = [], []
        for k, s in enumerate(scenes):
            positions.append(ground_positions(np.asarray(s["boxes"], float), s["camera"]))
            n = len(s["boxes"])
            ii, jj = np.nonzero(~np.eye(n, dtype=bool))
            rows.append(np.stack([np.full(len(ii), k), ii, jj], axis=1))
        offsets = np.cumsum([0, *(len(r) for r in rows)])
        return np.concatenate(rows).astype(int), offsets, positions

    def _descriptors(self, scenes, pairs, offsets, positions, poses, activities):
        """Interaction descriptors of ``pairs`` from per-scene pose and activity labels."""
        out = np.empty((len(pairs), 5))
        for k, s in enumerate(scenes):
            sel = slice(offsets[k], offsets[k + 1])
            if offsets[k] == offsets[k + 1]:
                continue
            P = positions[k]
            heading = pose_heading(np.asarray(poses[k]), s["camera"], P, self.n_poses)
            i, j = pairs[sel, 1], pairs[sel, 2]
            a = np.asarray(activities[k])
            out[sel] = interaction_descriptor(P[i], P[j], heading[i], heading[j], a[i], a[j])
        return out

    def _pair_features(self, scenes, pairs, offsets, positions, est_poses):
        if self.variant == "static_pairwise":
            zeros = [np.zeros(len(s["boxes"])) for s in scenes]
            desc = self._descriptors(scenes, pairs, offsets, positions, est_poses, zeros)
            return static_pair_features(desc)
        feats = []
        for k, s in enumerate(scenes):
            sel = slice(offsets[k], offsets[k + 1])
            if offsets[k] < offsets[k + 1]:
                feats.append(np.asarray(s["y"], float)[pairs[sel, 1], pairs[sel, 2]])
        return np.concatenate(feats) if feats else np.zeros((0, 1))

    def _frames(self, scenes, phi1, phi2_rows, pairs, offsets, positions):
        """Per-scene structured inputs {phi1 (I, D1), phi2 (I, I, K) or None, mask}."""
        frames, start = [], 0
        for k, s in enumerate(scenes):
            n = len(s["boxes"])
            x = {"phi1": phi1[start : start + n], "phi2": None, "mask": None}
            start += n
            if self._pairwise:
                phi2 = np.zeros((n, n, self.n_words))
                sel = slice(offsets[k], offsets[k + 1])
                phi2[pairs[sel, 1], pairs[sel, 2]] = phi2_rows[sel]
                x["phi2"] = phi2
                if self.variant == "threshold_4m":
                    P = positions[k]
                    dist = np.linalg.norm(P[:, None] - P[None], axis=-1)
                    x["mask"] = np.nan_to_num(dist, nan=np.inf) < self.distance_threshold
            frames.append(x)
        return frames

    def _augment(self, frames, labels, rng):
        """Noisy copies of the frames holding minority activities (§2.7)."""
        counts = np.bincount(np.concatenate(labels), minlength=self.n_activities_)
        ratio = counts.max() / np.maximum(counts, 1)
        n_joint = self.n_poses * self.n_activities_
        extra_x, extra_y = [], []
        for x, y in zip(frames, labels, strict=True):
            copies = min(self.augment_max_copies, int(np.round(ratio[y].max())) - 1)
            for _ in range(max(copies, 0)):
                phi1 = np.clip(
                    x["phi1"] + rng.normal(0, self.augment_noise, x["phi1"].shape), 0, None
                )
                for b in range(2):  # renormalise the HOG and trajectory posterior blocks
                    block = phi1[:, b * n_joint : (b + 1) * n_joint]
                    block /= np.maximum(block.sum(axis=1, keepdims=True), 1e-12)
                phi2 = x["phi2"]
                if phi2 is not None:
                    phi2 = np.clip(phi2 + rng.normal(0, self.augment_noise, phi2.shape), 0, None)
                    phi2 /= np.maximum(phi2.sum(axis=2, keepdims=True), 1e-12)
                    phi2[np.eye(len(y), dtype=bool)] = 0.0
                extra_x.append({"phi1": phi1, "phi2": phi2, "mask": x["mask"]})
                extra_y.append(y)
        return frames + extra_x, labels + extra_y

    # ------------------------------------------------------------------ API
    def fit(self, scenes, y=None):
        """Learn :math:`\\phi_1`, the words, :math:`\\phi_2`, then :math:`\\mathbf w` (eq. 2.8)."""
        scenes = self._validate(scenes, training=True)
        rng = check_random_state(self.random_state)
        seed = rng.randint(2**31 - 1)
        labels = [np.asarray(s["activity"], int) for s in scenes]
        poses = [np.asarray(s["pose"], int) for s in scenes]
        act = np.concatenate(labels)
        pose = np.concatenate(poses)
        if act.min() < 0 or pose.min() < 0 or pose.max() >= self.n_poses:
            raise ValueError("training activity/pose labels must be >= 0 and pose < n_poses")
        self.n_activities_ = self.n_activities or int(act.max()) + 1
        if act.max() >= self.n_activities_:
            raise ValueError(f"activity label {act.max()} >= n_activities={self.n_activities_}")
        M, Q = self.n_activities_, self.n_poses
        n_per = [len(lab) for lab in labels]
        seq_ids = np.unique([s["sequence"] for s in scenes], return_inverse=True)[1]
        person_groups = np.repeat(seq_ids, n_per)
        if len(np.unique(seq_ids)) < self.n_folds:  # too few sequences: hold out whole frames
            person_groups = np.repeat(np.arange(len(scenes)), n_per)

        # 1. single-person mapping phi_1 (joint pose-activity classes), held-out for training
        clock = time.perf_counter()
        self.seconds_ = {"single": 0.0, "pairwise": 0.0, "ssvm": 0.0}
        memory = check_memory(self.memory)
        joint = pose * M + act
        svm = CalibratedLinearSVM(C=self.svm_C, random_state=seed)
        hog = np.concatenate([np.asarray(s["x_hog"], float) for s in scenes])
        traj = np.concatenate([np.asarray(s["x_traj"], float) for s in scenes])
        self.hog_svm_, self.traj_svm_, phi1 = memory.cache(_fit_single_mapping)(
            svm, hog, traj, joint, act, person_groups, Q * M, self.n_folds
        )

        self.seconds_["single"] = time.perf_counter() - clock

        # 2. two-person mapping phi_2: words from the labelled descriptors, SVM on y_ij (eq. 2.4)
        clock = time.perf_counter()
        pairs = offsets = positions = phi2_rows = None
        self.words_ = self.pair_svm_ = self.pose_svm_ = self.word_descriptors_ = None
        if self._pairwise:
            pairs, offsets, positions = self._pairs(scenes)
            if not len(pairs):
                raise ValueError(f"variant {self.variant!r} needs scenes with two persons or more")
            desc = self._descriptors(scenes, pairs, offsets, positions, poses, labels)
            usable = np.flatnonzero(np.all(np.isfinite(desc), axis=1))
            if len(usable) > self.max_word_pairs:
                usable = np.sort(rng.choice(usable, self.max_word_pairs, replace=False))
            self.words_ = memory.cache(_fit_words)(
                self.n_words, self.lambda1, self.lambda2, seed, desc[usable]
            )
            words = self.words_.labels_
            self.word_descriptors_ = desc[usable]
            est_poses = None
            pair_svm = CalibratedLinearSVM(C=self.svm_C, random_state=seed)
            if self.variant == "static_pairwise":
                self.pose_svm_, held_out = memory.cache(_fit_pose_mapping)(
                    svm, hog, pose, person_groups, Q, self.n_folds
                )
                est_poses = np.split(held_out.argmax(axis=1), np.cumsum(n_per)[:-1])
                # metres and cosines: standardised (CalibratedLinearSVM's docstring)
                pair_svm.set_params(standardize=True)
            feats = self._pair_features(scenes, pairs, offsets, positions, est_poses)
            first = np.cumsum([0, *n_per[:-1]])[pairs[usable, 0]]
            pair_groups = person_groups[first]
            pair_activity = act[first + pairs[usable, 1]]  # words carry the pair's activities
            self.pair_svm_, held_out = memory.cache(_fit_pair_mapping)(
                pair_svm,
                feats[usable],
                words,
                pair_groups,
                pair_activity,
                self.n_words,
                self.n_folds,
            )
            # pairs outside the clustered subset were not seen by pair_svm_: already held out
            phi2_rows = _posteriors(self.pair_svm_, feats, self.n_words)
            phi2_rows[usable] = held_out

        self.seconds_["pairwise"] = time.perf_counter() - clock

        # 3. structured SVM on the held-out mappings, minority frames copied with noise
        clock = time.perf_counter()
        frames = self._frames(scenes, phi1, phi2_rows, pairs, offsets, positions)
        frames, targets = self._augment(frames, labels, rng)
        problem = _FrameProblem(
            M, M, self.variant != "no_regularisation", self.single_activity, seed
        )
        self.ssvm_ = StructuredSVM(
            problem,
            C=self.C,
            max_iter=self.ssvm_max_iter,
            tol=self.ssvm_tol,
            gap_every=self.ssvm_gap_every,
            random_state=seed,
        ).fit(frames, targets)
        self.w_ = self.ssvm_.w_
        self.seconds_["ssvm"] = time.perf_counter() - clock
        return self

    def predict(self, scenes):
        """Activity labels of each scene's persons (eq. 2.1), a list of (I,) int arrays."""
        if not hasattr(self, "w_"):
            raise ValueError("this GroupActivityModel is not fitted yet; call fit first")
        scenes = self._validate(scenes, training=False)
        phi1 = self._phi1(scenes)
        pairs = offsets = positions = phi2_rows = None
        if self._pairwise:
            pairs, offsets, positions = self._pairs(scenes)
            est_poses = None
            if self.variant == "static_pairwise":
                est_poses = [self.pose_svm_.predict(np.asarray(s["x_hog"], float)) for s in scenes]
            feats = self._pair_features(scenes, pairs, offsets, positions, est_poses)
            phi2_rows = _posteriors(self.pair_svm_, feats, self.n_words)
        frames = self._frames(scenes, phi1, phi2_rows, pairs, offsets, positions)
        predictions = [self.ssvm_.problem.inference(x, self.w_) for x in frames]
        if self.variant == "temporal_smoothing":
            predictions = causal_mode_filter(
                [s["sequence"] for s in scenes],
                [s["frame"] for s in scenes],
                predictions,
                self.smoothing_window,
            )
        return predictions

    def score(self, scenes, y=None):
        """Average per-class accuracy (thesis §2.7.2), ``balanced_accuracy_score`` over persons."""
        truth = np.concatenate([np.asarray(s["activity"], int) for s in scenes])
        pred = np.concatenate(self.predict(scenes))
        return balanced_accuracy_score(truth, pred)
