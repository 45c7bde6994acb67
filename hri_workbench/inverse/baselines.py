"""The baselines of Table 4.1 that are not fine-tuned: HOG-SVR, HOG-IR, VGG-SVR and VGG-IR (§4.5).

§4.5 of the thesis compares seven head-pose regressors on Biwi (Table 4.1). Besides the
mean-pose estimator "(0°, 0°, 0°)" (:func:`~hri_workbench.regression.vanilla.mean_pose_baseline`),
the fine-tuned vanilla regressor VGG-FCL-FT (:class:`~hri_workbench.regression.vanilla.
DeepRegressor`) and the proposal VGG-IR-FT, four baselines fit a regressor on *fixed* features:

* **HOG-SVR** (:func:`make_hog_svr`): "An SVR is trained using the HOG representation of the
  input images. The HOG features [...] were extracted following the same strategy as in [42],
  i.e. a HOG pyramid (p-HOG) by stacking HOG descriptors at multiple resolutions and providing a
  feature vector of dimension 1888" ([42]: Drouard et al., head pose by probabilistic
  high-dimensional regression). :class:`HOGPyramid` is that p-HOG; its default layout gives
  exactly 1888 dimensions at 64×64 (see the class).
* **HOG-IR** (:func:`make_hog_ir`): "An inverse regression (IR) approach equivalent to the model
  described in [37] with a mixture of 50 affine mappings is trained using HOG features", i.e.
  GLLiM with K = 50 (the proposal without its M-network step).
* **VGG-SVR** and **VGG-IR** (:func:`make_cnn_svr`, :func:`make_cnn_ir`): the same two regressors
  on the output of the network pretrained for classification, with its softmax layer removed
  and *no fine-tuning* (:class:`CNNFeatures`). Here the network is a
  :class:`~hri_workbench.regression.backbones.RegressionNet` whose trunk comes from
  :func:`~hri_workbench.regression.pretraining.pretrain_classification` (our stand-in for
  ImageNet); the features are ``net.features(x)``, the representation that enters BN + REG.

What is a library call and what is ours: the HOG descriptor is ``skimage.feature.hog``, the grey
conversion ``skimage.color.rgb2gray`` and the pyramid's downscaling ``skimage.transform.resize``
(with anti-aliasing); the SVR, the scaler, the PCA, the grid search, the one-SVR-per-angle wrapper
and the pipelines are scikit-learn (``SVR``, ``StandardScaler``, ``PCA``, ``GridSearchCV``,
``MultiOutputRegressor``, ``Pipeline``). Ours are the stacking of the HOG levels
(:class:`HOGPyramid`), the batched, gradient-free feature extraction of a torch network
(:class:`CNNFeatures`) and the inverse regression, GLLiM
(:class:`~hri_workbench.regression.gllim.GLLiM`, written by hand: no Python library implements
it).

Hyper-parameters the thesis does not give (its SVR's C, ε and kernel width; any PCA) are chosen
here and documented on each factory. All pipelines take uint8 RGB images (N, S, S, 3) and targets
in degrees (N, 3), and are ordinary scikit-learn estimators (``clone``, ``GridSearchCV``, …).
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence

import numpy as np
import torch
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.decomposition import PCA
from sklearn.model_selection import GridSearchCV
from sklearn.multioutput import MultiOutputRegressor
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVR
from sklearn.utils.validation import check_is_fitted

from ..regression.gllim import GLLiM
from ..regression.training import check_uint8_images, images_to_tensor

__all__ = [
    "SVR_DEFAULTS",
    "SVR_SEARCH_C",
    "CNNFeatures",
    "HOGPyramid",
    "make_cnn_ir",
    "make_cnn_svr",
    "make_hog_ir",
    "make_hog_svr",
]

#: The SVR of HOG-SVR / VGG-SVR (one per angle), for standardised features and targets in
#: degrees. The thesis gives no values: C = 100 lets the function span the ±60–75° of pitch and
#: yaw (the dual coefficients are bounded by C), ε = 1° ignores errors below one degree (the
#: precision of the annotations), and gamma = "scale" is 1 / (D · Var(X)) = 1 / D after the
#: StandardScaler, the usual RBF width.
SVR_DEFAULTS: dict = {"kernel": "rbf", "C": 100.0, "epsilon": 1.0, "gamma": "scale"}

#: The values of C that ``search=True`` tries, per angle, by 3-fold cross-validation.
SVR_SEARCH_C: tuple[float, ...] = (10.0, 100.0, 1000.0)

_CHUNK = 512  # images converted to grey and resized at once by HOGPyramid (bounds the memory)
_PROGRESS_MIN = 2000  # progress="auto" shows a bar from this many images on


def _pair(value, name: str) -> tuple[int, int]:
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        value = (value, value)
    try:
        pair = tuple(value)
    except TypeError:
        pair = ()
    if len(pair) != 2 or not all(
        isinstance(v, numbers.Integral) and not isinstance(v, bool) and v >= 1 for v in pair
    ):
        raise ValueError(f"{name} must be a positive integer or a pair of them, got {value!r}")
    return int(pair[0]), int(pair[1])


# --------------------------------------------------------------------------------------------
# p-HOG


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

    # -- parameters ------------------------------------------------------------------------

    def _checked_params(self):
        try:
            levels = tuple(self.levels)
        except TypeError:
            levels = ()
        if not levels or not all(
            isinstance(f, numbers.Real) and not isinstance(f, bool) and np.isfinite(f) and f >= 1
            for f in levels
        ):
            raise ValueError(
                f"levels must be a non-empty sequence of downscaling factors >= 1, "
                f"got {self.levels!r}"
            )
        o = self.orientations
        if isinstance(o, bool) or not isinstance(o, numbers.Integral) or o < 1:
            raise ValueError(f"orientations must be a positive integer, got {o!r}")
        ppc = _pair(self.pixels_per_cell, "pixels_per_cell")
        cpb = _pair(self.cells_per_block, "cells_per_block")
        if self.block_norm not in ("L1", "L1-sqrt", "L2", "L2-Hys"):
            raise ValueError(
                f"block_norm must be 'L1', 'L1-sqrt', 'L2' or 'L2-Hys', got {self.block_norm!r}"
            )
        if self.progress not in (True, False, "auto"):
            raise ValueError(f"progress must be True, False or 'auto', got {self.progress!r}")
        return [float(f) for f in levels], int(o), ppc, cpb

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

    # -- scikit-learn API ------------------------------------------------------------------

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
        from skimage.color import rgb2gray
        from skimage.feature import hog
        from skimage.transform import resize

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
        bar = None
        if show:
            from tqdm.auto import tqdm

            bar = tqdm(total=n, desc="p-HOG", unit="img")
        try:
            for start in range(0, n, _CHUNK):
                grey = rgb2gray(X[start : start + _CHUNK])  # (n_c, H, W) float64 in [0, 1]
                stack = np.moveaxis(grey, 0, -1)  # images as channels: one resize per level
                col = 0
                for f, (h, w) in zip(self.levels_, self.level_shapes_, strict=True):
                    if f == 1:
                        level = grey
                    else:
                        level = np.moveaxis(resize(stack, (h, w), anti_aliasing=True), -1, 0)
                    for i, img in enumerate(level):
                        d = hog(
                            img,
                            orientations=o,
                            pixels_per_cell=ppc,
                            cells_per_block=cpb,
                            block_norm=self.block_norm,
                            feature_vector=True,
                        )
                        out[start + i, col : col + d.size] = d
                    col += d.size
                if bar is not None:
                    bar.update(len(grey))
        finally:
            if bar is not None:
                bar.close()
        return out


# --------------------------------------------------------------------------------------------
# features of a pretrained network


class CNNFeatures(TransformerMixin, BaseEstimator):
    """The features of a pretrained network, not fine-tuned: the input of VGG-SVR and VGG-IR.

    ``transform(images)`` returns ``net.features(x)`` — the representation that enters the
    network's BN + REG layers, i.e. the network with its classification (softmax) head removed —
    computed in eval mode, without gradients, in mini-batches of ``batch_size`` on the network's
    device, ``x`` being :func:`~hri_workbench.regression.training.images_to_tensor` of the uint8
    images. The network's weights are never changed and its train/eval mode is restored after
    each call. ``fit`` only checks the network and records the feature dimension.

    Parameters
    ----------
    net : RegressionNet
        A network with a ``features`` method and a ``config`` (``input_size``, ``in_channels``),
        e.g. ``build_backbone(cfg)`` with :func:`~hri_workbench.regression.pretraining.
        load_pretrained` weights, or the ``net_`` of a fitted ``DeepRegressor``. Note that
        ``sklearn.base.clone`` deep-copies it (it is not an estimator).
    batch_size : int, default=256

    Attributes
    ----------
    n_features_out_ : int
        The network's ``feature_dim``.
    n_features_in_ : int
        S · S · C.
    """

    def __init__(self, net=None, batch_size: int = 256):
        self.net = net
        self.batch_size = batch_size

    def _checked_net(self):
        net = self.net
        if hasattr(net, "net_") and not isinstance(net, torch.nn.Module):
            raise TypeError(
                "CNNFeatures needs the network itself: pass the fitted DeepRegressor's net_"
            )
        if not isinstance(net, torch.nn.Module) or not callable(getattr(net, "features", None)):
            raise TypeError(
                f"net must be a RegressionNet (a torch module with .features), got "
                f"{type(net).__name__}"
            )
        b = self.batch_size
        if isinstance(b, bool) or not isinstance(b, numbers.Integral) or b < 1:
            raise ValueError(f"batch_size must be a positive integer, got {b!r}")
        return net

    def _check_X(self, X, net) -> np.ndarray:
        X = check_uint8_images(X, "X")
        cfg = getattr(net, "config", None)
        if cfg is not None:
            expected = (cfg.input_size, cfg.input_size, cfg.in_channels)
            if tuple(X.shape[1:]) != expected:
                raise ValueError(
                    f"X has images of shape {tuple(X.shape[1:])}, but the network takes {expected}"
                )
        return X

    def fit(self, X, y=None):
        """Check the network and the images; nothing is learnt."""
        net = self._checked_net()
        X = self._check_X(X, net)
        self.n_features_in_ = int(np.prod(X.shape[1:]))
        dim = getattr(net, "feature_dim", None)
        self.n_features_out_ = int(dim) if dim is not None else self.transform(X[:1]).shape[1]
        return self

    def transform(self, X) -> np.ndarray:
        """``net.features`` of the images, (N, feature_dim) float32."""
        net = self._checked_net()
        X = self._check_X(X, net)
        try:
            device = next(net.parameters()).device
        except StopIteration:
            device = torch.device("cpu")
        was_training = net.training
        net.eval()
        try:
            with torch.no_grad():
                out = [
                    net.features(images_to_tensor(X[s : s + self.batch_size]).to(device))
                    .reshape(min(self.batch_size, len(X) - s), -1)
                    .cpu()
                    .numpy()
                    for s in range(0, len(X), self.batch_size)
                ]
        finally:
            net.train(was_training)
        return np.concatenate(out).astype(np.float32, copy=False)


# --------------------------------------------------------------------------------------------
# pipelines


def _svr_step(
    search: bool, svr_params: dict, search_C: Sequence[float], cv: int, n_jobs: int | None = None
):
    params = {**SVR_DEFAULTS, **svr_params}
    svr = SVR(**params)
    if search:
        svr = GridSearchCV(
            svr, {"C": list(search_C)}, cv=cv, scoring="neg_mean_absolute_error", n_jobs=None
        )
    # libsvm is single-threaded: the angles' SVRs run side by side with n_jobs
    return MultiOutputRegressor(svr, n_jobs=n_jobs)


def _pca_step(pca_components, random_state):
    if pca_components is None:
        return "passthrough"
    return PCA(n_components=pca_components, random_state=random_state)


def make_hog_svr(
    *,
    search: bool = False,
    search_C: Sequence[float] = SVR_SEARCH_C,
    cv: int = 3,
    hog: HOGPyramid | None = None,
    n_jobs: int | None = None,
    **svr_params,
) -> Pipeline:
    """HOG-SVR of Table 4.1: p-HOG → StandardScaler → one RBF SVR per angle.

    Steps ``hog`` (:class:`HOGPyramid`, default: the 1888-d layout), ``scale``
    (``StandardScaler``) and ``svr`` (``MultiOutputRegressor`` of ``SVR``; sklearn's SVR is
    single-output, and the thesis trains "an SVR" per angle in effect).

    Parameters
    ----------
    search : bool, default=False
        Choose C per angle by a ``GridSearchCV`` over ``search_C`` (default 10, 100, 1000),
        ``cv``-fold, scored by MAE; the other SVR parameters stay as given. The thesis gives no
        hyper-parameter values for its SVR, so both the defaults and the grid are ours.
    n_jobs : int or None
        Fit the per-angle SVRs in parallel (``MultiOutputRegressor(n_jobs=...)``; libsvm uses
        one core).
    **svr_params
        Passed to ``SVR`` over :data:`SVR_DEFAULTS` (rbf kernel, C = 100, ε = 1°,
        gamma = "scale"); e.g. ``make_hog_svr(C=10, epsilon=0.5)``.
    """
    return Pipeline(
        [
            ("hog", hog if hog is not None else HOGPyramid()),
            ("scale", StandardScaler()),
            ("svr", _svr_step(search, svr_params, search_C, cv, n_jobs)),
        ]
    )


def make_hog_ir(
    n_components: int = 50,
    *,
    pca_components=None,
    hog: HOGPyramid | None = None,
    random_state=None,
    **gllim_params,
) -> Pipeline:
    """HOG-IR of Table 4.1: p-HOG → StandardScaler → [PCA] → GLLiM with K affine mappings.

    The thesis's HOG-IR is GLLiM [37] with K = 50 (the default) on the 1888-d p-HOG, i.e. the
    proposal without the M-network step. Steps ``hog``, ``scale``, ``pca`` (``"passthrough"``
    unless ``pca_components`` is given: GLLiM's diagonal Σ_k handles D = 1888 directly) and
    ``gllim`` (:class:`~hri_workbench.regression.gllim.GLLiM`, ``covariance_type="diag"`` — the
    §4.3 assumption — unless ``gllim_params`` says otherwise).

    K must suit the training set: each component needs at least L + 2 = 5 effective samples, and
    GLLiM drops the ones that fall below (with a ``GLLiMWarning``); pick K per profile.

    Parameters
    ----------
    n_components : int, default=50
        K.
    pca_components : int, float or None, default=None
        ``PCA(n_components=...)`` before GLLiM (an int: dimensions kept; a float in (0, 1): the
        fraction of variance kept).
    random_state : int or None
        Seeds GLLiM's initialisation (and the PCA's solver).
    **gllim_params
        Passed to ``GLLiM`` (``max_iter``, ``reg_covar``, ``covariance_type``, …).
    """
    params = {"covariance_type": "diag", **gllim_params}
    return Pipeline(
        [
            ("hog", hog if hog is not None else HOGPyramid()),
            ("scale", StandardScaler()),
            ("pca", _pca_step(pca_components, random_state)),
            ("gllim", GLLiM(n_components=n_components, random_state=random_state, **params)),
        ]
    )


def make_cnn_svr(
    net,
    *,
    pca_components=None,
    batch_size: int = 256,
    search: bool = False,
    search_C: Sequence[float] = SVR_SEARCH_C,
    cv: int = 3,
    random_state=None,
    n_jobs: int | None = None,
    **svr_params,
) -> Pipeline:
    """VGG-SVR of Table 4.1: pretrained-network features → StandardScaler → [PCA] → SVR per angle.

    Steps ``features`` (:class:`CNNFeatures` of ``net``, not fine-tuned), ``scale``, ``pca``
    (``"passthrough"`` unless ``pca_components``; pass 512 for the size of the layer §4.5 adds
    in front of the proposal's BN, which the thesis uses for VGG-IR-FT, not for this baseline)
    and ``svr`` (as :func:`make_hog_svr`: :data:`SVR_DEFAULTS` overridden by ``svr_params``,
    optional per-angle grid search over C, ``n_jobs`` angles in parallel).
    """
    return Pipeline(
        [
            ("features", CNNFeatures(net, batch_size=batch_size)),
            ("scale", StandardScaler()),
            ("pca", _pca_step(pca_components, random_state)),
            ("svr", _svr_step(search, svr_params, search_C, cv, n_jobs)),
        ]
    )


def make_cnn_ir(
    net,
    n_components: int = 50,
    *,
    pca_components=None,
    batch_size: int = 256,
    random_state=None,
    scale: bool = True,
    **gllim_params,
) -> Pipeline:
    """VGG-IR of Table 4.1: pretrained-network features → [StandardScaler] → [PCA] → GLLiM.

    GLLiM with K = ``n_components`` (50 in the thesis) and diagonal Σ_k on the features of the
    network pretrained for classification, "without performing the M-network step". Steps
    ``features``, ``scale`` (``StandardScaler``, or ``"passthrough"`` with ``scale=False``),
    ``pca`` (``"passthrough"`` unless ``pca_components``, e.g. 512 as in §4.5) and ``gllim``;
    see :func:`make_hog_ir` for K and ``gllim_params``.

    With ``pca_components``, ``scale=False`` is the proposal's own projection (a PCA of the raw
    trunk features, §4.5). Standardising first blows up the network's near-constant features
    (rarely active ReLUs) to unit variance; measured on the ``class`` heads, K = 50: test MAE
    29.2° with the scaler, 19.6° without (the mean pose: 18.5°).
    """
    params = {"covariance_type": "diag", **gllim_params}
    return Pipeline(
        [
            ("features", CNNFeatures(net, batch_size=batch_size)),
            ("scale", StandardScaler() if scale else "passthrough"),
            ("pca", _pca_step(pca_components, random_state)),
            ("gllim", GLLiM(n_components=n_components, random_state=random_state, **params)),
        ]
    )
