"""The data pre-processing variants of §6.6 (Table 6.10, Fig. 6.3) and their common spaces.

Each variant changes the images geometrically and the annotations with them, so that errors
measured under two variants are not in the same units. §6.6 maps them to a *common space*:

- **Biwi** (head pose): a window centred on the face, 64, 128 or 224 pixels wide, brought to the
  network's input by resizing (``Re``), by padding with the mean pixel (``μPad``) or with zeros
  (``0Pad``); ``224`` is the baseline window. The labels are angles, unchanged by any of these:
  the common space is the angles themselves.
- **FLD** (face landmarks): the face box expanded by ε % in each direction (ε ∈ {0, 5, 15, 50},
  baseline 5), cropped and resized. The maps between two ε are linear scalings, so §6.6
  reports every error in the ε-5 space.
- **Parse** (body pose): see :mod:`.bodies_problem` (the images are not square there).

The thesis's windows are for 224-pixel inputs. Here the network input has ``S`` pixels (64 in
``class``) and a rendered Biwi-like image *is* the 224 window, so a thesis window of ``w``
pixels becomes ``round(w · S / 224)`` pixels of our image: 18 and 37 pixels at S = 64. The face
fills about the same share of each window as in Biwi's 640 × 480 frames.

Written by hand: no library crops a window around a box and pads it this way (the resizing is
scikit-image's).
"""

from __future__ import annotations

import numpy as np

from ..data.bodies import IMAGENET_MEAN_RGB
from ..validation import check_choice, check_int

__all__ = [
    "BIWI_VARIANTS",
    "FLD_VARIANTS",
    "LABELS",
    "biwi_window",
    "fld_margin",
    "fld_to_common",
    "thesis_window",
]

#: Biwi's variants (Table 6.10): window side in the thesis's pixels and how it is brought to the
#: input side; ``"224"`` is the baseline.
BIWI_VARIANTS: dict[str, tuple[int, str]] = {
    "224": (224, "full"),
    "128-Re": (128, "resize"),
    "128-muPad": (128, "mean"),
    "128-0Pad": (128, "zero"),
    "64-Re": (64, "resize"),
    "64-muPad": (64, "mean"),
    "64-0Pad": (64, "zero"),
}

#: FLD's variants (Table 6.10): the face box expanded by ε % in each direction; ``"eps-5"`` is
#: the baseline and the common space.
FLD_VARIANTS: dict[str, float] = {"eps-0": 0.0, "eps-5": 5.0, "eps-15": 15.0, "eps-50": 50.0}

#: The thesis's notation of each variant, for tables.
LABELS: dict[str, str] = {
    **{k: k.replace("mu", "μ") for k in BIWI_VARIANTS},
    **{k: k.replace("eps", "ε") for k in FLD_VARIANTS},
    # Parse (:mod:`.bodies_problem`): the thesis's overlined α (aspect ratio not kept) and α
    **{"squash-muPad": "squash-μPad", "keep-muPad": "keep-μPad"},
}

_MEAN_PIXEL = np.round(IMAGENET_MEAN_RGB).astype(np.uint8)  # §6.6: "the mean value of ImageNet"


def thesis_window(side_224: int, image_size: int) -> int:
    """A window of ``side_224`` pixels of a 224-pixel input, scaled to ``image_size`` pixels."""
    check_int(side_224, "side_224", low=1, high=224)
    check_int(image_size, "image_size", low=1)
    return max(1, round(side_224 * image_size / 224))


def _fit_to(crop: np.ndarray, size: int, mode: str) -> np.ndarray:
    """One crop (w, w, C) brought to (size, size, C): resized, or centred on a padded canvas."""
    # skimage.transform pulls in scipy.ndimage (~0.4 s): loaded on first use only
    from skimage.transform import resize

    w = crop.shape[0]
    if mode == "resize":
        out = resize(crop, (size, size), order=1, anti_aliasing=w > size, preserve_range=True)
        return np.clip(np.round(out), 0, 255).astype(np.uint8)
    canvas = np.zeros((size, size, crop.shape[2]), dtype=np.uint8)
    if mode == "mean":
        canvas[:] = _MEAN_PIXEL
    o = (size - w) // 2
    canvas[o : o + w, o : o + w] = crop
    return canvas


def biwi_window(images: np.ndarray, bbox: np.ndarray, variant: str) -> np.ndarray:
    """Biwi's pre-processing ``variant`` (Table 6.10, Fig. 6.3a–h) applied to rendered heads.

    Parameters
    ----------
    images : uint8 array (N, S, S, C)
        Rendered heads; each is the thesis's 224 window.
    bbox : array (N, 4)
        Face boxes (x_min, y_min, x_max, y_max) in pixels; the windows are centred on them
        (and moved inside the image where they would leave it).
    variant : str
        A key of :data:`BIWI_VARIANTS`.

    Returns
    -------
    uint8 array (N, S, S, C)
    """
    check_choice(variant, "Biwi pre-processing", tuple(BIWI_VARIANTS))
    side, mode = BIWI_VARIANTS[variant]
    if mode == "full":
        return images
    size = images.shape[1]
    w = thesis_window(side, size)
    cx = np.round((bbox[:, 0] + bbox[:, 2]) / 2).astype(int)
    cy = np.round((bbox[:, 1] + bbox[:, 3]) / 2).astype(int)
    x0 = np.clip(cx - w // 2, 0, size - w)
    y0 = np.clip(cy - w // 2, 0, size - w)
    return np.stack(
        [
            _fit_to(img[y : y + w, x : x + w], size, mode)
            for img, x, y in zip(images, x0, y0, strict=True)
        ]
    )


def fld_margin(variant: str) -> float:
    """The margin of :func:`hri_workbench.data.faces.crop_faces` for an FLD variant (ε / 100)."""
    check_choice(variant, "FLD pre-processing", tuple(FLD_VARIANTS))
    return FLD_VARIANTS[variant] / 100.0


def _crop_side(bbox: np.ndarray, margin: float) -> np.ndarray:
    # the side that crop_faces cuts, rounded as it rounds it
    return np.round(np.maximum(bbox[:, 2] - bbox[:, 0], bbox[:, 3] - bbox[:, 1]) * (1 + 2 * margin))


def fld_to_common(bbox_rendered: np.ndarray, variant: str, common: str = "eps-5") -> np.ndarray:
    """Per-image factor from pixels of an FLD variant's crops to pixels of the ``common`` crops.

    A crop of side ``c`` (the face box's larger side times 1 + 2ε, rounded) is resized to the
    input side ``S``, so one input pixel is ``c / S`` rendered pixels; an error of ``e`` pixels
    under ``variant`` is ``e · c_variant / c_common`` pixels under ``common`` (§6.6: "the
    transformations between spaces are only linear scalings").

    Parameters
    ----------
    bbox_rendered : array (N, 4)
        The face boxes in the rendered (uncropped) images.
    variant, common : str
        Keys of :data:`FLD_VARIANTS`.

    Returns
    -------
    float array (N,)
    """
    own = _crop_side(np.asarray(bbox_rendered, float), fld_margin(variant))
    ref = _crop_side(np.asarray(bbox_rendered, float), fld_margin(common))
    return own / ref
