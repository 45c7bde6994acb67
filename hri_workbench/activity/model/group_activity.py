r"""The group-activity model of thesis chapter 2 in the variants of Table 2.1 (§2.7.1).

:class:`GroupActivityModel` learns, from the training scenes, the single-person mapping
:math:`\phi_1` (two calibrated SVMs, :mod:`.calibrated_svm`), the pose-activity words and the
two-person mapping :math:`\phi_2`, both cross-fitted (:mod:`.stacking`), then the weights
:math:`\mathbf w` of the energy by the structured SVM of eq. 2.8 over frames
(:mod:`.frame_problem`); it labels a scene's persons by eq. 2.1.

A scene is one frame's persons, a dict with ``x_hog`` (I, Dh), ``x_traj`` (I, Dt), ``y``
(I, I, Dy) pairwise trajectory features (None allowed when not used), ``boxes`` (I, 4),
``camera`` (dict), ``pose`` (I,) and ``activity`` (I,) labels (training only), ``sequence``
(str) and ``frame`` (int). The scenes are dicts, not arrays, so the model follows
scikit-learn's conventions for its parameters and fitted attributes but not its input checks.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.metrics import balanced_accuracy_score
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted, check_memory

from ...validation import check_choice
from ..pairwise import LAMBDA1, LAMBDA2, ground_positions, interaction_descriptor, pose_heading
from ..ssvm import StructuredSVM
from .calibrated_svm import CalibratedLinearSVM
from .frame_problem import FrameProblem
from .smoothing import causal_mode_filter
from .stacking import fit_pair_mapping, fit_pose_mapping, fit_single_mapping, fit_words, posteriors

__all__ = ["VARIANTS", "GroupActivityModel", "static_pair_features"]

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


class _Pairs(NamedTuple):
    """Every ordered pair i != j of the scenes, scene by scene (row-major)."""

    index: np.ndarray  # (N, 3): scene, i, j
    offsets: np.ndarray  # (n_scenes + 1,): the first pair of each scene
    positions: list  # each scene's ground positions (I, 2)


def _pairs(scenes) -> _Pairs:
    rows, positions = [], []
    for k, s in enumerate(scenes):
        positions.append(ground_positions(np.asarray(s["boxes"], float), s["camera"]))
        n = len(s["boxes"])
        ii, jj = np.nonzero(~np.eye(n, dtype=bool))
        rows.append(np.stack([np.full(len(ii), k), ii, jj], axis=1))
    offsets = np.cumsum([0, *(len(r) for r in rows)])
    return _Pairs(np.concatenate(rows).astype(int), offsets, positions)


@dataclass
class _Training:
    """The training scenes' labels and features, person by person."""

    labels: list  # (I,) activities of each scene
    poses: list  # (I,) poses of each scene
    activity: np.ndarray  # (N,)
    pose: np.ndarray  # (N,)
    hog: np.ndarray  # (N, Dh)
    traj: np.ndarray  # (N, Dt)
    groups: np.ndarray  # (N,) the cross-fitting group of each person
    n_per: list  # persons per scene


