"""The Parse-like body-pose problem (§6.2.2) and its pre-processing variants (§6.6, Table 6.10).

Parse's 305 images are portraits of people labelled with 14 joints. Ours come from
:func:`hri_workbench.data.bodies.render_bodies` (square, S pixels); the *original* image of a
person is the central portrait strip of the render, S high and ``round(2 S / 3)`` wide (Parse's
images are about 3 : 2 portraits). The training images are augmented by rotations in
[−12°, 12°] (§6.2.2: every 0.5°; fewer angles in the small profiles) before cutting the strip,
so the corners a rotation uncovers take the variant's padding colour (§6.6: "padding plays a
role only in rotated images"). Each variant then brings the strip to the S × S input:

=================  =====================================================================
variant            §6.6
=================  =====================================================================
``120x80``         resize to fit 120 × 80 (scaled to our side: ``round(120 S / 224)``
                   × ``round(80 S / 224)``), pad to a square with zeros, resize to S × S
                   (the baseline of Tables 6.2–6.9, after [9])
``squash-muPad``   resize to S × S without keeping the aspect ratio; rotations padded
``squash-0Pad``    with the ImageNet mean (μ) or zeros (the thesis's overlined α)
``keep-muPad``     resize keeping the aspect ratio and pad to S × S with the ImageNet mean
``keep-0Pad``      or zeros (the thesis's α)
=================  =====================================================================

Every map is a scaling per axis plus a shift, so a joint error in the input maps to the
original strip's pixels (§6.6's common space for Parse) by one factor per axis.
"""

from __future__ import annotations

import numpy as np

from ..data.bodies import (
    IMAGENET_MEAN_RGB,
    PCP_LIMBS,
    identity_split,
    joint_mirror_targets,
    render_bodies,
    rotate,
    rotation_angles,
)
from ..regression.metrics import strict_pcp_by_part
from ..validation import check_choice
from .sizes import AnalysisSizes

__all__ = [
    "PARSE_PARTS",
    "PARSE_VARIANTS",
    "parse_input",
    "parse_metric",
    "parse_parts",
    "parse_problem",
]

#: variant → (how the strip reaches the input, padding colour)
PARSE_VARIANTS: dict[str, tuple[str, str]] = {
    "squash-muPad": ("squash", "mean"),
    "squash-0Pad": ("squash", "zero"),
    "keep-muPad": ("keep", "mean"),
    "keep-0Pad": ("keep", "zero"),
    "120x80": ("small", "zero"),
}

#: The parts of Table 6.12 (``hw.data.bodies.PCP_LIMBS``), then the full body.
PARSE_PARTS: tuple[str, ...] = (*PCP_LIMBS, "full_body")

_PARSE_SEED = 63


def _fill(colour: str) -> np.ndarray:
    return np.asarray(IMAGENET_MEAN_RGB if colour == "mean" else (0.0, 0.0, 0.0))


