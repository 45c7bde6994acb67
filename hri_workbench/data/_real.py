"""What the real-data loaders share: errors that name the file and line, image reading, crops.

Every loader of :mod:`hri_workbench.data` (``biwi``, ``lfw_net``, ``fld``, ``cacd``, ``mcgill``,
``parse``, ``collective_activity_b``) reads the files a registered data set unpacked to
(:func:`hri_workbench.data.registry.Registry.path`), and raises

- :class:`DataFormatError` (a :class:`ValueError`) for a malformed line: ``"<file>:<line>: what"``;
- :class:`FileNotFoundError` for a missing file: what is missing and where it was looked for;
- :class:`DataFormatError` for a wrong layout (the files are there but not in the expected folders).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np

__all__ = ["DataFormatError", "crop_square", "find_root", "need", "numbers", "read_image", "rows"]


class DataFormatError(ValueError):
    """A malformed annotation line or a wrong layout (the message names the file and line)."""


def need(path: Path, what: str) -> Path:
    """``path`` if it exists, else FileNotFoundError naming ``what`` and where it was looked for."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{what} is missing: looked for {path}")
    return path


def find_root(root, marker: str, what: str, also: Sequence[str] = ()) -> Path:
    """The folder under ``root`` (itself, or one of ``also`` below it) that holds ``marker``."""
    root = Path(root)
    if not root.is_dir():
        raise FileNotFoundError(f"{what}: no such folder {root}")
    tried = [root, *(root / a for a in also)]
    for folder in tried:
        if (folder / marker).exists():
            return folder
    looked = ", ".join(str(t / marker) for t in tried)
    raise FileNotFoundError(f"{what}: {marker} is missing (looked for {looked})")


def rows(path: Path, *, skip: int = 0) -> Iterator[tuple[int, list[str]]]:
    """(1-based line number, whitespace-split fields) of each non-blank line after ``skip``."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise DataFormatError(f"{path}: not a text file ({exc})") from None
    for lineno, line in enumerate(text.splitlines(), start=1):
        if lineno <= skip:
            continue
        fields = line.split()
        if fields:
            yield lineno, fields


def numbers(fields: Sequence[str], where: str, what: str) -> np.ndarray:
    """The fields as float64; DataFormatError naming ``where`` when one is not a number."""
    try:
        return np.array([float(f) for f in fields], dtype=np.float64)
    except ValueError:
        bad = next(f for f in fields if not _is_float(f))
        raise DataFormatError(f"{where}: {what}: {bad!r} is not a number") from None


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def read_image(path: Path) -> np.ndarray:
    """An image file as uint8 RGB (H, W, 3); FileNotFoundError / DataFormatError naming it."""
    from PIL import Image, UnidentifiedImageError

    path = need(path, "image")
    try:
        with Image.open(path) as im:
            return np.asarray(im.convert("RGB"), dtype=np.uint8)
    except UnidentifiedImageError:
        raise DataFormatError(f"{path}: not an image file") from None


def crop_square(image: np.ndarray, box, size: int, margin: float = 0.0):
    """Cut a square around ``box`` = (x0, y0, x1, y1) and resize it to ``size`` × ``size``.

    The square is centred on the box, its side max(width, height) · (1 + 2 · margin), as
    :func:`hri_workbench.data.faces.crop_faces` cuts the rendered faces; parts outside the
    image are black.

    Returns
    -------
    crop : uint8 array (size, size, 3)
    to_crop : callable
        Maps (…, 2) pixel coordinates of ``image`` to the crop's.
    """
    from PIL import Image

    x0, y0, x1, y1 = (float(v) for v in box)
    side = max(x1 - x0, y1 - y0) * (1 + 2 * margin)
    if not side > 0:
        raise ValueError(f"box {tuple(box)} has no width or height")
    left, top = (x0 + x1) / 2 - side / 2, (y0 + y1) / 2 - side / 2
    im = Image.fromarray(image)
    crop = im.crop((round(left), round(top), round(left + side), round(top + side)))
    s = crop.size[0]
    crop = crop.resize((size, size), Image.BILINEAR)
    scale = size / s

    def to_crop(points):
        points = np.asarray(points, dtype=np.float64)
        return (points - [round(left), round(top)]) * scale

    return np.asarray(crop, dtype=np.uint8), to_crop