class GroupActivityModel(BaseEstimator):
    r"""Group-activity model of thesis chapter 2, in the variants of Table 2.1 (§2.7.1).

    Parameters
    ----------
    variant : str, default "full"
        One of :data:`VARIANTS`: ``"single"`` (only the individual terms of eq. 2.2),
        ``"static_pairwise"`` (word posteriors from a second SVM on the interaction geometry of
        HOG-estimated poses instead of the trajectory pairwise features), ``"no_regularisation"``
        (eq. 2.2 without :math:`\Psi_3`), ``"full"``, ``"threshold_4m"`` (only pairs closer than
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
        C of the linear SVMs of :math:`\phi_1, \phi_2` (:class:`CalibratedLinearSVM`).
    n_folds : int, default 3
        Folds (grouped by sequence) of the cross-fitted posteriors.
    max_word_pairs : int, default 3000
        At most this many training pairs are clustered (the affinity matrix is quadratic) and
        train the :math:`\phi_2` SVM; a random subset when there are more.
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

    # ------------------------------------------------------------------ input checks
    @property
    def _pairwise(self):
        return self.variant != "single"

    def _validate(self, scenes, training):
        check_choice(self.variant, "variant", tuple(VARIANTS))
        scenes = list(scenes)
        if not scenes:
            raise ValueError("scenes is empty")
        for k, s in enumerate(scenes):
            self._check_scene(k, s, training)
        return scenes

    def _check_scene(self, k: int, s: dict, training: bool) -> None:
        """ValueError naming scene ``k`` and what it lacks or holds in the wrong shape."""
        keys = ["x_hog", "x_traj", "boxes", "camera", "sequence", "frame"]
        if training:
            keys += ["pose", "activity"]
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

    def _training(self, scenes) -> _Training:
        """The training labels and features; sets ``n_activities_``."""
        labels = [np.asarray(s["activity"], int) for s in scenes]
        poses = [np.asarray(s["pose"], int) for s in scenes]
        act = np.concatenate(labels)
        pose = np.concatenate(poses)
        if act.min() < 0 or pose.min() < 0 or pose.max() >= self.n_poses:
            raise ValueError("training activity/pose labels must be >= 0 and pose < n_poses")
        self.n_activities_ = self.n_activities or int(act.max()) + 1
        if act.max() >= self.n_activities_:
            raise ValueError(f"activity label {act.max()} >= n_activities={self.n_activities_}")
        n_per = [len(lab) for lab in labels]
        seq_ids = np.unique([s["sequence"] for s in scenes], return_inverse=True)[1]
        groups = np.repeat(seq_ids, n_per)
        if len(np.unique(seq_ids)) < self.n_folds:  # too few sequences: hold out whole frames
            groups = np.repeat(np.arange(len(scenes)), n_per)
        return _Training(
            labels=labels,
            poses=poses,
            activity=act,
            pose=pose,
            hog=np.concatenate([np.asarray(s["x_hog"], float) for s in scenes]),
            traj=np.concatenate([np.asarray(s["x_traj"], float) for s in scenes]),
            groups=groups,
            n_per=n_per,
        )

    # ------------------------------------------------------------------ the mappings
    def _phi1(self, scenes):
        n_joint = self.n_poses * self.n_activities_
        hog = np.concatenate([np.asarray(s["x_hog"], float) for s in scenes])
        traj = np.concatenate([np.asarray(s["x_traj"], float) for s in scenes])
        return np.hstack(
            [posteriors(self.hog_svm_, hog, n_joint), posteriors(self.traj_svm_, traj, n_joint)]
        )

    def _descriptors(self, scenes, pairs: _Pairs, poses, activities):
        """Interaction descriptors of the pairs from per-scene pose and activity labels."""
        out = np.empty((len(pairs.index), 5))
        for k, s in enumerate(scenes):
            sel = slice(pairs.offsets[k], pairs.offsets[k + 1])
            if pairs.offsets[k] == pairs.offsets[k + 1]:
                continue
            P = pairs.positions[k]
            heading = pose_heading(np.asarray(poses[k]), s["camera"], P, self.n_poses)
            i, j = pairs.index[sel, 1], pairs.index[sel, 2]
            a = np.asarray(activities[k])
            out[sel] = interaction_descriptor(P[i], P[j], heading[i], heading[j], a[i], a[j])
        return out

    def _pair_features(self, scenes, pairs: _Pairs, est_poses):
        """The inputs of φ2's SVM: y_ij, or the static variant's geometry of estimated poses."""
        if self.variant == "static_pairwise":
            zeros = [np.zeros(len(s["boxes"])) for s in scenes]
            return static_pair_features(self._descriptors(scenes, pairs, est_poses, zeros))
        feats = []
        for k, s in enumerate(scenes):
            sel = slice(pairs.offsets[k], pairs.offsets[k + 1])
            if pairs.offsets[k] < pairs.offsets[k + 1]:
                feats.append(np.asarray(s["y"], float)[pairs.index[sel, 1], pairs.index[sel, 2]])
        return np.concatenate(feats) if feats else np.zeros((0, 1))

    def _frames(self, scenes, phi1, phi2_rows, pairs: _Pairs | None):
        """Per-scene structured inputs {phi1 (I, D1), phi2 (I, I, K) or None, mask}."""
        frames, start = [], 0
        for k, s in enumerate(scenes):
            n = len(s["boxes"])
            x = {"phi1": phi1[start : start + n], "phi2": None, "mask": None}
            start += n
            if self._pairwise:
                phi2 = np.zeros((n, n, self.n_words))
                sel = slice(pairs.offsets[k], pairs.offsets[k + 1])
                phi2[pairs.index[sel, 1], pairs.index[sel, 2]] = phi2_rows[sel]
                x["phi2"] = phi2
                if self.variant == "threshold_4m":
                    P = pairs.positions[k]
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

    # ------------------------------------------------------------------ the three stages
    def _fit_single(self, memory, svm, data: _Training):
        """φ1's SVMs (joint pose-activity classes); returns the held-out φ1 of the training."""
        M, Q = self.n_activities_, self.n_poses
        joint = data.pose * M + data.activity
        self.hog_svm_, self.traj_svm_, phi1 = memory.cache(fit_single_mapping)(
            svm, data.hog, data.traj, joint, data.activity, data.groups, Q * M, self.n_folds
        )
        return phi1

    def _estimated_poses(self, memory, svm, data: _Training):
        """The static pairwise variant's pose SVM; the held-out poses of the training scenes."""
        self.pose_svm_, held_out = memory.cache(fit_pose_mapping)(
            svm, data.hog, data.pose, data.groups, self.n_poses, self.n_folds
        )
        return np.split(held_out.argmax(axis=1), np.cumsum(data.n_per)[:-1])

    def _fit_pairwise(self, memory, svm, rng, seed, scenes, pairs: _Pairs, data: _Training):
        """The words of the labelled descriptors and φ2's SVM on the pairs (eq. 2.4).

        Returns the held-out φ2 rows of the training pairs.
        """
        if not len(pairs.index):
            raise ValueError(f"variant {self.variant!r} needs scenes with two persons or more")
        desc = self._descriptors(scenes, pairs, data.poses, data.labels)
        usable = np.flatnonzero(np.all(np.isfinite(desc), axis=1))
        if len(usable) > self.max_word_pairs:
            usable = np.sort(rng.choice(usable, self.max_word_pairs, replace=False))
        self.words_ = memory.cache(fit_words)(
            self.n_words, self.lambda1, self.lambda2, seed, desc[usable]
        )
        self.word_descriptors_ = desc[usable]
        est_poses = None
        pair_svm = CalibratedLinearSVM(C=self.svm_C, random_state=seed)
        if self.variant == "static_pairwise":
            est_poses = self._estimated_poses(memory, svm, data)
            # metres and cosines: standardised (CalibratedLinearSVM's docstring)
            pair_svm.set_params(standardize=True)
        feats = self._pair_features(scenes, pairs, est_poses)
        first = np.cumsum([0, *data.n_per[:-1]])[pairs.index[usable, 0]]
        self.pair_svm_, held_out = memory.cache(fit_pair_mapping)(
            pair_svm,
            feats[usable],
            self.words_.labels_,
            data.groups[first],
            data.activity[first + pairs.index[usable, 1]],  # words carry the pair's activities
            self.n_words,
            self.n_folds,
        )
        # pairs outside the clustered subset were not seen by pair_svm_: already held out
        phi2_rows = posteriors(self.pair_svm_, feats, self.n_words)
        phi2_rows[usable] = held_out
        return phi2_rows

    def _fit_structured(self, rng, seed, frames, labels):
        """The weights w of eq. 2.8, on the held-out mappings and copies of minority frames."""
        frames, targets = self._augment(frames, labels, rng)
        M = self.n_activities_
        problem = FrameProblem(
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

    # ------------------------------------------------------------------ API
    def fit(self, scenes, y=None):
        r"""Learn :math:`\phi_1`, the words, :math:`\phi_2`, then :math:`\mathbf w` (eq. 2.8).

        Parameters
        ----------
        scenes : iterable of dict
            Training scenes (module docstring), with ``pose`` and ``activity``.
        y : None
            Ignored: the labels are the scenes' ``activity``.

        Returns
        -------
        self
        """
        scenes = self._validate(scenes, training=True)
        rng = check_random_state(self.random_state)
        seed = rng.randint(2**31 - 1)
        data = self._training(scenes)
        memory = check_memory(self.memory)
        svm = CalibratedLinearSVM(C=self.svm_C, random_state=seed)
        self.seconds_ = {"single": 0.0, "pairwise": 0.0, "ssvm": 0.0}

        clock = time.perf_counter()
        phi1 = self._fit_single(memory, svm, data)
        self.seconds_["single"] = time.perf_counter() - clock

        clock = time.perf_counter()
        pairs = phi2_rows = None
        self.words_ = self.pair_svm_ = self.pose_svm_ = self.word_descriptors_ = None
        if self._pairwise:
            pairs = _pairs(scenes)
            phi2_rows = self._fit_pairwise(memory, svm, rng, seed, scenes, pairs, data)
        self.seconds_["pairwise"] = time.perf_counter() - clock

        clock = time.perf_counter()
        frames = self._frames(scenes, phi1, phi2_rows, pairs)
        self._fit_structured(rng, seed, frames, data.labels)
        self.seconds_["ssvm"] = time.perf_counter() - clock
        return self

    def _frame_inputs(self, scenes):
        phi1 = self._phi1(scenes)
        pairs = phi2_rows = None
        if self._pairwise:
            pairs = _pairs(scenes)
            est_poses = None
            if self.variant == "static_pairwise":
                est_poses = [self.pose_svm_.predict(np.asarray(s["x_hog"], float)) for s in scenes]
            feats = self._pair_features(scenes, pairs, est_poses)
            phi2_rows = posteriors(self.pair_svm_, feats, self.n_words)
        return self._frames(scenes, phi1, phi2_rows, pairs)

    def frame_inputs(self, scenes) -> list[dict]:
        """The structured inputs of eq. 2.1 of each scene, as :meth:`predict` computes them.

        Returns
        -------
        list of dict
            ``{"phi1": (I, D1), "phi2": (I, I, K) or None, "mask": (I, I) or None}``, the
            inputs of ``ssvm_.problem`` (:class:`~.frame_problem.FrameProblem`).
        """
        check_is_fitted(self, "w_")
        return self._frame_inputs(self._validate(scenes, training=False))

    def predict(self, scenes):
        """Activity labels of each scene's persons (eq. 2.1), a list of (I,) int arrays."""
        check_is_fitted(self, "w_")
        scenes = self._validate(scenes, training=False)
        predictions = [self.ssvm_.problem.inference(x, self.w_) for x in self._frame_inputs(scenes)]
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
