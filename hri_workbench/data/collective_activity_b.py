"""Loader of the collective activity "dataset B" of Choi & Savarese [22] (thesis §2.7).

33 videos, 6 activities (gathering, talking, dismissal, walking together, chasing, queueing), one
activity at a time per frame, one frame in three annotated, the 8 poses of dataset A.

Expected layout, the one of dataset A (:mod:`hri_workbench.activity.loaders`) with B's activity
codes (**this layout could not be checked against a copy of the data set**, which the project
never had; a copy that differs must be converted to it)::

    seqNN/annotations.txt    frame x y w h activity pose   (whitespace-separated integers)

``activity`` is a code 1-6 in the order of :data:`hri_workbench.activity.labels.ACTIVITIES`
``["B"]``, ``pose`` a code 1-8 (right, front-right, front, front-left, left, back-left, back,
back-right). :func:`load` returns, per sequence, the same table as dataset A's loader
(:func:`hri_workbench.activity.loaders.read_annotations`): ``frame x y w h action pose
action_index pose_index``.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd

from ..activity.labels import ACTIVITIES, POSES
from ._real import DataFormatError, rows

__all__ = ["ACTION_CODES", "load", "read_annotations"]

ACTION_CODES = dict(enumerate(ACTIVITIES["B"], start=1))
_SEQ = re.compile(r"seq(\d+)$")


def read_annotations(path) -> pd.DataFrame:
    """One ``annotations.txt`` of dataset B (see the module's docstring)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"dataset B annotations are missing: looked for {path}")
    out = []
    for lineno, fields in rows(path):
        where = f"{path}:{lineno}"
        if len(fields) != 7:
            raise DataFormatError(f"{where}: expected 7 integers, got {len(fields)} fields")
        try:
            frame, x, y, w, h, action, pose = (int(f) for f in fields)
        except ValueError:
            raise DataFormatError(f"{where}: a field is not an integer: {fields}") from None
        if action not in ACTION_CODES:
            raise DataFormatError(f"{where}: unknown activity code {action} (1-6)")
        if not 1 <= pose <= len(POSES):
            raise DataFormatError(f"{where}: unknown pose code {pose} (1-8)")
        if w < 0 or h < 0 or frame < 0:
            raise DataFormatError(f"{where}: negative frame or box size")
        out.append((frame, x, y, w, h, action, pose))
    arr = np.array(out, dtype=np.int64).reshape(-1, 7)
    return pd.DataFrame(
        {
            "frame": arr[:, 0],
            "x": arr[:, 1],
            "y": arr[:, 2],
            "w": arr[:, 3],
            "h": arr[:, 4],
            "action": pd.Series([ACTION_CODES[c] for c in arr[:, 5]], dtype=object),
            "pose": pd.Series([POSES[c - 1] for c in arr[:, 6]], dtype=object),
            "action_index": arr[:, 5] - 1,
            "pose_index": arr[:, 6] - 1,
        }
    )


def load(root) -> dict[str, pd.DataFrame]:
    """Every ``seqNN/annotations.txt`` under ``root`` (or ``root/<one folder>/``), by sequence."""
    root = Path(root)
    if not root.is_dir():
        raise FileNotFoundError(f"dataset B: no such folder {root}")
    candidates = [root, *sorted(p for p in root.iterdir() if p.is_dir())]
    for folder in candidates:
        seqs = [p for p in folder.iterdir() if p.is_dir() and _SEQ.match(p.name)]
        if seqs:
            break
    else:
        raise FileNotFoundError(f"dataset B: no seqNN folder in {root} nor one level below")
    seqs.sort(key=lambda p: int(_SEQ.match(p.name).group(1)))
    return {p.name: read_annotations(p / "annotations.txt") for p in seqs}
