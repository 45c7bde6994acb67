"""The baselines of Table 4.1 that are not fine-tuned: HOG-SVR, HOG-IR, VGG-SVR and VGG-IR (§4.5).

§4.5 of the thesis compares seven head-pose regressors on Biwi (Table 4.1). Besides the
mean-pose estimator "(0°, 0°, 0°)" (:func:`~hri_workbench.regression.vanilla.mean_pose_baseline`),
the fine-tuned vanilla regressor VGG-FCL-FT (:class:`~hri_workbench.regression.vanilla.
DeepRegressor`) and the proposal VGG-IR-FT, four baselines fit a regressor on *fixed* features:

* **HOG-SVR** (:func:`make_hog_svr`): "An SVR is trained using the HOG representation of the
  input images. The HOG features [...] were extracted following the same strategy as in [42],
  i.e. a HOG pyramid (p-HOG) by stacking HOG descriptors at multiple resolutions and providing a
  feature vector of dimension 1888" ([42]: Drouard et al., head pose by probabilistic
  high-dimensional regression). :class:`~.hog.HOGPyramid` is that p-HOG; its default layout
  gives exactly 1888 dimensions at 64×64 (see the class).
* **HOG-IR** (:func:`make_hog_ir`): "An inverse regression (IR) approach equivalent to the model
  described in [37] with a mixture of 50 affine mappings is trained using HOG features", i.e.
  GLLiM with K = 50 (the proposal without its M-network step).
* **VGG-SVR** and **VGG-IR** (:func:`make_cnn_svr`, :func:`make_cnn_ir`): the same two regressors
  on the output of the network pretrained for classification, with its softmax layer removed
  and *no fine-tuning* (:class:`~.cnn_features.CNNFeatures`). Here the network is a
  :class:`~hri_workbench.regression.backbones.RegressionNet` whose trunk comes from
  :func:`~hri_workbench.regression.pretraining.pretrain_classification` (our stand-in for
  ImageNet); the features are ``net.features(x)``, the representation that enters BN + REG.

What is a library call and what is ours: the HOG descriptor is ``skimage.feature.hog``, the grey
conversion ``skimage.color.rgb2gray`` and the pyramid's downscaling ``skimage.transform.resize``
(with anti-aliasing); the SVR, the scaler, the PCA, the grid search, the one-SVR-per-angle wrapper
and the pipelines are scikit-learn (``SVR``, ``StandardScaler``, ``PCA``, ``GridSearchCV``,
``MultiOutputRegressor``, ``Pipeline``). Ours are the stacking of the HOG levels
(:class:`~.hog.HOGPyramid`, in :mod:`.hog`), the batched, gradient-free feature extraction of a
torch network (:class:`~.cnn_features.CNNFeatures`, in :mod:`.cnn_features`; both re-exported
here) and the inverse regression, GLLiM
(:class:`~hri_workbench.regression.gllim.GLLiM`, written by hand: no Python library implements
it).

Hyper-parameters the thesis does not give (its SVR's C, ε and kernel width; any PCA) are chosen
here and documented on each factory. All pipelines take uint8 RGB images (N, S, S, 3) and targets
in degrees (N, 3), and are ordinary scikit-learn estimators (``clone``, ``GridSearchCV``, …).
"""

from __future__ import annotations

from collections.abc import Sequence

from sklearn.decomposition import PCA
from sklearn.model_selection import GridSearchCV
from sklearn.multioutput import MultiOutputRegressor
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVR

from ..regression.gllim import GLLiM
from .cnn_features import CNNFeatures
from .hog import HOGPyramid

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


def _svr_step(
    search: bool, svr_params: dict, search_C: Sequence[float], cv: int, n_jobs: int | None = None
):
    """One SVR per angle, optionally with a per-angle grid search over C."""
    params = {**SVR_DEFAULTS, **svr_params}
    svr = SVR(**params)
    if search:
        svr = GridSearchCV(
            svr, {"C": list(search_C)}, cv=cv, scoring="neg_mean_absolute_error", n_jobs=None
        )
    # libsvm is single-threaded: the angles' SVRs run side by side with n_jobs
    return MultiOutputRegressor(svr, n_jobs=n_jobs)


def _pca_step(pca_components, random_state):
    """A PCA step, or ``"passthrough"`` without ``pca_components``."""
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
