"""Loader of the Cross-Age Celebrity Dataset, CACD (Chen et al. [21]; thesis §5.4.2).

Layout (``CACD2000.tar.gz`` unpacks to)::

    CACD2000/14_Aaron_Johnson_0001.jpg ...    163,446 face images of 2,000 celebrities

Each file name is ``<age>_<name>_<NNNN>.jpg``: the age label (the picture's year minus the
year of birth, annotated automatically, hence noisy, §5.4.2) and the celebrity. The loader reads
the labels from the names (the metadata file ``celebrity2000_meta.mat`` holds the same ages and
is not needed).

§5.4.2 splits the celebrities into 1800 for training, 80 for validation and 120 for testing
(the latter two manually cleaned). The archive does not list which celebrity is in which part;
``split_file`` (one ``<name> <train|val|test>`` line per celebrity, ``name`` as in the file
names) gives it, and :func:`hri_workbench.data.faces.identity_split` draws an
identity-disjoint one otherwise.

:func:`load` returns :class:`AgeData`: images (centred in a black square, resized), ages, the
celebrity as ``identity`` and the part.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from ..progress import progress_bar
from ._real import DataFormatError, crop_square, find_root, need, read_image, rows
from .rows import ImageRows

__all__ = ["AgeData", "load", "parse_name", "read_split"]

_NAME = re.compile(r"^(\d+)_(.+)_(\d{4})\.jpg$")
_PARTS = ("train", "val", "test")


@dataclass
class AgeData(ImageRows):
    """Face images and their age labels (numpy arrays, one row per image).

    Attributes
    ----------
    images : uint8 array (N, S, S, 3)
    age : float32 array (N,)
        Years.
    identity : int32 array (N,)
        The celebrity (index into ``names``).
    part : str array (N,)
        ``train``, ``val``, ``test``, or ``""`` when no split file was given.
    """

    images: np.ndarray
    age: np.ndarray
    identity: np.ndarray
    part: np.ndarray

    def __post_init__(self):
        self._check_rows()


def parse_name(file_name: str) -> tuple[int, str]:
    """(age, celebrity) of a CACD file name; DataFormatError naming it otherwise."""
    m = _NAME.match(file_name)
    if not m:
        raise DataFormatError(f"{file_name}: not a CACD file name (<age>_<name>_<NNNN>.jpg)")
    return int(m.group(1)), m.group(2)


def read_split(path) -> dict[str, str]:
    """A split file: celebrity → part."""
    path = need(path, "CACD split file")
    out = {}
    for lineno, fields in rows(path):
        if len(fields) != 2 or fields[1] not in _PARTS:
            raise DataFormatError(
                f"{path}:{lineno}: expected '<name> train|val|test', got {' '.join(fields)!r}"
            )
        out[fields[0]] = fields[1]
    return out


def load(root, image_size: int = 64, split_file=None, limit=None, progress: bool = False):
    """Read the CACD images into :class:`AgeData` (sorted by file name)."""
    base = find_root(root, "CACD2000", "CACD data")
    folder = base / "CACD2000"
    files = sorted(p for p in folder.iterdir() if p.suffix.lower() == ".jpg")
    if not files:
        raise DataFormatError(f"{folder}: no .jpg image (expected CACD2000/<age>_<name>_NNNN.jpg)")
    files = files[:limit]
    labels = [parse_name(p.name) for p in files]
    parts = read_split(split_file) if split_file is not None else None
    names = sorted({name for _, name in labels})
    index = {name: i for i, name in enumerate(names)}
    n = len(files)
    images = np.empty((n, image_size, image_size, 3), np.uint8)
    for i, path in enumerate(progress_bar(files, desc="CACD", disable=not progress)):
        image = read_image(path)
        h, w = image.shape[:2]
        images[i], _ = crop_square(image, (0, 0, w, h), image_size)
    if parts is not None:
        unknown = [name for name in names if name not in parts]
        if unknown:
            raise DataFormatError(
                f"{split_file}: no part for {unknown[0]!r} (and {len(unknown) - 1} more)"
            )
    part = np.array([parts[name] if parts else "" for _, name in labels], dtype="<U5")
    return AgeData(
        images=images,
        age=np.array([a for a, _ in labels], np.float32),
        identity=np.array([index[name] for _, name in labels], np.int32),
        part=part,
    )
