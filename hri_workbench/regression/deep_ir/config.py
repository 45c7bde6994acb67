"""The settings of deep inverse regression, :class:`DeepIRConfig`; the defaults are the thesis's."""

from __future__ import annotations

from dataclasses import dataclass, field

from ...validation import check_choice, check_int, check_real
from ..training import TrainConfig

__all__ = ["DeepIRConfig"]


def _default_network_config() -> TrainConfig:
    # The thesis gives no optimiser for the M-network step; the authors' public implementation
    # (thesis ch. 4, footnote 1; Stephlat/DMLIR, deepMLIR.py) runs NB_EPOCH = 3 epochs per step
    # with SGD(lr=0.1, momentum=0.9, nesterov=True) on mini-batches of BATCH_SIZE = 128 (its
    # Keras `decay=1e-6` per update is left out: under 0.1 % over a step). No mirroring: neither
    # the thesis's chapter 4 nor DMLIR mirrors, and the feature-space targets have no mirror rule.
    return TrainConfig(
        optimizer="sgd",
        lr=0.1,
        momentum=0.9,
        nesterov=True,
        batch_size=128,
        max_epochs=3,
        progress=False,
    )


@dataclass(frozen=True)
class DeepIRConfig:
    """Settings of deep inverse regression (:func:`~.algorithm.fit_deep_ir`), the thesis's.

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
        log-likelihood (:class:`~..gllim.GLLiM`'s ``tol``).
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
        the authors' (DMLIR ``deepMLIR.py``; the thesis is silent): SGD, lr 0.1, Nesterov
        momentum 0.9, mini-batch 128, 3 epochs. Its seed is offset by the outer iteration, so
        that every step shuffles differently. ``mirror`` must be False.
    reg_covar : float
        Added to the diagonals of Γ_k and Σ_k (:class:`~..gllim.GLLiM`).
    whiten_pca : bool
        Start the batch normaliser's running variances at the PCA's explained variances, so that
        φ starts as the *whitened* PCA scores (every axis unit variance). Off by default: the
        thesis says only that the layer is initialised "with the eigenvectors of a PCA" (§4.5)
        and the authors' code (DMLIR ``PCA_init.py``, a freshly added Keras BatchNormalization)
        starts from the raw PCA scores. Whitening gives hundreds of noise axes unit variance,
        which an isotropic Σ_k weighs like the pose axes (issue 18).
    readout_covariance : {None, "iso", "diag", "full"}
        The GLLiM that predicts (eq. 4.4; also the validation MAE that picks the kept outer
        iteration): ``None``, the θ-step's own (the thesis); otherwise a GLLiM with this Σ_k
        refitted on the same training features, from the θ-step's posteriors, after every
        θ-step. The θ-steps and the M-network step keep ``covariance_type``. Not in the thesis:
        an option against the over-counted residual in span(A_k) (issue 18).
    readout_holdout : float
        Keep this fraction of the training images out of the θ-steps and the M-network steps,
        and fit the predicting GLLiM (``readout_covariance`` or ``covariance_type``, EM from a
        K-means + GMM start) on their features instead: residuals the network was not fitted
        to, so that Σ_k measures its real error. 0 (the thesis) uses every image for
        everything. Not in the thesis (issue 18).
    tracked_readouts : tuple of {"iso", "diag", "full"}
        Read-outs followed beside the predicting one, as ``readout_covariance`` would fit them
        (on the same features, from the θ-step's posteriors), each with its own validation MAE,
        kept row and patience; the outer loop runs until each has stopped, and the predicting
        read-out's history, kept row and model are those of a fit without them.
        :meth:`~.estimator.DeepInverseRegressor.with_readout` then gives, for each, the model a
        fit with ``readout_covariance`` set to it gives, without training the network again
        (the network steps use the θ-step, not the read-out). Not in the thesis: it saves a
        training per read-out variant (issue 18). Empty by default.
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
    whiten_pca: bool = False  # thesis §4.5 and DMLIR PCA_init.py: the raw PCA scores
    readout_covariance: str | None = None  # not in the thesis: the θ-step's GLLiM predicts
    readout_holdout: float = 0.0  # not in the thesis: every training image for everything
    tracked_readouts: tuple[str, ...] = ()  # not in the thesis: no read-out beside the θ-step's
    pca_max_images: int | None = None
    seed: int = 0
    progress: bool = True

    def __post_init__(self) -> None:
        for name, minimum in (
            ("n_components", 1),
            ("proj_dim", 1),
            ("em_iterations", 1),
            ("frozen_e_steps", 0),
            ("max_outer", 0),
            ("patience", 1),
            ("seed", 0),
        ):
            check_int(getattr(self, name), name, low=minimum)
        if self.pca_max_images is not None:
            check_int(self.pca_max_images, "pca_max_images", low=1)
        check_choice(self.covariance_type, "covariance_type", ("iso", "diag"))
        if self.readout_covariance is not None:
            check_choice(self.readout_covariance, "readout_covariance", ("iso", "diag", "full"))
        check_real(self.readout_holdout, "readout_holdout", low=0, high=1, high_open=True)
        if isinstance(self.tracked_readouts, str):
            raise ValueError(
                f"tracked_readouts must be a tuple of covariance types, got the string "
                f"{self.tracked_readouts!r}; write ({self.tracked_readouts!r},)"
            )
        for cov in self.tracked_readouts:
            check_choice(cov, "tracked_readouts", ("iso", "diag", "full"))
        for name in ("em_tol", "reg_covar"):
            check_real(getattr(self, name), name, low=0)
        if not isinstance(self.network, TrainConfig):
            raise ValueError(f"network must be a TrainConfig, got {type(self.network).__name__}")
        if self.network.mirror:
            raise ValueError(
                "network.mirror must be False: the feature-space targets of the M-network step "
                "have no mirror rule"
            )
        for name in ("progress", "whiten_pca"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")