def _resize(image: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    # skimage.transform pulls in scipy.ndimage (~0.4 s): loaded on first use only
    from skimage.transform import resize

    down = shape[0] < image.shape[0] or shape[1] < image.shape[1]
    out = resize(image, shape, order=1, anti_aliasing=down, preserve_range=True)
    return np.clip(np.round(out), 0, 255).astype(np.uint8)


def _pad_square(image: np.ndarray, colour: np.ndarray) -> tuple[np.ndarray, int]:
    """The image centred on a square canvas of ``colour``; returns it and the left offset."""
    h, w = image.shape[:2]
    side = max(h, w)
    canvas = np.empty((side, side, 3), dtype=np.uint8)
    canvas[:] = np.round(colour).astype(np.uint8)
    left, top = (side - w) // 2, (side - h) // 2
    canvas[top : top + h, left : left + w] = image
    return canvas, left


def parse_input(
    strips: np.ndarray, joints: np.ndarray, variant: str, size: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bring portrait strips to the S × S input of ``variant``; the joints follow.

    Parameters
    ----------
    strips : uint8 array (N, H, W, 3)
        The original images.
    joints : float array (N, 14, 2)
        Their joints, in the strips' pixels.
    variant : str
        A key of :data:`PARSE_VARIANTS`.
    size : int
        The input side S.

    Returns
    -------
    images : uint8 array (N, S, S, 3)
    joints : float32 array (N, 14, 2)
        In input pixels.
    to_original : float array (2,)
        Factor from an input-pixel error to an original-pixel error, per axis (x, y).
    """
    check_choice(variant, "Parse pre-processing", tuple(PARSE_VARIANTS))
    mode, colour = PARSE_VARIANTS[variant]
    h, w = strips.shape[1:3]
    fill = _fill(colour)
    if mode == "squash":
        scale, shift = np.array([size / w, size / h]), np.zeros(2)
        images = [_resize(s, (size, size)) for s in strips]
    else:
        if mode == "keep":
            inner_h, inner_w = size, round(w * size / h)
        else:  # 120 x 80, scaled to our side, then the padded square resized to the input
            inner_h, inner_w = round(120 * size / 224), round(80 * size / 224)
        images, shift = [], None
        for s in strips:
            square, left = _pad_square(_resize(s, (inner_h, inner_w)), fill)
            images.append(square if square.shape[0] == size else _resize(square, (size, size)))
            shift = left
        side = max(inner_h, inner_w)
        scale = np.array([inner_w / w, inner_h / h]) * size / side
        shift = np.array([shift * size / side, (side - inner_h) // 2 * size / side])
    moved = joints * scale + shift
    return np.stack(images), moved.astype(np.float32), 1.0 / scale


def _strip(data, width: int):
    """The central portrait strip of square renders: images and joints."""
    left = (data.image_size - width) // 2
    joints = data.joints.copy()
    joints[..., 0] -= left
    return data.images[:, :, left : left + width], joints


def parse_problem(sizes: AnalysisSizes, image_size: int, variant: str, progress: bool) -> dict:
    """The Parse-like problem's parts under ``variant``: what :class:`~.problems.ProblemData` holds.

    Returns
    -------
    dict
        ``train``, ``val``, ``test`` as ``(images, targets (N, 28), to_original (2,), identity)``,
        and ``mirror_targets``.
    """
    bodies = render_bodies(
        sizes.parse_images,
        n_identities=sizes.parse_identities,
        image_size=image_size,
        seed=_PARSE_SEED,
        progress=progress,
    )
    rest = 1.0 - sizes.test_share
    shares = (rest * (1 - sizes.val_share), rest * sizes.val_share, sizes.test_share)
    train, val, test = identity_split(bodies, shares, seed=0)
    return parse_parts(train, val, test, sizes, image_size, variant)


def parse_parts(train, val, test, sizes: AnalysisSizes, image_size: int, variant: str) -> dict:
    """:func:`parse_problem` from given parts: the real Parse set's parts go the same way.

    The parts are square images of side ``image_size``, the person in the central portrait
    strip (the rendered people; the real images as ``hw.data.parse.load`` centres them).

    Returns
    -------
    dict
        As :func:`parse_problem`.
    """
    angles = rotation_angles(step=sizes.parse_rotation_step)
    fill = _fill(PARSE_VARIANTS[variant][1])
    train = rotate(train, angles, fill=tuple(fill))  # training images only (§6.2.2)
    width = round(2 * image_size / 3)
    out = {}
    for name, part in (("train", train), ("val", val), ("test", test)):
        strips, joints = _strip(part, width)
        images, moved, to_original = parse_input(strips, joints, variant, image_size)
        out[name] = (images, moved.reshape(len(part), -1), to_original, part.identity)
    # mirroring flips the input image: the rule is the input's, whatever the variant
    out["mirror_targets"] = joint_mirror_targets(float(image_size))
    return out


def parse_metric(pred: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """Strict PCP per test image and part of Table 6.12 (0–1; the last column: the full body)."""
    pred = np.asarray(pred, float).reshape(len(pred), -1, 2)
    true = np.asarray(targets, float).reshape(len(targets), -1, 2)
    rows = [
        [v / 100 for v in strict_pcp_by_part(p[None], t[None]).values()]
        for p, t in zip(pred, true, strict=True)
    ]
    return np.asarray(rows)
