"""Deep mixture of linear inverse regressions: the thesis's VGG-IR-FT (§4.3–4.5, Algorithm 1).

A ConvNet φ(i; w) maps an image onto a feature vector x ∈ ℝᴰ and a GLLiM layer (eq. 4.1, see
:mod:`.gllim`) models the *inverse* density p(x | y; θ) = Σ_k ν_k N(x; A_k y + b_k, Σ_k)
(eq. 4.2); the forward prediction ŷ = E[y | x] (eq. 4.4) is derived from it in closed form.
θ and w are trained by EM (Algorithm 1): E-step (posteriors μ_nk, eq. 4.5–4.6), M-GMM and
M-mapping steps (θ, by :class:`~.gllim.GLLiM`), and the M-network step, which minimises

    L(w) = Σ_n Σ_k μ_nk λ_k ‖A_k y_n + b_k − φ(i_n; w)‖²                      (eq. 4.9)

(eq. 4.8 with isotropic Σ_k = λ_k⁻¹ I) by gradient descent on the network.

The M-network step as a weighted L2 regression
----------------------------------------------
Write t_nk = A_k y_n + b_k (fixed during the step), w_n = Σ_k μ_nk λ_k and
t̄_n = Σ_k μ_nk λ_k t_nk / w_n. Expanding the squares,

    Σ_k μ_nk λ_k ‖t_nk − φ_n‖² = w_n ‖φ_n‖² − 2 φ_nᵀ Σ_k μ_nk λ_k t_nk + Σ_k μ_nk λ_k ‖t_nk‖²
                               = w_n ‖φ_n − t̄_n‖² + (Σ_k μ_nk λ_k ‖t_nk‖² − w_n ‖t̄_n‖²),

and the bracket does not depend on w. So eq. 4.9 is, up to a constant, the per-sample weighted
L2 loss of regressing φ(i_n) onto the fixed targets t̄_n with weights w_n — exactly what
:func:`~.training.fit` minimises with ``sample_weights`` (:func:`network_targets` computes
(t̄, w); :func:`inverse_regression_loss` is eq. 4.9 itself, for checking). The weights are
divided by their mean, which rescales the loss by a constant (the gradient step of SGD changes
scale with it; Adam's steps are invariant to it). With a diagonal Σ_k = diag(λ_kd)⁻¹ (§4.3's
assumption, eq. 4.8) the same algebra holds coordinate by coordinate: w_nd = Σ_k μ_nk λ_kd and
t̄_nd = Σ_k μ_nk λ_kd t_nkd / w_nd, i.e. per-component weights (N, D).

The network (§4.5 "ConvNet architectures")
------------------------------------------
φ = trunk → Linear(feature_dim, 512) → BatchNorm1d(512) (:class:`DeepIRNet`). The linear layer is
initialised with the principal axes of a PCA of the trunk's features ("initialize it with the
eigenvectors of a PCA trained on the output of the network"), and it is "added before the batch
normaliser", which keeps the feature-space targets from exploding and rules out the degenerate
maximum-likelihood solution A_k = 0, b_k = 0 (end of §4.4).

Order of the steps (§4.5, "In practice, we do not exactly iterate between E and M steps")
-----------------------------------------------------------------------------------------
Each outer iteration runs E, M-GMM and M-mapping *to convergence* with the network frozen, then
one M-network step of a few epochs. During the first ``frozen_e_steps`` outer iterations the
E-step is frozen: the posteriors stay at μ⁽⁰⁾, the K-means + GMM clustering of the targets
(end of §4.4). See :func:`fit_deep_ir` for the loop, line by line.

Without the M-network step (``DeepIRConfig(max_outer=0)``) the model is Table 4.1's *VGG-IR*
(CNN-IR): a GLLiM fitted on the frozen, whitened PCA features of the pretrained network.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
import torch
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.decomposition import PCA
from torch import nn

from ..profiles import seed_everything
from .backbones import BackboneConfig, RegressionNet, build_backbone
from .gllim import GLLiM
from .pretraining import load_pretrained
from .training import PrefixFeatures, TrainConfig, fit, predict, prefix_features
from .vanilla import _check_images  # the square uint8 check shared with DeepRegressor

__all__ = [
    "HISTORY_COLUMNS",
    "DeepIRConfig",
    "DeepIRNet",
    "DeepInverseRegressor",
    "fit_deep_ir",
    "inverse_regression_loss",
    "network_targets",
    "plot_history",
]

#: Columns of :attr:`DeepInverseRegressor.history_`, one row per outer iteration.
HISTORY_COLUMNS = (
    "iteration",
    "e_step_frozen",
    "gllim_iterations",
    "log_likelihood",
    "net_loss",
    "train_mae",
    "val_mae",
    "seconds",
)

_FEATURE_BATCH = 256  # mini-batch of the (no-grad) feature extraction


# --------------------------------------------------------------------------------------------
# configuration


def _default_network_config() -> TrainConfig:
    # The authors' public implementation (thesis ch. 4, footnote 1) runs 3 epochs per M-network
    # step; Adam with the common baselines' lr 10⁻⁴ and mini-batches of 128 (§5.4). No mirroring:
    # the feature-space targets t̄_n have no mirror rule.
    return TrainConfig(optimizer="adam", lr=1e-4, batch_size=128, max_epochs=3, progress=False)


@dataclass(frozen=True)
class DeepIRConfig:
    """Settings of deep inverse regression (:func:`fit_deep_ir`); defaults are the thesis's.

    Attributes
    ----------
    n_components : int
        K, the number of affine regressions; 2, the best on Biwi (Tables 4.1 and 4.2).
    covariance_type : {"iso", "diag"}
        Form of Σ_k, in the GLLiM *and* in the M-network loss: "iso" (Σ_k = λ_k⁻¹ I) is the
        assumption under which eq. 4.8 becomes eq. 4.9, and is used throughout so that the
        θ-steps and the network step optimise the same likelihood. "diag" (§4.3's model) gives
        eq. 4.8 with per-coordinate precisions, i.e. per-component weights (see the module
        docstring).
    proj_dim : int
        Size of the PCA-initialised linear layer before the batch normaliser, 512 (§4.5). When
        the trunk's features are smaller, ``min(proj_dim, feature_dim)`` is used.
    em_iterations : int
        The most E/M-GMM/M-mapping iterations of one θ-step ("when convergence has been
        reached", §4.5); 100, as the authors' implementation (``MAX_ITER_EM``).
    em_tol : float
        Convergence threshold ε of Algorithm 1 on the relative change of the per-sample
        log-likelihood (:class:`~.gllim.GLLiM`'s ``tol``).
    frozen_e_steps : int
        Number of first outer iterations whose M-network step uses the posteriors μ⁽⁰⁾ of the
        K-means + GMM clustering of the targets (the frozen E-step, end of §4.4: "a few
        iterations"; the thesis gives no number): 2. 0 never freezes.
    max_outer : int
        The most outer iterations (θ-step to convergence + one M-network step); 12, as the
        authors' implementation (``ITER``). 0 trains no network: Table 4.1's VGG-IR (CNN-IR).
    patience : int
        Stop when the validation MAE has not improved for this many outer iterations (not in the
        thesis, which runs a fixed number): 3.
    network : TrainConfig
        The optimisation of one M-network step (a few epochs, no inner validation); default
        Adam, lr 10⁻⁴, mini-batch 128, 3 epochs. Its seed is offset by the outer iteration, so
        that every step shuffles differently. ``mirror`` must be False.
    reg_covar : float
        Added to the diagonals of Γ_k and Σ_k (:class:`~.gllim.GLLiM`).
    pca_max_images : int or None
        Fit the initial PCA on at most this many training images (a random subset); ``None``:
        all of them.
    seed : int
        Seeds the network's initialisation, the K-means + GMM initialisation and the PCA subset.
    progress : bool
        A progress bar over the outer iterations.
    """

    n_components: int = 2  # Tables 4.1, 4.2: K = 2 is best on Biwi
    covariance_type: str = "iso"  # eq. 4.9 assumes Σ_k = λ_k⁻¹ I
    proj_dim: int = 512  # §4.5: "a fully connected layer of size 512"
    em_iterations: int = 100  # θ-step "until convergence" (§4.5); authors' MAX_ITER_EM
    em_tol: float = 1e-6
    frozen_e_steps: int = 2  # §4.4: "a few iterations" with the E-step frozen
    max_outer: int = 12  # authors' implementation: ITER = 12
    patience: int = 3  # not in the thesis
    network: TrainConfig = field(default_factory=_default_network_config)
    reg_covar: float = 1e-6
    pca_max_images: int | None = None
    seed: int = 0
    progress: bool = True

    def __post_init__(self) -> None:
        def integer(name: str, minimum: int) -> None:
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < minimum:
                raise ValueError(f"{name} must be an integer >= {minimum}, got {v!r}")

        for name, minimum in (
            ("n_components", 1),
            ("proj_dim", 1),
            ("em_iterations", 1),
            ("frozen_e_steps", 0),
            ("max_outer", 0),
            ("patience", 1),
            ("seed", 0),
        ):
            integer(name, minimum)
        if self.pca_max_images is not None:
            integer("pca_max_images", 1)
        if self.covariance_type not in ("iso", "diag"):
            raise ValueError(
                f"covariance_type must be 'iso' (eq. 4.9) or 'diag' (eq. 4.8), "
                f"got {self.covariance_type!r}"
            )
        for name in ("em_tol", "reg_covar"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not 0 <= v < math.inf:
                raise ValueError(f"{name} must be a non-negative finite number, got {v!r}")
        if not isinstance(self.network, TrainConfig):
            raise ValueError(f"network must be a TrainConfig, got {type(self.network).__name__}")
        if self.network.mirror:
            raise ValueError(
                "network.mirror must be False: the feature-space targets of the M-network step "
                "have no mirror rule"
            )
        if not isinstance(self.progress, bool):
            raise ValueError(f"progress must be True or False, got {self.progress!r}")


# --------------------------------------------------------------------------------------------
# the network


class DeepIRNet(nn.Module):
    """φ(i; w): a backbone's trunk, then Linear(feature_dim, proj_dim) and BatchNorm1d (§4.5).

    Parameters
    ----------
    backbone : RegressionNet
        Its :meth:`~.backbones.RegressionNet.features` (the trunk, ρ(·)) are used; its own ``bn``
        and ``reg`` head is not part of φ and is frozen. Its frozen blocks (below
        ``finetune_from``) stay frozen and in eval mode.
    proj_dim : int
        Output size, 512 in §4.5; ``min(proj_dim, backbone.feature_dim)`` is used (a PCA cannot
        have more axes than the features have dimensions).

    Attributes
    ----------
    backbone : RegressionNet
    proj : torch.nn.Linear
        The PCA-initialised linear layer (:meth:`init_projection`).
    bn : torch.nn.BatchNorm1d
        The batch normaliser after it (end of §4.4).
    out_dim : int
        D, the dimension of the features x = φ(i) seen by the GLLiM.
    """

    def __init__(self, backbone: RegressionNet, proj_dim: int = 512) -> None:
        super().__init__()
        if not isinstance(backbone, RegressionNet):
            raise TypeError(f"backbone must be a RegressionNet, got {type(backbone).__name__}")
        if isinstance(proj_dim, bool) or not isinstance(proj_dim, int) or proj_dim < 1:
            raise ValueError(f"proj_dim must be a positive integer, got {proj_dim!r}")
        self.backbone = backbone
        backbone.bn.requires_grad_(False)  # the backbone's head is not used by φ
        backbone.reg.requires_grad_(False)
        self.out_dim = min(proj_dim, backbone.feature_dim)
        self.proj = nn.Linear(backbone.feature_dim, self.out_dim)
        self.bn = nn.BatchNorm1d(self.out_dim)

    def trunk_features(self, x: torch.Tensor) -> torch.Tensor:
        """The backbone's features (N, feature_dim), the input of :attr:`proj`."""
        return self.backbone.features(x)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """x = φ(i; w), shape (N, out_dim)."""
        return self.bn(self.proj(self.backbone.features(x)))

    @property
    def has_frozen_prefix(self) -> bool:
        """Whether the backbone has frozen blocks (see :func:`~.training.prefix_features`)."""
        return self.backbone.has_frozen_prefix

    def prefix_forward(self, x: torch.Tensor) -> torch.Tensor:
        """The output of the backbone's frozen blocks."""
        return self.backbone.prefix_forward(x)

    def forward_from_prefix(self, h: torch.Tensor) -> torch.Tensor:
        """φ from the frozen blocks' output ``h``:
        ``forward(x) == forward_from_prefix(prefix_forward(x))``."""
        return self.bn(self.proj(self.backbone.features_from_prefix(h)))

    def trainable_parameters(self) -> list[nn.Parameter]:
        """The parameters the M-network step optimises (those with ``requires_grad``)."""
        return [p for p in self.parameters() if p.requires_grad]

    @torch.no_grad()
    def init_projection(self, images, batch_size: int = _FEATURE_BATCH) -> PCA:
        """Initialise :attr:`proj` as the PCA projection of the trunk's features (§4.5).

        A :class:`sklearn.decomposition.PCA` with ``out_dim`` components is fitted on the trunk
        features of ``images`` (eval mode); the layer's weight becomes the principal axes
        (``components_``, signs as scikit-learn's ``svd_flip`` fixes them) and its bias
        −components_ · mean_, so that ``proj(f) == pca.transform(f)``. The batch normaliser
        after it standardises these scores, as §4.5 intends ("this layer is added before the
        batch normalizer"): its running statistics start at the scores' mean (0) and variances
        (the PCA's explained variances), γ = 1 and β = 0, so that φ starts as the *whitened* PCA
        scores in eval mode (and, up to the mini-batch statistics, in train mode).

        Whitening matters for the isotropic Σ_k of eq. 4.9: with the raw scores (variances
        spanning orders of magnitude) one λ_k for every feature is badly wrong, and on the
        ``class`` heads the GLLiM on them predicted worse than the mean pose (test MAE 52.6°
        for K = 2, iso; 16.8° on the whitened scores; measured with notebook 04's features).

        Parameters
        ----------
        images : uint8 array (N, S, S, C), float tensor (N, C, S, S) or PrefixFeatures
            Training images (or a subset); N must be at least ``out_dim``.

        Returns
        -------
        sklearn.decomposition.PCA
            The fitted PCA (``svd_solver="full"``, float64).
        """
        n = len(images)
        if n < self.out_dim:
            raise ValueError(
                f"the PCA initialisation needs at least proj_dim = {self.out_dim} images, got "
                f"{n}; lower proj_dim or give more training images"
            )
        feats = _trunk_features(self, images, batch_size).astype(np.float64)
        pca = PCA(n_components=self.out_dim, svd_solver="full").fit(feats)
        weight = torch.as_tensor(pca.components_, dtype=self.proj.weight.dtype)
        bias = torch.as_tensor(-pca.components_ @ pca.mean_, dtype=self.proj.bias.dtype)
        self.proj.weight.copy_(weight)
        self.proj.bias.copy_(bias)
        var = torch.as_tensor(pca.explained_variance_, dtype=self.bn.running_var.dtype)
        self.bn.running_mean.zero_()
        self.bn.running_var.copy_(var)
        self.bn.weight.fill_(1.0)
        self.bn.bias.zero_()
        return pca


def _trunk_features(net: DeepIRNet, images, batch_size: int = _FEATURE_BATCH) -> np.ndarray:
    """Trunk features (N, feature_dim) in eval mode without gradients; restores the mode.
    ``images`` may be :class:`~.training.PrefixFeatures` of the backbone's frozen blocks."""
    from .training import images_to_tensor

    def trunk(s: int) -> torch.Tensor:
        if isinstance(images, PrefixFeatures):
            return net.backbone.features_from_prefix(images.features[s : s + batch_size])
        return net.trunk_features(images_to_tensor(images[s : s + batch_size]))

    was_training = net.training
    net.eval()
    with torch.no_grad():
        out = [trunk(s).numpy() for s in range(0, len(images), batch_size)]
    net.train(was_training)
    return np.concatenate(out)


# --------------------------------------------------------------------------------------------
# the M-network step (eq. 4.9)


def _precisions(gllim: GLLiM) -> np.ndarray:
    """λ_k = 1 / σ_k²: (K,) for "iso", (K, D) for "diag"."""
    if gllim.covariance_type not in ("iso", "diag"):
        raise ValueError("the M-network step needs an 'iso' or 'diag' GLLiM covariance")
    return 1.0 / np.asarray(gllim.sigma_, dtype=np.float64)


def network_targets(y, posteriors, A, b, precision) -> tuple[np.ndarray, np.ndarray]:
    """The targets t̄_n and weights w_n that turn eq. 4.9 into a weighted L2 loss.

    t_nk = A_k y_n + b_k, w_n = Σ_k μ_nk λ_k, t̄_n = Σ_k μ_nk λ_k t_nk / w_n, so that
    Σ_k μ_nk λ_k ‖t_nk − φ_n‖² = w_n ‖φ_n − t̄_n‖² + a term without φ (module docstring).

    Parameters
    ----------
    y : array (N, L)
        Targets (the GLLiM's inputs, here standardised).
    posteriors : array (N, K)
        μ_nk.
    A : array (K, D, L)
    b : array (K, D)
    precision : array (K,) or (K, D)
        λ_k (isotropic Σ_k, eq. 4.9) or per-coordinate λ_kd (diagonal Σ_k, eq. 4.8).

    Returns
    -------
    targets : ndarray (N, D)
        t̄_n (0 where the weight is 0).
    weights : ndarray (N,) for isotropic precisions, (N, D) for diagonal ones
        w_n (or w_nd).
    """
    y = np.asarray(y, dtype=np.float64)
    mu = np.asarray(posteriors, dtype=np.float64)
    A = np.asarray(A, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    lam = np.asarray(precision, dtype=np.float64)
    t = np.einsum("kdl,nl->nkd", A, y) + b[None]  # t_nk, (N, K, D)
    if lam.ndim == 1:  # isotropic: one weight per sample
        c = mu * lam[None, :]  # μ_nk λ_k, (N, K)
        weights = c.sum(axis=1)
        num = np.einsum("nk,nkd->nd", c, t)
        den = weights[:, None]
    else:  # diagonal: one weight per sample and coordinate
        c = mu[:, :, None] * lam[None]  # μ_nk λ_kd, (N, K, D)
        weights = c.sum(axis=1)
        num = (c * t).sum(axis=1)
        den = weights
    targets = np.divide(num, den, out=np.zeros_like(num), where=den > 0)
    return targets, weights


def inverse_regression_loss(phi: torch.Tensor, y, posteriors, A, b, precision) -> torch.Tensor:
    """Eq. 4.9, L(w) = Σ_n Σ_k μ_nk λ_k ‖A_k y_n + b_k − φ_n‖² (eq. 4.8's Mahalanobis form
    with per-coordinate λ_kd for a diagonal Σ_k), as a differentiable function of φ (N, D).

    The training uses the equivalent weighted L2 of :func:`network_targets`; this direct form is
    there to check the equivalence.
    """
    dt = phi.dtype
    y, mu, A, b, lam = (
        torch.as_tensor(np.asarray(a), dtype=dt) for a in (y, posteriors, A, b, precision)
    )
    t = torch.einsum("kdl,nl->nkd", A, y) + b[None]
    sq = (t - phi[:, None, :]) ** 2  # (N, K, D)
    if lam.ndim == 1:
        return (mu * lam[None] * sq.sum(dim=2)).sum()
    return (mu[:, :, None] * lam[None] * sq).sum()


# --------------------------------------------------------------------------------------------
# helpers of the estimator


def _check_targets(y, n: int, name: str) -> np.ndarray:
    y = np.asarray(y, dtype=np.float64)
    if y.ndim != 2 or len(y) != n:
        raise ValueError(f"{name} must have shape ({n}, L), got {y.shape}")
    if not np.isfinite(y).all():
        raise ValueError(f"{name} holds NaN or infinite values")
    return y


def _features(net: DeepIRNet, images) -> np.ndarray:
    """x_n = φ(i_n) in eval mode, without gradients, as float64 (N, D)."""
    return predict(net, images, batch_size=_FEATURE_BATCH).astype(np.float64)


# --------------------------------------------------------------------------------------------
# the estimator


class DeepInverseRegressor(RegressorMixin, BaseEstimator):
    """VGG-IR-FT: a ConvNet with a GLLiM output layer, trained by EM (§4.3–4.5, Algorithm 1).

    Parameters
    ----------
    backbone : BackboneConfig, optional
        The trunk; ``input_size``, ``in_channels`` and ``output_dim`` are taken from the data.
        Default VGG-16 (§4.5) at width 0.25, fine-tuned from CB⁵ (Table 6.1's baseline).
    config : DeepIRConfig, optional
        The EM settings (default :class:`DeepIRConfig`). ``DeepIRConfig(max_outer=0)`` is
        Table 4.1's VGG-IR (CNN-IR): a GLLiM on the frozen whitened PCA features, no fine-tuning.
    pretrained : dict, optional
        Trunk weights from :func:`~.pretraining.pretrain_classification` (its ``state_dict``).
    standardize : bool
        Standardise the targets (zero mean, unit variance per component, as
        :class:`~.vanilla.DeepRegressor`) before everything — K-means/GMM, GLLiM and the
        network step — and map the predictions back.

    Attributes
    ----------
    net_ : DeepIRNet
        The network of the best outer iteration (eval mode).
    gllim_ : GLLiM
        The GLLiM fitted on that network's training features.
    pca_ : sklearn.decomposition.PCA
        The PCA that initialised ``net_.proj``.
    initial_posteriors_ : ndarray (N, K)
        μ⁽⁰⁾, the K-means + GMM posteriors of the standardised targets.
    posteriors_ : list of ndarray
        The posteriors μ used by each M-network step (μ⁽⁰⁾ during the frozen E-steps).
    history_ : pandas.DataFrame
        One row per outer iteration (:data:`HISTORY_COLUMNS`); row 0 is the model before any
        M-network step (the CNN-IR). See :func:`fit_deep_ir`.
    best_iteration_ : int
        The row whose network and GLLiM are kept (lowest validation MAE; the last row without
        validation data).
    stopped_early_ : bool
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
        """Train on images ``X`` (N, S, S, C) uint8 and targets ``y`` (N, L) by Algorithm 1,
        keeping the outer iteration with the lowest MAE on ``(X_val, y_val)`` when given.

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
        if (X_val is None) != (y_val is None):
            raise ValueError("give both X_val and y_val, or neither")
        if X_val is not None:
            X_val = _check_images(X_val, "X_val")
            if X_val.shape[1:] != X.shape[1:]:
                raise ValueError(
                    f"X_val has images of shape {X_val.shape[1:]}, but X has {X.shape[1:]}"
                )
            y_val = _check_targets(y_val, len(X_val), "y_val")
            if y_val.shape[1] != y.shape[1]:
                raise ValueError(f"y_val has {y_val.shape[1]} targets, y has {y.shape[1]}")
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

    def features(self, X) -> np.ndarray:
        """x = φ(i), the features the GLLiM sees (N, D)."""
        X = self._check_predict_images(X)
        return _features(self.net_, X)

    def predict(self, X) -> np.ndarray:
        """ŷ = E[y | φ(i)] (eq. 4.4), (N, L), in the units of the training targets."""
        X = self._check_predict_images(X)
        z = self.gllim_.predict(_features(self.net_, X))
        return z * self.target_scale_ + self.target_mean_

    def plot_history(self, ax=None):
        """:func:`plot_history` of :attr:`history_`."""
        return plot_history(self.history_, ax=ax, best_iteration=self.best_iteration_)

    def _check_predict_images(self, X) -> np.ndarray:
        X = _check_images(X, "X")
        if not hasattr(self, "net_"):
            raise RuntimeError("this DeepInverseRegressor is not fitted yet: call fit first")
        cfg = self.net_.backbone.config
        expected = (cfg.input_size, cfg.input_size, cfg.in_channels)
        if X.shape[1:] != expected:
            raise ValueError(f"X has images of shape {X.shape[1:]}, the network expects {expected}")
        return X


# --------------------------------------------------------------------------------------------
# the training function


def fit_deep_ir(
    backbone: BackboneConfig,
    config: DeepIRConfig,
    images: np.ndarray,
    y: np.ndarray,
    val_images: np.ndarray | None = None,
    val_y: np.ndarray | None = None,
    *,
    unstandardize=lambda z: z,
    pretrained: dict | None = None,
) -> dict:
    """Algorithm 1 in the practical order of §4.5; returns the fitted attributes as a dict.

    Row t of the history is: M-network step t (none for t = 0), using the posteriors μ of row
    t − 1's θ-step (eq. 4.9); then the features x_n = φ(i_n) are recomputed and the θ-step runs
    on them — E, M-GMM and M-mapping to convergence (``em_iterations``, ``em_tol``), or, while
    the E-step is frozen (rows 0 … frozen_e_steps − 1, i.e. for the first ``frozen_e_steps``
    network steps), only the M-steps from μ⁽⁰⁾ (GLLiM with ``init=μ⁽⁰⁾, max_iter=1``) with μ⁽⁰⁾
    kept as the posteriors; then the validation MAE of that GLLiM on φ(validation images). The
    θ-step of row t is thus both the model evaluated in row t and the E/M step of outer
    iteration t + 1. Full EM warm-starts from the previous θ-step's E-step posteriors.

    Parameters
    ----------
    y, val_y : ndarray (N, L)
        Training targets already standardised, validation targets in their own units
        (``unstandardize`` maps GLLiM predictions back to them).

    Returns
    -------
    dict
        ``net_``, ``gllim_``, ``pca_``, ``initial_posteriors_``, ``posteriors_``,
        ``history_``, ``best_iteration_``, ``stopped_early_`` (see
        :class:`DeepInverseRegressor`).
    """
    from tqdm.auto import tqdm

    K, ct = config.n_components, config.covariance_type
    y_raw = unstandardize(y)

    # a. the network: pretrained trunk, then the PCA-initialised projection and BN
    seed_everything(config.seed)
    trunk = build_backbone(backbone)
    if pretrained is not None:
        load_pretrained(trunk, pretrained)
    net = DeepIRNet(trunk, proj_dim=config.proj_dim)
    if len(images) < net.out_dim:
        raise ValueError(
            f"the PCA initialisation needs at least proj_dim = {net.out_dim} training images, "
            f"got {len(images)}; lower proj_dim"
        )
    # the frozen blocks' outputs, once for all the M-network steps and feature extractions
    # (training.prefix_features: same results, a fraction of the FLOPs)
    budget = config.network.prefix_cache_mb * 2**20
    train_in = (budget > 0 and prefix_features(net, images, max_bytes=budget)) or images
    val_in = val_images
    if val_images is not None and isinstance(train_in, PrefixFeatures):
        val_in = prefix_features(net, val_images, max_bytes=budget - train_in.nbytes) or val_images

    pca_images = train_in
    if config.pca_max_images is not None and config.pca_max_images < len(images):
        if config.pca_max_images < net.out_dim:
            raise ValueError(
                f"pca_max_images = {config.pca_max_images} is smaller than proj_dim = {net.out_dim}"
            )
        rng = np.random.default_rng(config.seed)
        subset = np.sort(rng.choice(len(images), config.pca_max_images, False))
        pca_images = (
            PrefixFeatures(train_in.features[subset])
            if isinstance(train_in, PrefixFeatures)
            else images[subset]
        )
    pca = net.init_projection(pca_images)

    # b. μ⁽⁰⁾: K-means then a GMM on the (standardised) targets (end of §4.4)
    def gllim(**kw) -> GLLiM:
        return GLLiM(
            n_components=kw.pop("n_components", K),
            covariance_type=ct,
            reg_covar=config.reg_covar,
            random_state=config.seed,
            **kw,
        )

    mu0 = gllim().initial_responsibilities(y)

    def theta_step(x: np.ndarray, frozen: bool, warm: np.ndarray) -> tuple[GLLiM, np.ndarray]:
        """E, M-GMM, M-mapping (to convergence, or M only from μ⁽⁰⁾); returns the GLLiM and
        the posteriors the next M-network step uses."""
        if frozen:
            model = gllim(init=mu0, max_iter=1).fit(x, y)
            kept = [k for k in range(K) if k not in set(model.removed_components_)]
            return model, mu0[:, kept]
        model = gllim(
            n_components=warm.shape[1], init=warm, max_iter=config.em_iterations, tol=config.em_tol
        ).fit(x, y)
        return model, model.responsibilities_

    def mae(model: GLLiM, x: np.ndarray, target: np.ndarray) -> float:
        return float(np.mean(np.abs(unstandardize(model.predict(x)) - target)))

    def frozen_at(row: int) -> bool:  # row t's θ-step gives the posteriors of network step t+1
        return row < config.frozen_e_steps and row < config.max_outer

    rows, posteriors_used = [], []
    best = {"mae": math.inf, "row": 0, "state": None, "gllim": None}
    bad, stopped_early = 0, False
    bar = tqdm(total=config.max_outer + 1, desc="outer iterations", disable=not config.progress)
    model = mu = None
    for t in range(config.max_outer + 1):
        t0 = time.perf_counter()
        # c. M-network step t: minimise eq. 4.9 as a weighted L2 on the targets t̄_n
        net_loss = math.nan
        if t > 0:
            posteriors_used.append(mu)
            targets, weights = network_targets(y, mu, model.A_, model.b_, _precisions(model))
            step = dataclasses.replace(config.network, seed=(config.network.seed + t) % 2**32)
            hist = fit(
                net,
                (train_in, targets.astype(np.float32)),
                None,
                step,
                sample_weights=(weights / weights.mean()).astype(np.float32),
            )
            net_loss = float(hist.epochs[-1]["train_loss"])

        # θ-step on the new features (the E/M steps of iteration t + 1), then evaluation
        x = _features(net, train_in)
        frozen = frozen_at(t)
        model, mu = theta_step(x, frozen, mu0 if model is None else model.responsibilities_)
        val_mae = math.nan
        if val_images is not None:
            val_mae = mae(model, _features(net, val_in), val_y)
        rows.append(
            {
                "iteration": t,
                "e_step_frozen": frozen,
                "gllim_iterations": int(model.n_iter_),
                "log_likelihood": float(model.log_likelihood_[-1]),
                "net_loss": net_loss,
                "train_mae": mae(model, x, y_raw),
                "val_mae": val_mae,
                "seconds": time.perf_counter() - t0,
            }
        )
        bar.update(1)
        bar.set_postfix(val_mae=f"{val_mae:.4g}", loss=f"{net_loss:.4g}")

        # d. keep the best network + GLLiM; stop after `patience` rows without improvement
        if val_images is None or val_mae < best["mae"]:
            best.update(mae=val_mae, row=t, gllim=model, state=copy.deepcopy(net.state_dict()))
            bad = 0
        else:
            bad += 1
            if bad >= config.patience:
                stopped_early = t < config.max_outer
                break
    bar.close()

    net.load_state_dict(best["state"])
    net.eval()
    history = pd.DataFrame(rows, columns=list(HISTORY_COLUMNS))
    return {
        "net_": net,
        "gllim_": best["gllim"],
        "pca_": pca,
        "initial_posteriors_": mu0,
        "posteriors_": posteriors_used,
        "history_": history,
        "best_iteration_": int(best["row"]),
        "stopped_early_": stopped_early,
    }


# --------------------------------------------------------------------------------------------
# plotting


def plot_history(history: pd.DataFrame, ax=None, best_iteration: int | None = None):
    """Training and validation MAE per outer iteration, frozen E-steps shaded; returns the Axes.

    Parameters
    ----------
    history : pandas.DataFrame
        :attr:`DeepInverseRegressor.history_`.
    best_iteration : int, optional
        Marked with a dashed line (the kept model).
    """
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(5, 3.5))
    it = history["iteration"]
    ax.plot(it, history["train_mae"], marker="o", label="train MAE")
    if history["val_mae"].notna().any():
        ax.plot(it, history["val_mae"], marker="o", label="validation MAE")
    frozen = history.loc[history["e_step_frozen"], "iteration"]
    for i, row in enumerate(frozen):
        ax.axvspan(
            row - 0.5,
            row + 0.5,
            color="grey",
            alpha=0.15,
            lw=0,
            label="frozen E-step" if i == 0 else None,
        )
    if best_iteration is not None:
        ax.axvline(best_iteration, color="grey", linestyle="--", label="kept model")
    ax.set_xlabel("outer iteration (0: before fine-tuning)")
    ax.set_ylabel("mean absolute error")
    ax.legend()
    return ax
