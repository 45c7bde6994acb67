"""VGG-IR-FT as a scikit-learn estimator: :class:`DeepInverseRegressor` (§4.3–4.5)."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
from sklearn.base import BaseEstimator, RegressorMixin

from ..backbones import BackboneConfig
from ..training import check_uint8_images
from .algorithm import fit_deep_ir
from .config import DeepIRConfig
from .network import features
from .plots import plot_collapse, plot_history

__all__ = ["DeepInverseRegressor"]


class DeepInverseRegressor(RegressorMixin, BaseEstimator):
    """VGG-IR-FT: a ConvNet with a GLLiM output layer, trained by EM (§4.3–4.5, Algorithm 1).

    Parameters
    ----------
    backbone : BackboneConfig, optional
        The trunk; ``input_size``, ``in_channels`` and ``output_dim`` are taken from the data.
        Default VGG-16 (§4.5) at width 0.25, fine-tuned from CB⁵ (Table 6.1's baseline).
    config : DeepIRConfig, optional
        The EM settings (default :class:`DeepIRConfig`). ``DeepIRConfig(max_outer=0)`` is
        Table 4.1's VGG-IR (CNN-IR): a GLLiM on the frozen PCA features, no fine-tuning.
    pretrained : dict, optional
        Trunk weights from :func:`~..pretraining.pretrain_classification` (its ``state_dict``).
    standardize : bool
        Standardise the targets (zero mean, unit variance per component, as
        :class:`~..vanilla.DeepRegressor`) before everything — K-means/GMM, GLLiM and the
        network step — and map the predictions back.

    Attributes
    ----------
    net_ : DeepIRNet
        The network of the best outer iteration (eval mode).
    gllim_ : GLLiM
        The GLLiM fitted on that network's training features (the read-out of
        ``config.readout_covariance`` / ``readout_holdout`` when set).
    pca_ : sklearn.decomposition.PCA
        The PCA that initialised ``net_.proj``.
    initial_posteriors_ : ndarray (N, K)
        μ⁽⁰⁾, the K-means + GMM posteriors of the standardised targets (of the training images
        not held out, with ``config.readout_holdout``).
    posteriors_ : list of ndarray
        The posteriors μ used by each M-network step (μ⁽⁰⁾ during the frozen E-steps).
    history_ : pandas.DataFrame
        One row per outer iteration (:data:`HISTORY_COLUMNS`); row 0 is the model before any
        M-network step (the CNN-IR). See :func:`~.algorithm.fit_deep_ir`.
    best_iteration_ : int
        The row whose network and GLLiM are kept (lowest validation MAE; the last row without
        validation data).
    stopped_early_ : bool
    readouts_ : dict
        For each read-out of ``config.tracked_readouts``: its ``history`` (with its own
        ``train_mae`` and ``val_mae``), ``best_iteration``, ``stopped_early``, the kept
        network's ``state`` and ``gllim``, the ``posteriors`` of its rows; see
        :meth:`with_readout`. Empty without tracked read-outs.
    target_mean_, target_scale_ : ndarray (L,)
    """

    def __init__(
        self,
        backbone: BackboneConfig | None = None,
        config: DeepIRConfig | None = None,
        pretrained: dict | None = None,
        standardize: bool = True,
    ):
        self.backbone = backbone
        self.config = config
        self.pretrained = pretrained
        self.standardize = standardize

    def fit(self, X, y, X_val=None, y_val=None):
        """Train on images ``X`` (N, S, S, C) uint8 and targets ``y`` (N, L) by Algorithm 1.

        The outer iteration with the lowest MAE on ``(X_val, y_val)``, when given, is kept.

        Returns
        -------
        self

        Raises
        ------
        ValueError
            Images that are not uint8 (N, S, S, C), targets with the wrong number of rows, a
            validation set without targets or with other images, K larger than the number of
            samples, or fewer training images than the projection's dimension.
        """
        cfg = self.config if self.config is not None else DeepIRConfig()
        if not isinstance(cfg, DeepIRConfig):
            raise ValueError(f"config must be a DeepIRConfig, got {type(cfg).__name__}")
        X = _check_images(X, "X")
        y = _check_targets(y, len(X), "y")
        if cfg.n_components > len(X):
            raise ValueError(
                f"n_components={cfg.n_components} is larger than the number of training "
                f"samples ({len(X)})"
            )
        X_val, y_val = _check_validation(X_val, y_val, X, y)
        backbone = self.backbone or BackboneConfig(arch="vgg16", width=0.25)
        backbone = dataclasses.replace(
            backbone, output_dim=y.shape[1], input_size=X.shape[1], in_channels=X.shape[3]
        )
        if self.standardize:
            self.target_mean_ = y.mean(axis=0)
            std = y.std(axis=0)
            self.target_scale_ = np.where(std > 0, std, 1.0)
        else:
            self.target_mean_ = np.zeros(y.shape[1])
            self.target_scale_ = np.ones(y.shape[1])
        result = fit_deep_ir(
            backbone,
            cfg,
            X,
            (y - self.target_mean_) / self.target_scale_,
            X_val,
            y_val,
            unstandardize=lambda z: z * self.target_scale_ + self.target_mean_,
            pretrained=self.pretrained,
        )
        for name, value in result.items():
            setattr(self, name, value)
        self.n_features_in_ = int(np.prod(X.shape[1:]))
        return self

    def with_readout(self, covariance: str) -> DeepInverseRegressor:
        """The model of a fit with ``readout_covariance=covariance``, from a tracked read-out.

        The network's training does not depend on the read-out (the M-network steps use the
        θ-step's GLLiM), so a fit with ``config.tracked_readouts`` containing ``covariance``
        already went through every row such a fit would: this returns a new estimator with
        that read-out's kept network, GLLiM, history and kept row (this one is unchanged).

        Raises
        ------
        ValueError
            When ``covariance`` was not tracked by this fit.
        """
        tracked = getattr(self, "readouts_", None)
        if tracked is None:
            raise RuntimeError("this DeepInverseRegressor is not fitted yet: call fit first")
        if covariance not in tracked:
            raise ValueError(
                f"read-out {covariance!r} was not tracked by this fit (config.tracked_readouts "
                f"= {tuple(tracked)})"
            )
        r = tracked[covariance]
        out = copy.copy(self)
        out.config = dataclasses.replace(
            self.config, readout_covariance=covariance, tracked_readouts=()
        )
        out.net_ = copy.deepcopy(self.net_)
        out.net_.load_state_dict(r["state"])
        out.net_.eval()
        out.gllim_, out.history_ = r["gllim"], r["history"].copy()
        out.posteriors_ = list(r["posteriors"])
        out.best_iteration_, out.stopped_early_ = r["best_iteration"], r["stopped_early"]
        out.readouts_ = {}
        return out

    def features(self, X) -> np.ndarray:
        """The features x = φ(i) that the GLLiM sees, (N, D)."""
        X = self._check_predict_images(X)
        return features(self.net_, X)

    def predict(self, X) -> np.ndarray:
        """ŷ = E[y | φ(i)] (eq. 4.4), (N, L), in the units of the training targets."""
        X = self._check_predict_images(X)
        z = self.gllim_.predict(features(self.net_, X))
        return z * self.target_scale_ + self.target_mean_

    def plot_history(self, ax=None):
        """:func:`plot_history` of :attr:`history_`."""
        return plot_history(self.history_, ax=ax, best_iteration=self.best_iteration_)

    def plot_collapse(self, axes=None):
        """:func:`plot_collapse` of :attr:`history_` (read-out vs ridge, span(A) share, spectra)."""
        return plot_collapse(self.history_, axes=axes, best_iteration=self.best_iteration_)

    def _check_predict_images(self, X) -> np.ndarray:
        X = _check_images(X, "X")
        if not hasattr(self, "net_"):
            raise RuntimeError("this DeepInverseRegressor is not fitted yet: call fit first")
        cfg = self.net_.backbone.config
        expected = (cfg.input_size, cfg.input_size, cfg.in_channels)
        if X.shape[1:] != expected:
            raise ValueError(f"X has images of shape {X.shape[1:]}, the network expects {expected}")
        return X


def _check_images(X, name: str) -> np.ndarray:
    return check_uint8_images(X, name, square=True)


def _check_targets(y, n: int, name: str) -> np.ndarray:
    y = np.asarray(y, dtype=np.float64)
    if y.ndim != 2 or len(y) != n:
        raise ValueError(f"{name} must have shape ({n}, L), got {y.shape}")
    if not np.isfinite(y).all():
        raise ValueError(f"{name} holds NaN or infinite values")
    return y


def _check_validation(X_val, y_val, X: np.ndarray, y: np.ndarray):
    """The validation images and targets (both or neither), checked against the training set."""
    if (X_val is None) != (y_val is None):
        raise ValueError("give both X_val and y_val, or neither")
    if X_val is None:
        return None, None
    X_val = _check_images(X_val, "X_val")
    if X_val.shape[1:] != X.shape[1:]:
        raise ValueError(f"X_val has images of shape {X_val.shape[1:]}, but X has {X.shape[1:]}")
    y_val = _check_targets(y_val, len(X_val), "y_val")
    if y_val.shape[1] != y.shape[1]:
        raise ValueError(f"y_val has {y_val.shape[1]} targets, y has {y.shape[1]}")
    return X_val, y_val
