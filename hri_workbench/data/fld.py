"""Loader of DeepFashion's Fashion Landmark Detection benchmark, FLD (Liu et al. [107]; §5.4.1).

Not to be confused with the "FLD" of chapter 6 (the LFW + NET faces, :mod:`.lfw_net`). Layout
of the benchmark once its archives are unpacked::

    img/<category>/img_00000001.jpg ...      the images (longer side 300 px)
    Anno/list_landmarks.txt                   line 1: the count; line 2: the header; then
        image_name clothes_type variation_type  v1 x1 y1  v2 x2 y2 ... (up to 8 triples)
    Eval/list_eval_partition.txt              line 1: the count; line 2: the header; then
        image_name evaluation_status          (train, val or test: the official split)

``clothes_type`` is 1 (upper body: 6 landmarks, left/right collar, sleeve, hem), 2 (lower body:
4, left/right waistline and hem) or 3 (full body: 8, collar, sleeve, waistline, hem);
visibility ``v`` is 0 (visible), 1 (occluded) or 2 (truncated, outside the image). A line may
carry fewer triples than 8 (only its type's) or be padded with zeros to 8.

:func:`load` returns :class:`FashionLandmarkData` (the chapter's data object: images and
landmarks, one row per image, as :class:`~hri_workbench.data.faces.HeadPoseData` has for faces).
The thesis split each subset at random into 5K test, 5K validation and about 40K training images
(§5.4.1); the official partition is in ``part`` and a random one can be drawn from the rows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..progress import progress_bar
from ._real import DataFormatError, crop_square, find_root, need, numbers, read_image, rows
from .rows import ImageRows

__all__ = [
    "LANDMARKS",
    "SUBSETS",
    "FashionLandmarkData",
    "load",
    "read_landmarks",
    "read_partition",
]

#: clothes_type code of each subset.
SUBSETS = {"upper": 1, "lower": 2, "full": 3}
#: The landmarks of each subset, in the file's order (Tables 5.1 and 5.2).
LANDMARKS = {
    "upper": ("L collar", "R collar", "L sleeve", "R sleeve", "L hem", "R hem"),
    "lower": ("L waistline", "R waistline", "L hem", "R hem"),
    "full": (
        *("L collar", "R collar", "L sleeve", "R sleeve"),
        *("L waistline", "R waistline", "L hem", "R hem"),
    ),
}
_PARTS = ("train", "val", "test")


@dataclass
class FashionLandmarkData(ImageRows):
    """FLD images of one subset and their landmarks (numpy arrays, one row per image).

    Attributes
    ----------
    images : uint8 array (N, S, S, 3)
        The image centred in a black square, resized to S.
    landmarks : float32 array (N, K, 2)
        (x, y) pixels in the square image; K = 6, 4 or 8 (:data:`LANDMARKS`).
    visibility : int8 array (N, K)
        0 visible, 1 occluded, 2 truncated (the file's codes).
    part : str array (N,)
        ``train``, ``val`` or ``test`` (the official partition).
    """

    images: np.ndarray
    landmarks: np.ndarray
    visibility: np.ndarray
    part: np.ndarray

    def __post_init__(self):
        self._check_rows()

    @property
    def visible(self) -> np.ndarray:
        """Landmarks with visibility 0."""
        return self.visibility == 0


def read_landmarks(path) -> dict[str, tuple[int, np.ndarray, np.ndarray]]:
    """``list_landmarks.txt``: image name → (clothes_type, visibility (K,), points (K, 2))."""
    path = need(path, "FLD landmark list (Anno/list_landmarks.txt)")
    out = {}
    for lineno, fields in rows(path, skip=2):
        where = f"{path}:{lineno}"
        if len(fields) < 3 or (len(fields) - 3) % 3:
            raise DataFormatError(
                f"{where}: expected image_name clothes_type variation_type and triples "
                f"(visibility x y), got {len(fields)} fields"
            )
        values = numbers(fields[1:], where, "landmarks")
        kind = int(values[0])
        if kind not in SUBSETS.values():
            raise DataFormatError(f"{where}: unknown clothes_type {fields[1]!r} (1, 2 or 3)")
        k = len(LANDMARKS[next(s for s, c in SUBSETS.items() if c == kind)])
        triples = values[2:].reshape(-1, 3)
        if len(triples) < k or np.any(triples[k:] != 0):
            raise DataFormatError(
                f"{where}: clothes_type {kind} has {k} landmarks, the line gives {len(triples)}"
            )
        vis = triples[:k, 0]
        if not np.all(np.isin(vis, (0, 1, 2))):
            raise DataFormatError(f"{where}: visibility must be 0, 1 or 2, got {vis.tolist()}")
        out[fields[0]] = (kind, vis.astype(np.int8), triples[:k, 1:])
    return out


def read_partition(path) -> dict[str, str]:
    """``list_eval_partition.txt``: image name → ``train`` / ``val`` / ``test``."""
    path = need(path, "FLD partition (Eval/list_eval_partition.txt)")
    out = {}
    for lineno, fields in rows(path, skip=2):
        if len(fields) != 2 or fields[1] not in _PARTS:
            raise DataFormatError(
                f"{path}:{lineno}: expected 'image_name train|val|test', got {' '.join(fields)!r}"
            )
        out[fields[0]] = fields[1]
    return out


def load(
    root,
    subset: str = "upper",
    image_size: int = 64,
    limit: int | None = None,
    progress: bool = False,
) -> FashionLandmarkData:
    """Read one FLD subset (``upper``, ``lower`` or ``full``) into :class:`FashionLandmarkData`."""
    if subset not in SUBSETS:
        raise ValueError(f"subset must be one of {tuple(SUBSETS)}, got {subset!r}")
    base = find_root(root, "Anno/list_landmarks.txt", "FLD data", also=("FLD",))
    marks = read_landmarks(base / "Anno" / "list_landmarks.txt")
    parts = read_partition(base / "Eval" / "list_eval_partition.txt")
    names = [name for name, (kind, _, _) in marks.items() if kind == SUBSETS[subset]][:limit]
    missing = [n for n in names if n not in parts]
    if missing:
        raise DataFormatError(
            f"{base / 'Eval' / 'list_eval_partition.txt'}: no partition for {missing[0]!r} "
            f"(and {len(missing) - 1} more)"
        )
    k = len(LANDMARKS[subset])
    n = len(names)
    images = np.empty((n, image_size, image_size, 3), np.uint8)
    landmarks = np.empty((n, k, 2), np.float32)
    visibility = np.empty((n, k), np.int8)
    for i, name in enumerate(progress_bar(names, desc=f"FLD {subset}", disable=not progress)):
        image = read_image(base / name)
        h, w = image.shape[:2]
        images[i], to_crop = crop_square(image, (0, 0, w, h), image_size)
        _, visibility[i], points = marks[name]
        landmarks[i] = to_crop(points)
    return FashionLandmarkData(
        images=images,
        landmarks=landmarks,
        visibility=visibility,
        part=np.array([parts[n] for n in names], dtype="<U5"),
    )
