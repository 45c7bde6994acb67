"""Scenes, the per-frame inputs of the model: the features of every present person and pair.

:func:`extract` describes the annotated frames of sequences — each box's HOG (:mod:`.hog`) and
the sets of local trajectory descriptors of each box and pair (:mod:`.trajectories`) — and
:class:`SceneEncoder` encodes the sets as Fisher vectors (:mod:`.fisher`). The encoders are
fitted on training sequences only: ``.fit`` on the training scenes, ``.transform`` on any scenes.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted

from .fisher import FisherVectorEncoder
from .hog import hog_features
from .trajectories import (
    MIN_MOTION,
    pairwise_trajectory_features,
    select_trajectories,
    trajectory_features,
)

__all__ = ["SceneEncoder", "extract"]


def _frame_list(seq, mask, name) -> np.ndarray:
    n_frames = len(seq.boxes)
    if isinstance(mask, str):
        if mask == "annotated":
            return np.flatnonzero(np.asarray(seq.annotated, dtype=bool))
        if mask == "all":
            return np.arange(n_frames)
        raise ValueError(f"frames_mask must be 'annotated', 'all' or boolean arrays, got {mask!r}")
    m = np.asarray(mask, dtype=bool)
    if m.shape != (n_frames,):
        raise ValueError(f"frames_mask for sequence {name!r} must have shape ({n_frames},)")
    return np.flatnonzero(m)


def extract(
    sequences,
    frames_mask="annotated",
    delta_t: int = 7,
    *,
    hog: bool = True,
    hog_kw: dict | None = None,
    min_motion: float = MIN_MOTION,
    edge: str = "skip",
    encoder: SceneEncoder | None = None,
) -> list[dict]:
    """Per-frame scenes of the model (eq. 2.2): the features of every present person and pair.

    Parameters
    ----------
    sequences : ActivitySequence or iterable of them
        Objects with the contract's fields (``name``, ``frames``, ``camera``, ``boxes``,
        ``activity``, ``pose``, ``tracks``, ``track_visible``, ``annotated``; ``dataset`` and
        ``group`` when present).
    frames_mask : "annotated", "all", or a list of boolean arrays (T,) (one per sequence)
        The frames described. With ``edge="skip"`` frames closer than Δt to either end of the
        sequence are left out (their window leaves the video).
    delta_t : int
        Δt (7: 15-frame trajectories, §2.7).
    hog : bool
        Compute x_hog (needs rendered ``frames``; ValueError naming the sequence otherwise).
    hog_kw : dict, optional
        Keyword arguments of :func:`hog_features`.
    min_motion, edge
        See :func:`trajectory_descriptors` and :func:`select_trajectories`.
    encoder : fitted SceneEncoder, optional
        Encode the trajectory sets at once (and drop them) instead of returning them.

    Returns
    -------
    list of dict, one per described frame with at least one present person (finite box):
        ``"x_hog"`` (I, Dh) or None; ``"x_traj_sets"`` list of I arrays (n_i, d);
        ``"y_sets"`` I × I nested list (:func:`pairwise_trajectory_features`); ``"x_traj"`` and
        ``"y"`` None until encoded (then (I, Dt) and (I, I, Dy), zero diagonal);
        ``"boxes"`` (I, 4); ``"camera"`` dict; ``"pose"`` (I,); ``"activity"`` (I,);
        ``"person"`` (I,) the column of each person in the sequence's arrays; ``"group"`` (I,)
        when the sequence has groups; ``"sequence"`` name; ``"dataset"``; ``"frame"`` t.
    """
    sequences = [sequences] if hasattr(sequences, "tracks") else list(sequences)
    masks = [frames_mask] * len(sequences) if isinstance(frames_mask, str) else list(frames_mask)
    if len(masks) != len(sequences):
        raise ValueError(f"frames_mask: {len(masks)} masks for {len(sequences)} sequences")
    if encoder is not None:
        check_is_fitted(encoder, "individual_")
    describe = {"delta_t": delta_t, "min_motion": min_motion, "edge": edge}
    scenes = []
    for seq, mask in zip(sequences, masks, strict=True):
        name = getattr(seq, "name", "?")
        if hog and seq.frames is None:
            raise ValueError(f"sequence {name!r} has no rendered frames: pass hog=False")
        boxes_all = np.asarray(seq.boxes, dtype=float)
        for t in _frame_list(seq, mask, name):
            t = int(t)
            if edge == "skip" and (t - delta_t < 0 or t + delta_t >= len(boxes_all)):
                continue
            person = np.flatnonzero(np.isfinite(boxes_all[t]).all(axis=1))
            if len(person) == 0:
                continue
            scene = _scene(seq, t, person, boxes_all[t, person], **describe)
            if hog:
                scene["x_hog"] = hog_features(
                    [seq.frames[t]] * len(person), scene["boxes"], **(hog_kw or {})
                )
            if encoder is not None:
                scene = encoder.transform([scene])[0]
            scenes.append(scene)
    return scenes


def _scene(seq, t: int, person, boxes, delta_t: int, min_motion: float, edge: str) -> dict:
    """The scene of frame ``t`` of ``seq`` for the persons ``person`` in view (no HOG yet)."""
    args = (seq.tracks, seq.track_visible, t, boxes, delta_t)
    kw = {"min_motion": min_motion, "edge": edge}
    tr = select_trajectories(*args, edge=edge)
    scene = {
        "x_hog": None,
        "x_traj_sets": trajectory_features(*args, trajectories=tr, **kw),
        "y_sets": pairwise_trajectory_features(*args, trajectories=tr, **kw),
        "x_traj": None,
        "y": None,
        "boxes": boxes,
        "camera": seq.camera,
        "pose": np.asarray(seq.pose)[t, person],
        "activity": np.asarray(seq.activity)[t, person],
        "person": person,
        "sequence": getattr(seq, "name", "?"),
        "dataset": getattr(seq, "dataset", None),
        "frame": t,
    }
    group = getattr(seq, "group", None)
    if group is not None:
        scene["group"] = np.asarray(group)[t, person]
    return scene


def _pair_sets(scenes: Sequence[dict]) -> list[np.ndarray]:
    out = []
    for scene in scenes:
        sets = scene["y_sets"]
        n = len(sets)
        out.extend(sets[i][j] for i in range(n) for j in range(i + 1, n))
    return out


def _with_sets(scenes) -> list[dict]:
    """The scenes as a list; ValueError naming the first one whose sets were dropped."""
    scenes = list(scenes)
    for n, scene in enumerate(scenes):
        if scene.get("x_traj_sets") is None:
            raise ValueError(f"scenes[{n}] holds no trajectory sets (already encoded?)")
    return scenes


class SceneEncoder(BaseEstimator):
    """Fisher-vector encoders of the individual and pairwise trajectory sets (§2.6).

    ``fit`` fits one :class:`FisherVectorEncoder` on the boxes' sets and another on the
    pairs' sets of the *training* scenes; ``transform`` returns copies of any scenes with
    ``"x_traj"`` (I, Dt) and ``"y"`` (I, I, Dy) filled (y[i, i] = 0, y[i, j] = y[j, i]).
    Parameters are those of :class:`FisherVectorEncoder`.

    Attributes
    ----------
    individual_, pairwise_ : FisherVectorEncoder
    """

    def __init__(
        self,
        n_components: int = 16,
        pca_fraction: float = 0.5,
        *,
        power: float = 0.5,
        var_floor: float = 1e-3,
        max_fit_samples: int = 100_000,
        random_state=None,
    ):
        self.n_components = n_components
        self.pca_fraction = pca_fraction
        self.power = power
        self.var_floor = var_floor
        self.max_fit_samples = max_fit_samples
        self.random_state = random_state

    def _encoder(self, seed) -> FisherVectorEncoder:
        return FisherVectorEncoder(
            self.n_components,
            self.pca_fraction,
            power=self.power,
            var_floor=self.var_floor,
            max_fit_samples=self.max_fit_samples,
            random_state=seed,
        )

    def fit(self, scenes, y=None):
        """Fit both encoders on the trajectory sets of the training ``scenes``."""
        scenes = _with_sets(scenes)
        rng = check_random_state(self.random_state)
        seeds = rng.randint(np.iinfo(np.int32).max, size=2)
        self.individual_ = self._encoder(int(seeds[0])).fit(
            [s for scene in scenes for s in scene["x_traj_sets"]]
        )
        pairs = _pair_sets(scenes)
        if not pairs:
            raise ValueError("the training scenes hold no pair of persons")
        self.pairwise_ = self._encoder(int(seeds[1])).fit(pairs)
        return self

    def transform(self, scenes, *, keep_sets: bool = False) -> list[dict]:
        """Encoded copies of ``scenes`` (the sets are dropped unless ``keep_sets``)."""
        check_is_fitted(self, "pairwise_")
        scenes = _with_sets(scenes)
        x_all = self.individual_.transform([s for sc in scenes for s in sc["x_traj_sets"]])
        p_all = self.pairwise_.transform(_pair_sets(scenes)) if scenes else None
        out, xi, pi = [], 0, 0
        dy = self.pairwise_.n_features_out_
        for scene in scenes:
            n = len(scene["x_traj_sets"])
            a, c = np.triu_indices(n, k=1)
            y = np.zeros((n, n, dy))
            y[a, c] = y[c, a] = p_all[pi : pi + len(a)]
            new = dict(scene, x_traj=x_all[xi : xi + n], y=y)
            if not keep_sets:
                new["x_traj_sets"] = new["y_sets"] = None
            out.append(new)
            xi, pi = xi + n, pi + len(a)
        return out
