"""The format of a synthetic video: :class:`ActivitySequence`, its checks, and operations on it.

A sequence holds T frames, P persons (everyone who appears in it, one column each) and S tracked
points per person. Activity, pose, position, heading and group are defined for every person in
the scene (−1 / NaN only when absent: before entering and after leaving), whether in view or
not; a finite box marks the persons in view.

Dataset *A'* (:func:`dominant_sequence`) is an *A* sequence relabelled: everyone present gets
the activity of the largest group in view, and every 3rd frame is annotated (thesis §2.7).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ...validation import check_int
from ..labels import ACTIVITIES, POSES, dominant_labels

__all__ = ["ANNOTATION_EVERY", "FPS", "ActivitySequence", "dominant_sequence", "select_frames"]

#: Frames per second of the synthetic videos.
FPS = 10.0
#: Annotated frames: every 10th in A, every 3rd in A' and B (thesis §2.7).
ANNOTATION_EVERY = {"A": 10, "A'": 3, "B": 3}

# the fields that hold one entry per frame (what select_frames keeps of the chosen frames)
_PER_FRAME = ("boxes", "activity", "pose", "position", "heading", "tracks", "track_visible",
              "annotated", "group", "walk_phase", "stride", "head_yaw", "arms")  # fmt: skip


@dataclass
class ActivitySequence:
    """One synthetic video and its annotations (the contract's format).

    T frames, P persons (everyone who appears in the sequence, one column each), S tracked points
    per person. The first fields are the contract's; the fields after ``group`` are the
    simulation's state that :func:`~.rendering.render` and :func:`~.annotation.reproject` need
    (not part of the contract).

    Attributes
    ----------
    name : str
    dataset : {"A", "A'", "B"}
    frames : ndarray of uint8, shape (T, H, W, 3), or None
        Rendered images (None before :func:`~.rendering.render`).
    camera : dict
        ``K`` (3, 3), ``R`` (3, 3) world → camera, ``t`` (3,), ``size`` (W, H)
        (:mod:`~hri_workbench.activity.video.camera`).
    boxes : ndarray of float, shape (T, P, 4)
        [x0, y0, x1, y1] pixels; NaN when absent or out of view.
    activity : ndarray of int, shape (T, P)
        Index into ``ACTIVITIES[dataset]``; −1 when absent.
    pose : ndarray of int, shape (T, P)
        Index into :data:`~hri_workbench.activity.labels.POSES`; −1 when absent.
    position : ndarray of float, shape (T, P, 2)
        Ground (x, y), metres; NaN when absent.
    heading : ndarray of float, shape (T, P)
        Body yaw, radians; NaN when absent.
    tracks : ndarray of float, shape (T, P, S, 2)
        Image positions of points on the bodies; NaN when absent.
    track_visible : ndarray of bool, shape (T, P, S)
    annotated : ndarray of bool, shape (T,)
    group : ndarray of int, shape (T, P)
        Group id; −1 when absent.
    fps : float
    seed : int
        The seed it was simulated with (also draws the scene's textures).
    body : ndarray of float, shape (P, 2)
        Height (m) and build of each person.
    colour : ndarray of float, shape (P, 3)
        Shirt colour (RGB in [0, 1]).
    person_seed : ndarray of int, shape (P,)
        Seeds of the humanoids (skin and trouser colours).
    walk_phase, stride, head_yaw : ndarray of float, shape (T, P)
        :meth:`~hri_workbench.data.humanoid.Humanoid.set_pose` arguments (0 when absent).
    arms : ndarray of float, shape (T, P, 6)
        Left and right shoulder flexion, left and right elbow, left and right abduction.
    track_link : ndarray of int, shape (P, S)
        Frame of each tracked point: 0 the pelvis, k the humanoid's link k − 1
        (:data:`~hri_workbench.data.humanoid.LINK_NAMES`).
    track_offset, track_normal : ndarray of float, shape (P, S, 3)
        Point and outward surface normal in that frame.
    """

    name: str
    dataset: str
    frames: np.ndarray | None
    camera: dict
    boxes: np.ndarray
    activity: np.ndarray
    pose: np.ndarray
    position: np.ndarray
    heading: np.ndarray
    tracks: np.ndarray
    track_visible: np.ndarray
    annotated: np.ndarray
    group: np.ndarray
    fps: float = FPS
    seed: int = 0
    body: np.ndarray | None = None
    colour: np.ndarray | None = None
    person_seed: np.ndarray | None = None
    walk_phase: np.ndarray | None = None
    stride: np.ndarray | None = None
    head_yaw: np.ndarray | None = None
    arms: np.ndarray | None = None
    track_link: np.ndarray | None = None
    track_offset: np.ndarray | None = None
    track_normal: np.ndarray | None = None

    @property
    def n_frames(self) -> int:
        """T, the number of frames."""
        return int(np.shape(self.activity)[0])

    @property
    def n_people(self) -> int:
        """P, the number of persons (columns)."""
        return int(np.shape(self.activity)[1])

    @property
    def present(self) -> np.ndarray:
        """(T, P) whether each person is in the scene."""
        return np.asarray(self.activity) >= 0

    @property
    def in_view(self) -> np.ndarray:
        """(T, P) whether each person has a box."""
        return np.isfinite(np.asarray(self.boxes)).all(axis=-1)

    @property
    def labels(self) -> tuple[str, ...]:
        """The activity names of the data set."""
        return ACTIVITIES[self.dataset]

    def validate(self) -> ActivitySequence:
        """Check the fields' shapes, dtypes and ranges; return ``self``.

        Raises
        ------
        ValueError
            Naming the sequence and the first bad field.
        """
        if self.dataset not in ACTIVITIES:
            raise ValueError(f"{self.name}: dataset must be one of {tuple(ACTIVITIES)}, got "
                             f"{self.dataset!r}")  # fmt: skip
        T, _ = self._check_fields()
        W, H = _check_camera(self.name, self.camera)
        if self.frames is not None:
            _check_array(self.name, "frames", self.frames, (T, H, W, 3), "u1")
        self._check_label_ranges()
        self._check_presence()
        self._check_boxes(W, H)
        return self

    def _check_fields(self) -> tuple[int, int]:
        """The annotation arrays' shapes and dtypes; returns (T, P)."""
        act = np.asarray(self.activity)
        if act.ndim != 2:
            raise ValueError(f"{self.name}: activity must have shape (T, P), got {act.shape}")
        T, P = act.shape
        tracks = np.asarray(self.tracks)
        if tracks.ndim != 4 or tracks.shape[:2] != (T, P) or tracks.shape[3] != 2:
            raise ValueError(f"{self.name}: tracks must have shape (T={T}, P={P}, S, 2), got "
                             f"{tracks.shape}")  # fmt: skip
        S = tracks.shape[2]
        spec = {
            "boxes": ((T, P, 4), "f"),
            "activity": ((T, P), "i"),
            "pose": ((T, P), "i"),
            "position": ((T, P, 2), "f"),
            "heading": ((T, P), "f"),
            "tracks": ((T, P, S, 2), "f"),
            "track_visible": ((T, P, S), "b"),
            "annotated": ((T,), "b"),
            "group": ((T, P), "i"),
        }
        for name, (shape, kind) in spec.items():
            _check_array(self.name, name, getattr(self, name), shape, kind)
        return T, P

    def _check_label_ranges(self) -> None:
        act = np.asarray(self.activity)
        n_act = len(ACTIVITIES[self.dataset])
        if act.size and (act.min() < -1 or act.max() >= n_act):
            raise ValueError(f"{self.name}: activity must be in −1..{n_act - 1} for dataset "
                             f"{self.dataset}, got {np.unique(act)}")  # fmt: skip
        pose = np.asarray(self.pose)
        if pose.size and (pose.min() < -1 or pose.max() >= len(POSES)):
            raise ValueError(f"{self.name}: pose must be in −1..{len(POSES) - 1}, got "
                             f"{np.unique(pose)}")  # fmt: skip

    def _check_presence(self) -> None:
        """Pose, group, position and heading are defined exactly where activity is."""
        present = self.present
        checks = {
            "pose": (np.asarray(self.pose) >= 0) == present,
            "group": (np.asarray(self.group) >= 0) == present,
            "position": np.isfinite(self.position).all(-1) == present,
            "heading": np.isfinite(self.heading) == present,
        }
        for name, ok in checks.items():
            if not ok.all():
                t, i = np.argwhere(~ok)[0]
                raise ValueError(f"{self.name}: {name} disagrees with activity about whether "
                                 f"person {i} is present in frame {t}")  # fmt: skip

    def _check_boxes(self, W: int, H: int) -> None:
        boxes = np.asarray(self.boxes, dtype=float)
        finite = np.isfinite(boxes)
        if (finite.any(-1) != finite.all(-1)).any():
            raise ValueError(f"{self.name}: boxes must be all NaN or all finite per person")
        b = boxes[finite.all(-1)]
        if ((b[:, 2] < b[:, 0]) | (b[:, 3] < b[:, 1])).any():
            raise ValueError(f"{self.name}: boxes must have x0 <= x1 and y0 <= y1")
        outside = (b < -1e-6).any(-1) | (b[:, [0, 2]] > W + 1e-6).any(-1)
        if (outside | (b[:, [1, 3]] > H + 1e-6).any(-1)).any():
            raise ValueError(f"{self.name}: boxes must lie in the {W} × {H} image")
        if (finite.all(-1) & ~self.present).any():
            raise ValueError(f"{self.name}: an absent person (activity −1) has a box")


def _check_array(seq: str, name: str, value, shape, kind: str) -> None:
    if not isinstance(value, np.ndarray):
        raise ValueError(f"{seq}: {name} must be a numpy array, got {type(value).__name__}")
    if value.shape != tuple(shape):
        raise ValueError(f"{seq}: {name} must have shape {tuple(shape)}, got {value.shape}")
    ok = {
        "f": np.issubdtype(value.dtype, np.floating),
        "i": np.issubdtype(value.dtype, np.integer),
        "b": value.dtype == np.bool_,
        "u1": value.dtype == np.uint8,
    }[kind]
    if not ok:
        want = {"f": "floating", "i": "integer", "b": "bool", "u1": "uint8"}[kind]
        raise ValueError(f"{seq}: {name} must be {want}, got dtype {value.dtype}")


def _check_camera(seq: str, cam) -> tuple[int, int]:
    """The camera dict's keys, shapes and rotation; returns the image size (W, H)."""
    if not isinstance(cam, dict) or not {"K", "R", "t", "size"} <= set(cam):
        got = sorted(cam) if isinstance(cam, dict) else type(cam).__name__
        raise ValueError(f"{seq}: camera must be a dict with K, R, t, size; got {got}")
    for key, shape in (("K", (3, 3)), ("R", (3, 3)), ("t", (3,)), ("size", (2,))):
        arr = np.asarray(cam[key])
        if arr.shape != shape or not np.isfinite(arr.astype(float)).all():
            raise ValueError(f"{seq}: camera[{key!r}] must be finite with shape {shape}, got "
                             f"{arr.shape}")  # fmt: skip
    R = np.asarray(cam["R"], dtype=float)
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
        raise ValueError(f"{seq}: camera['R'] is not a rotation")
    W, H = (int(v) for v in cam["size"])
    return W, H


def select_frames(seq: ActivitySequence, idx) -> ActivitySequence:
    """The sequence cut down to the frames ``idx`` (1-D indices), annotations included."""
    idx = np.asarray(idx, dtype=int)
    if idx.ndim != 1 or len(idx) == 0 or idx.min() < 0 or idx.max() >= seq.n_frames:
        raise ValueError(f"frames must be indices in 0..{seq.n_frames - 1}, got {idx}")
    changes = {name: getattr(seq, name)[idx] for name in _PER_FRAME}
    if seq.frames is not None:
        changes["frames"] = seq.frames[idx]
    return dataclasses.replace(seq, **changes)


def dominant_sequence(seq: ActivitySequence, every: int | None = None) -> ActivitySequence:
    """Dataset *A'* from a dataset *A* sequence (thesis §2.7).

    The same frames, boxes, poses and tracks; in each frame every present person is labelled
    with the activity of the largest group *in view* (persons with a box;
    :func:`~hri_workbench.activity.labels.dominant_labels`), or of the largest group present
    when nobody is in view; annotated every ``every`` frames (default 3).
    """
    if seq.dataset != "A":
        raise ValueError(f"dominant_sequence needs a dataset 'A' sequence, got {seq.dataset!r}")
    every = ANNOTATION_EVERY["A'"] if every is None else check_int(every, "every", low=1)
    present, view = seq.present, seq.in_view
    in_view = dominant_labels(np.where(view, seq.activity, -1), seq.group).max(axis=1)
    anyone = dominant_labels(seq.activity, seq.group).max(axis=1)
    label = np.where(in_view >= 0, in_view, anyone)
    activity = np.where(present, label[:, None], -1)
    annotated = np.zeros(seq.n_frames, dtype=bool)
    annotated[::every] = True
    name = "A'" + seq.name[1:] if seq.name.startswith("A") else seq.name
    return dataclasses.replace(seq, dataset="A'", activity=activity, annotated=annotated,
                               name=name)  # fmt: skip
