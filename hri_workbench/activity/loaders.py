"""Reader of the Collective Activity Dataset's annotations (Choi et al. [25]; dataset A, §2.7).

The data set (manifest ``data_manifests/collective_activity.toml``) unpacks to
``ActivityDataset/seqNN/`` folders (seq01 … seq44), each with the video's frames
``frameNNNN.jpg`` and an ``annotations.txt`` of one line per annotated box::

    frame <TAB> x <TAB> y <TAB> w <TAB> h <TAB> action <TAB> pose

``frame`` is the (1-based) frame number, ``x, y`` the top-left corner and ``w, h`` the size of the
box in pixels, ``action`` a code 1-6 (1 = NA, 2 = crossing, 3 = waiting, 4 = queueing,
5 = walking, 6 = talking) and ``pose`` a code 1-8 (right, front-right, front, front-left, left,
back-left, back, back-right). Every 10th frame is labelled. Fields may be separated by tabs or
spaces; trailing whitespace, blank lines and CRLF line ends are accepted. Anything else (a wrong
number of fields, a non-integer, an unknown code, a negative size or frame) raises
:class:`AnnotationError` naming the file, the 1-based line and what is wrong.

The labels are mapped to the indices of the workbench's conventions
(``hri_workbench.activity.labels``): ``ACTIVITIES["A"]`` for the action (NA → -1) and
``POSES`` for the pose.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd

from .labels import ACTIVITIES, POSES

__all__ = [
    "ACTION_CODES",
    "ACTIVITIES_A",
    "POSES",
    "POSE_CODES",
    "AnnotationError",
    "annotation_boxes",
    "load_sequence_annotations",
    "read_annotations",
]

#: Dataset A's activities (:data:`hri_workbench.activity.labels.ACTIVITIES` ``["A"]``).
ACTIVITIES_A = ACTIVITIES["A"]

#: Codes of ``annotations.txt``.
ACTION_CODES = {1: "NA", 2: "crossing", 3: "waiting", 4: "queueing", 5: "walking", 6: "talking"}
POSE_CODES = dict(enumerate(POSES, start=1))

COLUMNS = ("frame", "x", "y", "w", "h", "action", "pose", "action_index", "pose_index")
_FIELDS = ("frame", "x", "y", "w", "h", "action", "pose")
_SEQ = re.compile(r"seq(\d+)$")


class AnnotationError(ValueError):
    """A malformed line of an ``annotations.txt`` (the message names the file and line)."""


def _codes(codes: dict[int, str]) -> str:
    return ", ".join(f"{k}={v}" for k, v in codes.items())


def read_annotations(path) -> pd.DataFrame:
    """Read one sequence's ``annotations.txt``.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    DataFrame with one row per line and the columns ``frame``, ``x``, ``y``, ``w``, ``h``
    (int64, pixels), ``action`` and ``pose`` (names: "NA" for action code 1),
    ``action_index`` (index into ``ACTIVITIES["A"]``, -1 for NA) and ``pose_index`` (index
    into ``POSES``), in the file's order.

    Raises
    ------
    AnnotationError
        ``"<path>:<line>: <what is wrong>"``.
    FileNotFoundError
        When the file does not exist.
    """
    path = Path(path)
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise AnnotationError(f"{path}: not a text file ({exc})") from exc
    rows = []
    for lineno, line in enumerate(text.splitlines(), start=1):  # \n, \r\n and \r
        fields = line.split()
        if not fields:
            continue
        where = f"{path}:{lineno}"
        if len(fields) != len(_FIELDS):
            raise AnnotationError(
                f"{where}: expected {len(_FIELDS)} fields ({' '.join(_FIELDS)}), "
                f"got {len(fields)}: {line.strip()!r}"
            )
        values = []
        for name, field in zip(_FIELDS, fields, strict=True):
            try:
                values.append(int(field))
            except ValueError:
                raise AnnotationError(
                    f"{where}: field '{name}' is not an integer: {field!r}"
                ) from None
        frame, x, y, w, h, action, pose = values
        if frame < 0:
            raise AnnotationError(f"{where}: negative frame number {frame}")
        if w < 0 or h < 0:
            raise AnnotationError(f"{where}: negative box size w={w}, h={h}")
        if action not in ACTION_CODES:
            raise AnnotationError(
                f"{where}: unknown action code {action} (known: {_codes(ACTION_CODES)})"
            )
        if pose not in POSE_CODES:
            raise AnnotationError(
                f"{where}: unknown pose code {pose} (known: {_codes(POSE_CODES)})"
            )
        rows.append((frame, x, y, w, h, action, pose))
    arr = np.array(rows, dtype=np.int64).reshape(-1, len(_FIELDS))
    action_name = [ACTION_CODES[c] for c in arr[:, 5]]
    return pd.DataFrame(
        {
            "frame": arr[:, 0],
            "x": arr[:, 1],
            "y": arr[:, 2],
            "w": arr[:, 3],
            "h": arr[:, 4],
            "action": pd.Series(action_name, dtype=object),
            "pose": pd.Series([POSE_CODES[c] for c in arr[:, 6]], dtype=object),
            "action_index": np.array(
                [ACTIVITIES_A.index(a) if a != "NA" else -1 for a in action_name], np.int64
            ),
            "pose_index": arr[:, 6] - 1,
        },
        columns=list(COLUMNS),
    )


def annotation_boxes(df: pd.DataFrame) -> np.ndarray:
    """The boxes of an annotation table as float (N, 4) [x0, y0, x1, y1] (the contract's)."""
    x, y = df["x"].to_numpy(float), df["y"].to_numpy(float)
    return np.stack([x, y, x + df["w"].to_numpy(float), y + df["h"].to_numpy(float)], axis=1)


def load_sequence_annotations(root) -> dict[str, pd.DataFrame]:
    """Read the ``annotations.txt`` of every ``seqNN`` folder under ``root``.

    Parameters
    ----------
    root : str or Path
        The unpacked data set: the folder holding the ``seqNN`` folders, or the folder above
        it that holds ``ActivityDataset/``.

    Returns
    -------
    dict mapping each folder name (``"seq01"``, …, in numeric order) to
    :func:`read_annotations`'s table.

    Raises
    ------
    FileNotFoundError
        When ``root`` holds no ``seqNN`` folder, or a ``seqNN`` folder has no annotations.txt.
    AnnotationError
        From :func:`read_annotations`.
    """
    root = Path(root)
    if not root.is_dir():
        raise FileNotFoundError(f"{root}: no such folder (the unpacked Collective Activity data)")

    def seqs(folder: Path) -> list[Path]:
        return [p for p in folder.iterdir() if p.is_dir() and _SEQ.match(p.name)]

    found = seqs(root)
    if not found and (root / "ActivityDataset").is_dir():
        found = seqs(root / "ActivityDataset")
    if not found:
        raise FileNotFoundError(
            f"{root}: no seqNN folder (expected seqNN/annotations.txt, or "
            "ActivityDataset/seqNN/annotations.txt)"
        )
    out = {}
    for folder in sorted(found, key=lambda p: (int(_SEQ.match(p.name).group(1)), p.name)):
        file = folder / "annotations.txt"
        if not file.is_file():
            raise FileNotFoundError(f"{file}: missing (every seqNN folder has annotations.txt)")
        out[folder.name] = read_annotations(file)
    return out
