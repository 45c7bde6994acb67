"""Loader of the McGill real-world face video database (Demirkus et al. [38]; thesis §5.4.3).

60 videos (one person each), of which 35 are public (§5.4.3); the yaw of the head is annotated
in every frame, between −90° and 90°, by the two-step procedure of [38]: a model proposes the most
probable angle with a confidence, and a human annotator picks the final label among the
plausible values. The labels are therefore not perfect, which is why §5.4.3 uses the set to
compare robust regressions.

Expected layout (one folder per video; **this layout could not be checked against a copy of
the data set**, which the project never had: a user whose copy differs converts it to this, or
extends the loader)::

    <video>/yaw.txt            one line per annotated frame: ``<image file> <yaw in degrees>``
    <video>/<image file> ...   the frames the lines name (any image format PIL reads)

:func:`load` returns :class:`~hri_workbench.data.faces.HeadPoseData`, the object of the
synthetic ``yaw`` heads chapter 5 uses in its place: ``pose`` = (NaN, yaw, NaN) in the
workbench's convention (yaw > 0: the head turns to its own left), the frame centred in a black
square and resized to ``image_size``, ``landmarks`` NaN, ``identity`` the video (the thesis's
7-fold cross-validation is by video: :func:`hri_workbench.data.faces.splits.identity_folds`).
"""

from __future__ import annotations

import numpy as np

from ..progress import progress_bar
from ._real import DataFormatError, crop_square, need, numbers, read_image, rows

__all__ = ["load", "read_yaw"]


def read_yaw(path) -> list[tuple[str, float]]:
    """A ``yaw.txt``: (image file, yaw in degrees) per line; yaw must be within ±90°."""
    path = need(path, "McGill yaw annotations (yaw.txt)")
    out = []
    for lineno, fields in rows(path):
        where = f"{path}:{lineno}"
        if len(fields) != 2:
            raise DataFormatError(
                f"{where}: expected '<image file> <yaw>', got {len(fields)} fields"
            )
        (yaw,) = numbers(fields[1:], where, "yaw")
        if not -90 <= yaw <= 90:
            raise DataFormatError(f"{where}: yaw {yaw} outside [-90, 90] degrees")
        out.append((fields[0], float(yaw)))
    return out


def load(root, image_size: int = 64, limit: int | None = None, progress: bool = False):
    """Read every video folder under ``root`` into :class:`HeadPoseData`."""
    from pathlib import Path

    from .faces.dataset import HeadPoseData

    root = Path(root)
    if not root.is_dir():
        raise FileNotFoundError(f"McGill data: no such folder {root}")
    videos = sorted(p for p in root.iterdir() if p.is_dir() and (p / "yaw.txt").is_file())
    if not videos:
        raise FileNotFoundError(
            f"McGill data: no video folder with a yaw.txt in {root} (expected <video>/yaw.txt)"
        )
    items = [(v, i, f, y) for i, v in enumerate(videos) for f, y in read_yaw(v / "yaw.txt")[:limit]]
    n = len(items)
    images = np.empty((n, image_size, image_size, 3), np.uint8)
    for j, (video, _, name, _) in enumerate(
        progress_bar(items, desc="McGill frames", disable=not progress)
    ):
        image = read_image(need(video / name, f"McGill frame named in {video / 'yaw.txt'}"))
        h, w = image.shape[:2]
        images[j], _ = crop_square(image, (0, 0, w, h), image_size)
    pose = np.full((n, 3), np.nan, np.float32)
    pose[:, 1] = [y for *_, y in items]
    return HeadPoseData(
        images=images,
        pose=pose,
        landmarks=np.full((n, 5, 2), np.nan, np.float32),
        visible=np.zeros((n, 5), bool),
        bbox=np.tile(np.array([0, 0, image_size, image_size], np.float32), (n, 1)),
        identity=np.array([i for _, i, _, _ in items], np.int32),
    )
