r"""Loader of the LFW + NET facial-point data of Sun et al. [166] (thesis §5.4.4, §6.2.2).

Layout (``train.zip`` from the authors' page unpacks to)::

    lfw_5590/Aaron_Eckhart_0001.jpg ...   5590 LFW faces
    net_7876/0000.jpg ...                 7876 faces from the web
    trainImageList.txt                    10000 lines: the training part of [166]
    testImageList.txt                     3466 lines: its test part

Each list line is ``path x_left x_right y_top y_bottom x1 y1 … x5 y5``: the image (relative, with
``\\`` or ``/``), the face box, and the five points in the file's order (left eye, right eye,
nose, left and right mouth corner: :data:`hri_workbench.data.faces.head.LANDMARK_NAMES`).

:func:`load` returns :class:`~hri_workbench.data.faces.HeadPoseData`, the object of the
synthetic face crops of chapter 5 (:func:`hri_workbench.data.faces.crop_faces`): each image cut
to a square around its face box (side · (1 + 2 · ``margin``)), resized to ``image_size``,
the landmarks and box mapped alike; ``pose`` NaN (not annotated); ``visible`` True where the
point lies inside the crop; ``identity`` the LFW person (from the file name) or, for NET, the
image itself. The failure threshold of §5.4.4 is 5 % of the box width (``face_width``).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..progress import progress_bar
from ._real import DataFormatError, crop_square, find_root, need, numbers, read_image, rows

__all__ = ["LISTS", "load", "read_list"]

#: The partition of [166]: the list file of each part.
LISTS = {"train": "trainImageList.txt", "test": "testImageList.txt"}
_LFW_NAME = re.compile(r"^(.*)_\d+$")


def read_list(path) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """One list file: (relative image path, box (x0, y0, x1, y1), points (5, 2)) per line."""
    path = need(path, "LFW+NET image list")
    out = []
    for lineno, fields in rows(path):
        where = f"{path}:{lineno}"
        if len(fields) != 15:
            raise DataFormatError(
                f"{where}: expected 15 fields (path, 4 box values, 10 point coordinates), "
                f"got {len(fields)}"
            )
        values = numbers(fields[1:], where, "box and points")
        xl, xr, yt, yb = values[:4]
        if xr <= xl or yb <= yt:
            raise DataFormatError(f"{where}: empty face box (x {xl}..{xr}, y {yt}..{yb})")
        out.append(
            (fields[0].replace("\\", "/"), np.array([xl, yt, xr, yb]), values[4:].reshape(5, 2))
        )
    return out


def _identity(rel: str) -> str:
    folder, _, stem = rel.rpartition("/")
    stem = stem.rsplit(".", 1)[0]
    m = _LFW_NAME.match(stem)
    return m.group(1) if folder.startswith("lfw") and m else rel


def load(
    root,
    part: str = "train",
    image_size: int = 64,
    margin: float = 0.15,
    limit: int | None = None,
    progress: bool = False,
):
    """Read one part of [166]'s partition into :class:`~hri_workbench.data.faces.HeadPoseData`.

    Parameters
    ----------
    root : str or Path
        The unpacked data set (the folder holding ``trainImageList.txt``, or ``train/`` above it).
    part : {"train", "test", "all"}
    image_size : int
    margin : float
        Border around the face box, as a fraction of its larger side.
    limit : int, optional
        At most this many images (the first lines), for a quick look.
    progress : bool
    """
    from .faces.dataset import HeadPoseData

    if part not in (*LISTS, "all"):
        raise ValueError(f"part must be 'train', 'test' or 'all', got {part!r}")
    base = find_root(root, LISTS["train"], "LFW+NET data", also=("train",))
    lines = []
    for name in LISTS if part == "all" else [part]:
        lines += read_list(base / LISTS[name])
    lines = lines[:limit]
    n = len(lines)
    images = np.empty((n, image_size, image_size, 3), np.uint8)
    landmarks = np.empty((n, 5, 2), np.float32)
    bbox = np.empty((n, 4), np.float32)
    people = {}
    identity = np.empty(n, np.int32)
    for i, (rel, box, points) in enumerate(
        progress_bar(lines, desc="LFW+NET faces", disable=not progress)
    ):
        image = read_image(base / Path(rel))
        images[i], to_crop = crop_square(image, box, image_size, margin)
        landmarks[i] = to_crop(points)
        bbox[i] = to_crop(box.reshape(2, 2)).ravel()
        identity[i] = people.setdefault(_identity(rel), len(people))
    visible = np.all((landmarks >= 0) & (landmarks < image_size), axis=2)
    return HeadPoseData(
        images=images,
        pose=np.full((n, 3), np.nan, np.float32),
        landmarks=landmarks,
        visible=visible,
        bbox=bbox,
        identity=identity,
    )
