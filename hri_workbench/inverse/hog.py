"""The HOG pyramid (p-HOG) of Table 4.1's HOG-SVR and HOG-IR (§4.5, thesis ref. [42]).

"The HOG features [...] were extracted following the same strategy as in [42], i.e. a HOG
pyramid (p-HOG) by stacking HOG descriptors at multiple resolutions and providing a feature
vector of dimension 1888" ([42]: Drouard et al., head pose by probabilistic high-dimensional
regression). :class:`HOGPyramid` is that p-HOG, a scikit-learn transformer; its default layout
gives exactly 1888 dimensions at 64×64 (see the class).

The HOG descriptor is ``skimage.feature.hog``, the grey conversion ``skimage.color.rgb2gray``
and the pyramid's downscaling ``skimage.transform.resize`` (with anti-aliasing); the stacking of
the levels is ours.
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence

import numpy as np
from skimage.color import rgb2gray
from skimage.feature import hog
from skimage.transform import resize
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.utils.validation import check_is_fitted
from tqdm.auto import tqdm

from ..regression.training import check_uint8_images
from ..validation import check_choice, check_int, check_real

__all__ = ["HOGPyramid"]

_CHUNK = 512  # images converted to grey and resized at once by HOGPyramid (bounds the memory)
_PROGRESS_MIN = 2000  # progress="auto" shows a bar from this many images on
_BLOCK_NORMS = ("L1", "L1-sqrt", "L2", "L2-Hys")


def _pair(value, name: str) -> tuple[int, int]:
    """``value`` as a pair of positive integers: an integer stands for (value, value)."""
    pair = (value, value) if isinstance(value, numbers.Integral) else value
    try:
        pair = tuple(pair)
    except TypeError:
        pair = ()
    if len(pair) != 2:
        raise ValueError(f"{name} must be a positive integer or a pair of them, got {value!r}")
    return check_int(pair[0], name, low=1), check_int(pair[1], name, low=1)


class HOGPyramid(TransformerMixin, BaseEstimator):
    """The HOG pyramid (p-HOG) of Drouard et al. (thesis ref. [42]), as used by HOG-SVR / HOG-IR.

    Each uint8 RGB image is converted to grey (``skimage.color.rgb2gray``, values in [0, 1]);
    level ℓ downscales it by ``levels[ℓ]`` (``skimage.transform.resize`` to
    ``round(H / f) × round(W / f)`` with anti-aliasing; a factor of 1 keeps the image as is) and
    computes ``skimage.feature.hog`` on it with the same ``orientations``, ``pixels_per_cell``,
    ``cells_per_block`` and ``block_norm`` at every level; the descriptors are concatenated in
    the order of ``levels``.

    Dimension: a level of h × w pixels has ``n_y = h // ppc_y − cpb_y + 1`` by
    ``n_x = w // ppc_x − cpb_x + 1`` blocks, each of ``cpb_y · cpb_x · orientations`` values, so

        F = orientations · cpb_y · cpb_x · Σ_ℓ max(0, n_y,ℓ) · max(0, n_x,ℓ).

    A level too small to hold one block (n ≤ 0) contributes nothing and is skipped (listed in
    ``skipped_levels_``); fit fails if no level is left.

    The default layout — 3 levels (the image, ½ and ¼), 8 orientations, cells of 8 × 8 pixels,
    blocks of 2 × 2 cells — gives at 64 × 64 the grids of 7², 3² and 1² blocks of the 64, 32 and
    16-pixel levels: F = 8 · 4 · (49 + 9 + 1) = **1888**, exactly the dimension the thesis
    quotes (§4.5). (The thesis does not spell the layout out; 1888 = 32 · 59 = 32 · (7² + 3² + 1²)
    is the one factorisation that fits this classic HOG layout.) At 32 × 32 the ¼ level (8 px)
    holds no block: F = 8 · 4 · (9 + 1) = 320.

    Parameters
    ----------
    levels : sequence of float ≥ 1, default=(1, 2, 4)
        Downscaling factor of each level.
    orientations : int, default=8
        Orientation bins of each cell histogram.
    pixels_per_cell : int or (int, int), default=(8, 8)
    cells_per_block : int or (int, int), default=(2, 2)
    block_norm : {"L2-Hys", "L2", "L1", "L1-sqrt"}, default="L2-Hys"
        Block normalisation (skimage's default, that of Dalal & Triggs).
    progress : bool or "auto", default="auto"
        A ``tqdm.auto`` bar over the images in :meth:`transform`; "auto" shows it from 2000
        images on.

    Attributes
    ----------
    image_shape_ : tuple
        (H, W, C) of the images seen at fit; transform requires the same.
    levels_ : list of float
        The factors of the kept levels, in order.
    level_shapes_ : list of (int, int)
        The pixel size of each kept level.
    skipped_levels_ : list of float
        The factors whose level is too small for one block.
    n_features_out_ : int
        F, the descriptor dimension.
    n_features_in_ : int
        H · W · C.
    """

    def __init__(
        self,
        levels: Sequence[float] = (1, 2, 4),
        orientations: int = 8,
        pixels_per_cell=(8, 8),
        cells_per_block=(2, 2),
        block_norm: str = "L2-Hys",
        progress="auto",
    ):
        self.levels = levels
        self.orientations = orientations
        self.pixels_per_cell = pixels_per_cell
        self.cells_per_block = cells_per_block
        self.block_norm = block_norm
        self.progress = progress

    # -- parameters

    def _checked_params(self):
        """(levels, orientations, pixels_per_cell, cells_per_block), checked."""
        try:
            levels = tuple(self.levels)
        except TypeError:
            levels = ()
        if not levels:
            raise ValueError(
                f"levels must be a non-empty sequence of downscaling factors >= 1, "
                f"got {self.levels!r}"
            )
        levels = [check_real(f, f"levels[{i}]", low=1) for i, f in enumerate(levels)]
        o = check_int(self.orientations, "orientations", low=1)
        ppc = _pair(self.pixels_per_cell, "pixels_per_cell")
        cpb = _pair(self.cells_per_block, "cells_per_block")
        check_choice(self.block_norm, "block_norm", _BLOCK_NORMS)
        check_choice(self.progress, "progress", (True, False, "auto"))
        return levels, o, ppc, cpb

    @staticmethod
    def level_shape(shape: tuple[int, int], factor: float) -> tuple[int, int]:
        """The pixel size of the level of downscaling ``factor`` of an (H, W) image."""
        if factor == 1:
            return int(shape[0]), int(shape[1])
        return max(1, round(shape[0] / factor)), max(1, round(shape[1] / factor))

    @classmethod
    def output_dim(
        cls,
        image_shape: tuple[int, int],
        levels: Sequence[float] = (1, 2, 4),
        orientations: int = 8,
        pixels_per_cell=(8, 8),
        cells_per_block=(2, 2),
    ) -> int:
        """F for (H, W) images: the formula of the class docstring (0 if no level holds a block)."""
        ppc = _pair(pixels_per_cell, "pixels_per_cell")
        cpb = _pair(cells_per_block, "cells_per_block")
        total = 0
        for f in levels:
            h, w = cls.level_shape(image_shape, float(f))
            ny, nx = h // ppc[0] - cpb[0] + 1, w // ppc[1] - cpb[1] + 1
            total += max(0, ny) * max(0, nx)
        return int(orientations) * cpb[0] * cpb[1] * total

    # -- scikit-learn API

    def fit(self, X, y=None):
        """Check the parameters and record the image shape (nothing is learnt)."""
        X = check_uint8_images(X, "X")
        if X.shape[3] != 3:
            raise ValueError(f"X must hold RGB images (N, H, W, 3), got shape {X.shape}")
        levels, o, ppc, cpb = self._checked_params()
        shape = X.shape[1:3]
        self.level_shapes_, self.skipped_levels_, self.levels_ = [], [], []
        for f in levels:
            h, w = self.level_shape(shape, f)
            if h // ppc[0] >= cpb[0] and w // ppc[1] >= cpb[1]:
                self.level_shapes_.append((h, w))
                self.levels_.append(f)
            else:
                self.skipped_levels_.append(f)
        if not self.levels_:
            raise ValueError(
                f"no level of the pyramid holds one HOG block ({cpb[0]}x{cpb[1]} cells of "
                f"{ppc[0]}x{ppc[1]} px) for {shape[0]}x{shape[1]} images with levels {levels}"
            )
        self.image_shape_ = tuple(int(s) for s in X.shape[1:])
        self.n_features_in_ = int(np.prod(self.image_shape_))
        self.n_features_out_ = self.output_dim(shape, self.levels_, o, ppc, cpb)
        return self

    def transform(self, X) -> np.ndarray:
        """p-HOG descriptors (N, n_features_out_), float32."""
        check_is_fitted(self, "n_features_out_")
        X = check_uint8_images(X, "X")
        if tuple(X.shape[1:]) != self.image_shape_:
            raise ValueError(
                f"X has images of shape {tuple(X.shape[1:])}, but this HOGPyramid was fitted on "
                f"{self.image_shape_}"
            )
        _, o, ppc, cpb = self._checked_params()
        n = len(X)
        out = np.empty((n, self.n_features_out_), dtype=np.float32)
        show = self.progress is True or (self.progress == "auto" and n >= _PROGRESS_MIN)
        bar = tqdm(total=n, desc="p-HOG", unit="img") if show else None
        try:
            for start in range(0, n, _CHUNK):
                grey = rgb2gray(X[start : start + _CHUNK])  # (n_c, H, W) float64 in [0, 1]
                out[start : start + len(grey)] = self._stacked_hog(grey, o, ppc, cpb)
                if bar is not None:
                    bar.update(len(grey))
        finally:
            if bar is not None:
                bar.close()
        return out

    def _stacked_hog(self, grey: np.ndarray, o: int, ppc, cpb) -> np.ndarray:
        """The p-HOG of grey images (n, H, W): each level's HOG, concatenated in level order."""
        cells = dict(
            orientations=o,
            pixels_per_cell=ppc,
            cells_per_block=cpb,
            block_norm=self.block_norm,
            feature_vector=True,
        )
        stack = np.moveaxis(grey, 0, -1)  # images as channels: one resize per level
        parts = []
        for f, (h, w) in zip(self.levels_, self.level_shapes_, strict=True):
            if f == 1:
                level = grey
            else:
                level = np.moveaxis(resize(stack, (h, w), anti_aliasing=True), -1, 0)
            parts.append(np.stack([hog(img, **cells) for img in level]))
        return np.concatenate(parts, axis=1)
