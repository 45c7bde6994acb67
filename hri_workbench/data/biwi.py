"""Loader of the Biwi Kinect Head Pose Database (Fanelli et al. [49]; thesis §4.5, §6.2.2).

Layout (``kinect_head_pose_db.tgz`` unpacks to ``hpdb/``; the loader accepts the folder holding
the ``NN`` sequence folders, or the one above it holding ``hpdb/``)::

    hpdb/01/frame_00003_rgb.png     the RGB frame (640 × 480)
    hpdb/01/frame_00003_pose.txt    3 lines: the head rotation matrix (3 × 3, row by row),
                                    then 1 line: the head centre (x y z, mm, depth camera frame)
    hpdb/01/rgb.cal                 the RGB camera: 3 lines intrinsics K, 1 line distortion,
                                    3 lines rotation R, 1 line translation t (to the depth frame)
    ...
    hpdb/24/

Blank lines are ignored. Each frame becomes one row of
:class:`~hri_workbench.data.faces.HeadPoseData`, the object the synthetic heads of
:func:`hri_workbench.data.faces.render_heads` are:

- ``pose``: (pitch, yaw, roll) in degrees, from the rotation matrix M by
  :func:`angles_from_matrix` (the decomposition widely used for Biwi: with R = Mᵀ,
  pitch = atan2(R₂₁, R₂₂), yaw = −atan2(−R₂₀, √(R₂₁² + R₂₂²)), roll = −atan2(R₁₀, R₀₀)), then
  multiplied by ``signs``. The workbench's convention is :mod:`hri_workbench.data.faces.poses`';
  the signs that map Biwi's angles onto it could not be checked against the real images here
  (no copy of Biwi was available), so they are a parameter, (1, 1, 1) by default.
- ``images``: a square face crop around the head centre projected into the RGB image
  (p = K (R c + t)), of side fₓ · ``head_mm`` / z pixels (a ``head_mm``-wide head at depth z;
  200 mm by default, the workbench's choice: the thesis does not say how its crops were cut),
  times ``window`` (> 1 keeps context around the head, as the larger windows of chapter 6's
  pre-processing need), resized to ``image_size``. ``bbox`` is the head's box in the crop:
  the whole crop for ``window = 1``, its central 1 / ``window`` otherwise.
- ``landmarks``: NaN and ``visible`` False (Biwi has no 2-D landmarks).
- ``identity``: the sequence number (01 … 24; a few people were recorded twice, and Biwi's files
  do not say which sequences are the same person).

The split of [93] that §6.2.2 uses (§4.5: the median of an 8-fold cross-validation, 21 sequences
to train, 3 to test) is not published as a list; :func:`split` gives train / test row indices for
given test sequences, and :func:`hri_workbench.data.faces.identity_split` a random
identity-disjoint one.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..progress import progress_bar
from ._real import DataFormatError, crop_square, need, numbers, read_image, rows

__all__ = ["angles_from_matrix", "load", "read_calibration", "read_pose", "split"]

_SEQ = re.compile(r"^\d\d$")
_FRAME = re.compile(r"^frame_(\d+)_pose\.txt$")


def read_pose(path) -> tuple[np.ndarray, np.ndarray]:
    """A ``frame_XXXXX_pose.txt``: (rotation matrix (3, 3), head centre (3,) in mm)."""
    path = need(path, "Biwi pose file")
    lines = list(rows(path))
    if len(lines) != 4 or any(len(f) != 3 for _, f in lines):
        got = [len(f) for _, f in lines]
        raise DataFormatError(
            f"{path}: expected 4 lines of 3 numbers (rotation matrix, head centre), got {got}"
        )
    values = [numbers(f, f"{path}:{n}", "pose") for n, f in lines]
    return np.stack(values[:3]), values[3]


def read_calibration(path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """An ``rgb.cal``: (intrinsics K (3, 3), rotation R (3, 3), translation t (3,))."""
    path = need(path, "Biwi RGB calibration (rgb.cal)")
    lines = list(rows(path))
    shape = [len(f) for _, f in lines]
    if len(lines) != 8 or shape[:3] != [3, 3, 3] or shape[4:] != [3, 3, 3, 3]:
        raise DataFormatError(
            f"{path}: expected 3 lines of K, 1 of distortion, 3 of R and 1 of t "
            f"(3 numbers each but the distortion), got line lengths {shape}"
        )
    values = [numbers(f, f"{path}:{n}", "calibration") for n, f in lines]
    return np.stack(values[:3]), np.stack(values[4:7]), values[7]


def angles_from_matrix(matrix, signs=(1.0, 1.0, 1.0)) -> np.ndarray:
    """(pitch, yaw, roll) in degrees of a Biwi rotation matrix (see the module's docstring)."""
    r = np.asarray(matrix, dtype=np.float64).T
    pitch = np.arctan2(r[2, 1], r[2, 2])
    yaw = -np.arctan2(-r[2, 0], np.hypot(r[2, 1], r[2, 2]))
    roll = -np.arctan2(r[1, 0], r[0, 0])
    return np.degrees([pitch, yaw, roll]) * np.asarray(signs, dtype=np.float64)


def _sequences(root: Path) -> tuple[Path, list[Path]]:
    root = Path(root)
    if not root.is_dir():
        raise FileNotFoundError(f"Biwi data: no such folder {root}")
    for folder in (root, root / "hpdb"):
        found = (
            sorted(p for p in folder.iterdir() if p.is_dir() and _SEQ.match(p.name))
            if folder.is_dir()
            else []
        )
        if found:
            return folder, found
    raise FileNotFoundError(
        f"Biwi data: no sequence folder (NN/) in {root} nor in {root / 'hpdb'} "
        "(expected hpdb/01/frame_00003_pose.txt ...)"
    )


def load(
    root,
    image_size: int = 64,
    head_mm: float = 200.0,
    window: float = 1.0,
    signs=(1.0, 1.0, 1.0),
    sequences=None,
    limit: int | None = None,
    progress: bool = False,
):
    """Read the registered Biwi folder into :class:`~hri_workbench.data.faces.HeadPoseData`.

    Parameters
    ----------
    root : str or Path
        The unpacked data set (``hpdb/`` or the folder above it).
    image_size : int
        Side of the square face crops.
    head_mm : float
        Width in mm of the head's square around its centre.
    window : float
        Side of the crop in head widths (≥ 1).
    signs : sequence of 3 floats
        Multipliers of (pitch, yaw, roll) onto the workbench's convention.
    sequences : iterable of int, optional
        Only these sequences (default: all).
    limit : int, optional
        At most this many frames per sequence (the first ones), for a quick look.
    progress : bool

    Returns
    -------
    HeadPoseData
    """
    from .faces.dataset import HeadPoseData

    if not window >= 1:
        raise ValueError(f"window must be at least 1 (head widths), got {window}")
    _, folders = _sequences(root)
    if sequences is not None:
        wanted = {int(s) for s in sequences}
        folders = [f for f in folders if int(f.name) in wanted]
    items = []
    for folder in folders:
        frames = sorted(p for p in folder.iterdir() if _FRAME.match(p.name))
        if not frames:
            raise DataFormatError(
                f"{folder}: a Biwi sequence folder without frame_XXXXX_pose.txt files"
            )
        calib = read_calibration(folder / "rgb.cal")
        items += [(folder, p, calib) for p in frames[:limit]]
    n = len(items)
    images = np.empty((n, image_size, image_size, 3), np.uint8)
    pose = np.empty((n, 3), np.float32)
    identity = np.empty(n, np.int32)
    for i, (folder, pose_file, (k, r, t)) in enumerate(
        progress_bar(items, desc="Biwi frames", disable=not progress)
    ):
        matrix, centre = read_pose(pose_file)
        frame = _FRAME.match(pose_file.name).group(1)
        image = read_image(need(folder / f"frame_{frame}_rgb.png", "Biwi RGB frame"))
        p = k @ (r @ centre + t)
        if not p[2] > 0:
            raise DataFormatError(f"{pose_file}: the head centre is not in front of the camera")
        u, v = p[:2] / p[2]
        half = k[0, 0] * head_mm * window / p[2] / 2
        images[i], _ = crop_square(image, (u - half, v - half, u + half, v + half), image_size)
        pose[i] = angles_from_matrix(matrix, signs)
        identity[i] = int(folder.name)
    lo = image_size * (1 - 1 / window) / 2
    hi = image_size - lo
    return HeadPoseData(
        images=images,
        pose=pose,
        landmarks=np.full((n, 5, 2), np.nan, np.float32),
        visible=np.zeros((n, 5), bool),
        bbox=np.tile(np.array([lo, lo, hi, hi], np.float32), (n, 1)),
        identity=identity,
    )


def split(data, test_sequences) -> tuple[np.ndarray, np.ndarray]:
    """Row indices (train, test) with ``test_sequences`` held out (no person in both)."""
    test = np.isin(data.identity, np.asarray(list(test_sequences), dtype=np.int32))
    if not test.any():
        raise ValueError(f"none of the test sequences {list(test_sequences)} is in the data")
    return np.flatnonzero(~test), np.flatnonzero(test)
