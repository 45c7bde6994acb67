"""AVDIAR's on-disk layout and its loader, for the recorded gaze environment of §3.6.1.

The thesis evaluates its gaze controller on AVDIAR (ref. [56], §3.6.1): multi-party sequences
filmed by one static wide camera with four microphones, annotated with face boxes and who speaks
when. :func:`load` reads a root in AVDIAR's layout, as it is distributed (learned from public
code that reads it: folders ``SeqNN-kP-SxMy``, ``Video/<seq>_CAM1.mp4``,
``GroundTruth/face_bb.txt`` and ``GroundTruth/speakers.rttm``), plus two files of ours that
the environment needs and AVDIAR does not ship, and one optional root file::

    <root>/
        info.json                      (ours, optional) {"width": 1920, "height": 1080, "fps": 25}
        splits.json                    (ours, optional) {"train": [names], "test": [names]}
        Seq01-1P-S0M1/
            Video/Seq01-1P-S0M1_CAM1.mp4   not read here (a frame may be given as
                                            Video/frame_<n>.png for Fig. 3.6)
            GroundTruth/face_bb.txt        AVDIAR: ``frame,person,left,top,width,height``
            GroundTruth/speakers.rttm      AVDIAR: ``SPEAKER <seq> 1 <onset s> <duration s>
                                            <NA> <NA> speaker<person> <NA>``
            GroundTruth/poses.csv          ours, optional: ``frame,person,x_0,y_0,s_0,…,x_17,
                                            y_17,s_17`` (the 18 landmarks of
                                            :data:`~hri_workbench.gaze.geometry.LANDMARKS`,
                                            s_j = 1 when detected; a pose estimator's output,
                                            ref. [18], which is what the thesis ran on AVDIAR)
            GroundTruth/ssl.csv            ours, optional: ``frame,x,y``, one line per speech
                                            direction a sound-source localiser detected, as
                                            the image point it points at

Frame numbers index the video's frames as written; coordinates are pixels of the source video
(``info.json``'s size, AVDIAR's 1920 × 1080 when it is absent) and are rescaled to ``size``
(1024 × 640, the down-sampled frames of §3.6.3). Where ``poses.csv`` is absent (real AVDIAR
before a pose estimator has been run on it), the face landmarks are placed in each face box
(nose at its centre, eyes and ears around it) and the limbs are absent; where ``ssl.csv`` is
absent, the speech directions are the face-box centres of the persons who speak (rttm), an
oracle localiser. ``splits.json`` lists the train and test sequences (the thesis: 16 and 10,
§3.6.3, without naming them); without it the sequences in name order are split 16 / rest.

Every line is checked: a malformed annotation raises :class:`AnnotationError` naming the file
and the line. :func:`make_synthetic` writes the synthetic analogue (:mod:`.avdiar_synth`) in
this layout.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path

import numpy as np

__all__ = [
    "LANDMARK_FLIP",
    "SIZE",
    "SOURCE_SIZE",
    "AnnotationError",
    "Sequence",
    "load",
    "make_synthetic",
    "sequence_names",
    "write_sequence",
]

#: The frames' size after the down-sampling of §3.6.3 (width, height).
SIZE = (1024, 640)
#: AVDIAR's video size, used when a root has no ``info.json``.
SOURCE_SIZE = (1920, 1080)
FPS = 25
J = 18
#: The landmark a horizontal flip turns each landmark into (right ↔ left), OpenPose order.
LANDMARK_FLIP = np.array([0, 1, 5, 6, 7, 2, 3, 4, 11, 12, 13, 8, 9, 10, 15, 14, 17, 16])
_FACE = (0, 14, 15, 16, 17)
_SEQ_NAME = re.compile(r"^Seq\d+-\d+P-S\dM\d$")
_TRAIN_DEFAULT = 16


class AnnotationError(ValueError):
    """A malformed annotation file; the message names the file and the line."""


@dataclass(frozen=True)
class Sequence:
    """One recorded sequence, per frame, in pixels of a ``width`` × ``height`` frame.

    Attributes
    ----------
    name : str
    width, height : int
    fps : float
    landmarks : float32 array (T, P, 18, 2)
        Image positions (x right, y down) of every person's 18 landmarks; NaN where absent.
    detected : bool array (T, P, 18)
        The landmarks the pose estimator detected.
    faces : float32 array (T, P, 4)
        Face boxes ``left, top, width, height``; NaN where no box.
    speaking : bool array (T, P)
        Who speaks (``speakers.rttm``).
    sources : float32 array (T, S, 2)
        The detected speech directions as image points; NaN rows where fewer than S.
    persons : int array (P,)
        The annotation's person numbers.
    flipped : bool
        Whether this is the horizontally flipped copy (video and audio maps, §3.6.3).
    """

    name: str
    width: int
    height: int
    fps: float
    landmarks: np.ndarray
    detected: np.ndarray
    faces: np.ndarray
    speaking: np.ndarray
    sources: np.ndarray
    persons: np.ndarray
    flipped: bool = False

    @property
    def n_frames(self) -> int:
        """T, the frames of the sequence."""
        return int(self.landmarks.shape[0])

    @property
    def n_persons(self) -> int:
        """P, the persons annotated."""
        return int(self.landmarks.shape[1])

    def flip(self) -> Sequence:
        """The horizontally flipped sequence (§3.6.3): x → width − x, left and right swapped."""
        w = np.float32(self.width)
        lm = self.landmarks[:, :, LANDMARK_FLIP].copy()
        lm[..., 0] = w - lm[..., 0]
        faces = self.faces.copy()
        faces[..., 0] = w - faces[..., 0] - faces[..., 2]
        src = self.sources.copy()
        src[..., 0] = w - src[..., 0]
        return replace(
            self,
            landmarks=lm,
            detected=self.detected[:, :, LANDMARK_FLIP].copy(),
            faces=faces,
            sources=src,
            flipped=not self.flipped,
        )


# ------------------------------------------------------------------------------------------
# parsing, with errors that name the file and the line


def _rows(path: Path, columns: int, what: str, min_columns: int | None = None) -> np.ndarray:
    """The numeric rows of a comma-separated file, (n, columns) float64.

    Fast path ``np.loadtxt``; on any failure the file is read line by line to name the bad one.
    """
    try:
        data = np.loadtxt(path, delimiter=",", ndmin=2, dtype=np.float64)
        if data.size == 0:
            return np.zeros((0, columns))
        if data.shape[1] == columns and np.isfinite(data).all():
            return data
    except (ValueError, IndexError):
        pass
    rows = []
    with open(path, encoding="utf-8") as f:
        for lineno, line in enumerate(f, 1):
            text = line.strip()
            if not text:
                continue
            fields = text.split(",")
            if len(fields) != columns:
                raise AnnotationError(
                    f"{path}:{lineno}: expected {columns} comma-separated numbers ({what}), "
                    f"got {len(fields)}: {text[:80]!r}"
                )
            try:
                values = [float(v) for v in fields]
            except ValueError:
                raise AnnotationError(
                    f"{path}:{lineno}: not a number among {what}: {text[:80]!r}"
                ) from None
            if not np.isfinite(values).all():
                raise AnnotationError(f"{path}:{lineno}: non-finite value: {text[:80]!r}")
            rows.append(values)
    return np.asarray(rows, dtype=np.float64).reshape(-1, columns)


def _check_index(path: Path, data: np.ndarray, col: int, what: str) -> np.ndarray:
    v = data[:, col] if len(data) else np.zeros(0)
    bad = np.flatnonzero((v != np.round(v)) | (v < 0))
    if len(bad):
        # line numbers of non-empty lines: find the bad row's line in the file
        raise AnnotationError(
            f"{path}:{_line_of(path, bad[0])}: {what} must be a non-negative integer, "
            f"got {v[bad[0]]}"
        )
    return v.astype(np.int64)


def _line_of(path: Path, row: int) -> int:
    with open(path, encoding="utf-8") as f:
        seen = -1
        for lineno, line in enumerate(f, 1):
            if line.strip():
                seen += 1
                if seen == row:
                    return lineno
    return row + 1


def _read_rttm(path: Path, fps: float) -> list[tuple[int, int, int]]:
    """(person, first frame, last frame) of each speech turn of an rttm file."""
    turns = []
    with open(path, encoding="utf-8") as f:
        for lineno, line in enumerate(f, 1):
            words = line.split()
            if not words or words[0] != "SPEAKER":
                continue  # SPKR-INFO and other records
            if len(words) < 8:
                raise AnnotationError(
                    f"{path}:{lineno}: an rttm SPEAKER line has at least 8 fields, got "
                    f"{len(words)}: {line.strip()[:80]!r}"
                )
            match = re.search(r"(\d+)$", words[7])
            try:
                onset, duration = float(words[3]), float(words[4])
            except ValueError:
                onset = duration = float("nan")
            if match is None or not (np.isfinite(onset) and np.isfinite(duration)):
                raise AnnotationError(
                    f"{path}:{lineno}: expected 'SPEAKER <file> <channel> <onset> <duration> "
                    f"<NA> <NA> speaker<n> ...', got {line.strip()[:80]!r}"
                )
            if duration < 0 or onset < 0:
                raise AnnotationError(f"{path}:{lineno}: negative onset or duration")
            first = int(np.floor(onset * fps))
            turns.append((int(match.group(1)), first, int(np.ceil((onset + duration) * fps))))
    return turns


def _info(root: Path) -> dict:
    path = root / "info.json"
    info = {"width": SOURCE_SIZE[0], "height": SOURCE_SIZE[1], "fps": FPS}
    if path.exists():
        try:
            info.update(json.loads(path.read_text()))
        except json.JSONDecodeError as exc:
            raise AnnotationError(f"{path}:{exc.lineno}: {exc.msg}") from None
    return info


def sequence_names(root, split: str = "all") -> list[str]:
    """The sequences of ``split`` ("train", "test" or "all") under ``root``."""
    root = Path(root)
    if split not in ("train", "test", "all"):
        raise ValueError(f"split must be 'train', 'test' or 'all', got {split!r}")
    if not root.is_dir():
        raise FileNotFoundError(f"no AVDIAR root at {root}")
    names = sorted(d.name for d in root.iterdir() if d.is_dir() and _SEQ_NAME.match(d.name))
    path = root / "splits.json"
    if path.exists():
        try:
            splits = json.loads(path.read_text())
        except json.JSONDecodeError as exc:
            raise AnnotationError(f"{path}:{exc.lineno}: {exc.msg}") from None
        for key in ("train", "test"):
            missing = sorted(set(splits.get(key, [])) - set(names))
            if missing:
                raise AnnotationError(f"{path}: {key} names missing sequences {missing}")
    else:
        splits = {"train": names[:_TRAIN_DEFAULT], "test": names[_TRAIN_DEFAULT:]}
    if split == "all":
        return [n for n in names if n in set(splits["train"]) | set(splits["test"])]
    return list(splits[split])


def _read_sequence(folder: Path, info: dict, size: tuple[int, int]) -> Sequence:
    gt = folder / "GroundTruth"
    sx, sy = size[0] / float(info["width"]), size[1] / float(info["height"])
    fps = float(info["fps"])
    face_path = gt / "face_bb.txt"
    if not face_path.exists():
        raise FileNotFoundError(f"{face_path} is missing")
    faces = _rows(face_path, 6, "frame, person, left, top, width, height")
    pose_path = gt / "poses.csv"
    poses = (
        _rows(pose_path, 2 + 3 * J, "frame, person, then x, y, detected of 18 landmarks")
        if pose_path.exists()
        else np.zeros((0, 2 + 3 * J))
    )
    turns = _read_rttm(gt / "speakers.rttm", fps) if (gt / "speakers.rttm").exists() else []
    ssl_path = gt / "ssl.csv"
    ssl = _rows(ssl_path, 3, "frame, x, y") if ssl_path.exists() else None

    f_frame = _check_index(face_path, faces, 0, "the frame")
    f_person = _check_index(face_path, faces, 1, "the person")
    p_frame = _check_index(pose_path, poses, 0, "the frame") if len(poses) else f_frame[:0]
    p_person = _check_index(pose_path, poses, 1, "the person") if len(poses) else f_frame[:0]
    persons = np.unique(np.concatenate([f_person, p_person, [t[0] for t in turns]]).astype(int))
    last = [f_frame.max(initial=-1), p_frame.max(initial=-1)]
    if ssl is not None:
        last.append(_check_index(ssl_path, ssl, 0, "the frame").max(initial=-1))
    T, P = int(max(last)) + 1, len(persons)
    if T <= 0 or P == 0:
        raise AnnotationError(f"{face_path}: no annotated frame")
    slot = {int(p): i for i, p in enumerate(persons)}

    box = np.full((T, P, 4), np.nan, dtype=np.float32)
    box[f_frame, [slot[int(p)] for p in f_person]] = faces[:, 2:6] * [sx, sy, sx, sy]
    lm = np.full((T, P, J, 2), np.nan, dtype=np.float32)
    det = np.zeros((T, P, J), dtype=bool)
    if len(poses):
        v = poses[:, 2:].reshape(-1, J, 3)
        bad = np.flatnonzero(~np.isin(v[..., 2], (0.0, 1.0)).all(axis=1))
        if len(bad):
            raise AnnotationError(
                f"{pose_path}:{_line_of(pose_path, bad[0])}: a landmark's detected flag must be "
                "0 or 1"
            )
        slots = [slot[int(p)] for p in p_person]
        lm[p_frame, slots] = v[..., :2] * [sx, sy]
        det[p_frame, slots] = v[..., 2] > 0.5
    else:  # faces only: the face landmarks placed in each face box
        offsets = np.array([[0.5, 0.55], [0.35, 0.42], [0.65, 0.42], [0.1, 0.5], [0.9, 0.5]])
        have = ~np.isnan(box[..., 0])
        for j, (ox, oy) in zip(_FACE, offsets, strict=True):
            lm[..., j, 0] = box[..., 0] + ox * box[..., 2]
            lm[..., j, 1] = box[..., 1] + oy * box[..., 3]
            det[..., j] = have
    lm[~det] = np.nan

    speaking = np.zeros((T, P), dtype=bool)
    for person, first, stop in turns:
        speaking[max(first, 0) : min(stop, T), slot[person]] = True
    if ssl is not None:
        frames = ssl[:, 0].astype(np.int64)
        counts = np.bincount(frames, minlength=T)
        S = max(int(counts.max(initial=0)), 1)
        src = np.full((T, S, 2), np.nan, dtype=np.float32)
        order = np.argsort(frames, kind="stable")
        rank = np.arange(len(frames)) - np.searchsorted(frames[order], frames[order])
        src[frames[order], rank] = ssl[order, 1:3] * [sx, sy]
    else:  # an oracle localiser: the face-box centres of the speakers
        centre = np.stack([box[..., 0] + box[..., 2] / 2, box[..., 1] + box[..., 3] / 2], -1)
        src = np.where(speaking[..., None] & ~np.isnan(centre), centre, np.nan)
        src = src.astype(np.float32)
    return Sequence(
        name=folder.name,
        width=int(size[0]),
        height=int(size[1]),
        fps=fps,
        landmarks=lm,
        detected=det,
        faces=box,
        speaking=speaking,
        sources=src,
        persons=persons,
    )


@lru_cache(maxsize=8)
def _load_cached(root: str, split: str, size: tuple[int, int], flip: bool, stamp) -> tuple:
    base = Path(root)
    info = _info(base)
    seqs = [_read_sequence(base / name, info, size) for name in sequence_names(base, split)]
    if flip:
        seqs = seqs + [s.flip() for s in seqs]
    return tuple(seqs)


def load(root, split: str = "train", *, size=SIZE, flip: bool = False) -> list[Sequence]:
    """The sequences of ``split`` under an AVDIAR ``root`` (see the module docstring).

    Parameters
    ----------
    root : path
        A folder in AVDIAR's layout (the real data set, or :func:`make_synthetic`'s output).
    split : {"train", "test", "all"}
    size : (int, int)
        Frame size the coordinates are rescaled to, 1024 × 640 by default (§3.6.3).
    flip : bool
        Append the horizontally flipped copy of every sequence (video and audio maps, §3.6.3).

    Returns
    -------
    list of Sequence

    Raises
    ------
    FileNotFoundError
        No root, or a sequence without ``GroundTruth/face_bb.txt``.
    AnnotationError
        A malformed annotation (the message names the file and line).
    """
    root = Path(root).resolve()
    names = sequence_names(root, split)
    stamp = tuple(
        (p.name, p.stat().st_mtime_ns)
        for n in names
        for p in sorted((root / n / "GroundTruth").glob("*"))
    )
    width, height = (int(v) for v in size)
    return list(_load_cached(str(root), split, (width, height), bool(flip), stamp))


# ------------------------------------------------------------------------------------------
# writing (the synthetic analogue, converters)


def write_sequence(
    folder,
    *,
    landmarks: np.ndarray,
    detected: np.ndarray,
    faces: np.ndarray,
    speaking: np.ndarray,
    sources: np.ndarray,
    fps: float = FPS,
) -> Path:
    """Write one sequence's annotations in the layout :func:`load` reads; returns ``folder``.

    Arrays as :class:`Sequence`'s attributes (persons numbered 1 … P). Each file is written
    under a temporary name and renamed.
    """
    from ..io import write_atomic

    folder = Path(folder)
    gt = folder / "GroundTruth"
    P = speaking.shape[1]
    t, i = np.nonzero(~np.isnan(faces[..., 0]))
    face_rows = np.column_stack([t, i + 1, faces[t, i]])
    t, i = np.nonzero(detected.any(axis=2))
    lm = np.where(detected[..., None], landmarks, 0.0)[t, i]
    pose_rows = np.column_stack(
        [t, i + 1, np.concatenate([lm, detected[t, i][..., None]], -1).reshape(len(t), -1)]
    )
    t, s = np.nonzero(~np.isnan(sources[..., 0]))
    ssl_rows = np.column_stack([t, sources[t, s]])

    def saver(rows, fmt):
        return lambda tmp: np.savetxt(tmp, rows, fmt=fmt, delimiter=",")

    write_atomic(gt / "face_bb.txt", saver(face_rows, ["%d", "%d"] + ["%.1f"] * 4))
    write_atomic(gt / "poses.csv", saver(pose_rows, ["%d", "%d"] + ["%.1f", "%.1f", "%d"] * J))
    write_atomic(gt / "ssl.csv", saver(ssl_rows, ["%d", "%.1f", "%.1f"]))
    lines = []
    for p in range(P):
        on = np.concatenate([[False], speaking[:, p], [False]])
        starts = np.flatnonzero(on[1:] & ~on[:-1])
        stops = np.flatnonzero(~on[1:] & on[:-1])
        for a, b in zip(starts, stops, strict=True):
            lines.append(
                f"SPEAKER {folder.name} 1 {a / fps:.3f} {(b - a) / fps:.3f} <NA> <NA> "
                f"speaker{p + 1} <NA>"
            )
    write_atomic(gt / "speakers.rttm", lambda tmp: Path(tmp).write_text("\n".join(lines) + "\n"))
    return folder


def make_synthetic(root=None, **kwargs) -> Path:
    """Generate (or find in the cache) the synthetic AVDIAR analogue; returns its root.

    See :func:`.avdiar_synth.make_synthetic` for the parameters.
    """
    from .avdiar_synth import make_synthetic as _make

    return _make(root, **kwargs)
