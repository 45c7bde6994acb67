"""Algorithm 1 of the thesis, deep inverse regression by EM, in the practical order of §4.5.

Order of the steps (§4.5, "In practice, we do not exactly iterate between E and M steps")
-----------------------------------------------------------------------------------------
Each outer iteration runs E, M-GMM and M-mapping *to convergence* with the network frozen, then
one M-network step of a few epochs. During the first ``frozen_e_steps`` outer iterations the
E-step is frozen: the posteriors stay at μ⁽⁰⁾, the K-means + GMM clustering of the targets
(end of §4.4). See :func:`fit_deep_ir` for the loop, line by line.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import time

import numpy as np
import pandas as pd

from ...profiles import seed_everything
from ...progress import finish, progress_bar
from ..backbones import BackboneConfig, build_backbone
from ..gllim import GLLiM
from ..pretraining import load_pretrained
from ..training import PrefixFeatures, TrainConfig, fit, prefix_features
from .config import DeepIRConfig
from .diagnostics import DIAGNOSTIC_COLUMNS, diagnostics
from .network import DeepIRNet, features
from .network_step import network_targets, precisions

__all__ = ["HISTORY_COLUMNS", "fit_deep_ir"]

#: Columns of :attr:`~.estimator.DeepInverseRegressor.history_`, one row per outer iteration.
HISTORY_COLUMNS = (
    "iteration",
    "e_step_frozen",
    "gllim_iterations",
    "log_likelihood",
    "net_loss",
    "train_mae",
    "val_mae",
    "theta_val_mae",
    *DIAGNOSTIC_COLUMNS,
    "seconds",
)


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
    iteration t + 1 — unless one of the read-out options (``readout_covariance``,
    ``readout_holdout``, not in the thesis) fits another GLLiM to predict and to be evaluated
    (``val_mae``; ``theta_val_mae`` is the θ-step's own). Each read-out of
    ``tracked_readouts`` (an option, not in the thesis) is refitted after every θ-step too and
    early-stops on its own: the loop then goes on until every read-out has stopped, the
    predicting one's rows, kept network and GLLiM unchanged (``readouts_``). Full EM
    warm-starts from the previous θ-step's E-step posteriors. Each row also holds
    :func:`~.diagnostics.diagnostics` of its θ-step (the share of the residual in span(A_k),
    the spectrum of A_kᵀ Σ_k⁻¹ A_k, a ridge probe of the features): how the degenerate
    solution of eq. 4.9 shows itself (issue 18).

    Parameters
    ----------
    y, val_y : ndarray (N, L)
        Training targets already standardised, validation targets in their own units
        (``unstandardize`` maps GLLiM predictions back to them).

    Returns
    -------
    dict
        ``net_``, ``gllim_``, ``pca_``, ``initial_posteriors_``, ``posteriors_``,
        ``history_``, ``best_iteration_``, ``stopped_early_``, ``readouts_`` (see
        :class:`~.estimator.DeepInverseRegressor`).
    """

    def mae(model: GLLiM, x: np.ndarray, target: np.ndarray) -> float:
        return float(np.mean(np.abs(unstandardize(model.predict(x)) - target)))

    # the images kept out of everything but the read-out GLLiM (``readout_holdout``, an option)
    images, y, hold_images, hold_y = _holdout_split(config, images, y)
    y_raw = unstandardize(y)

    # a. the network: pretrained trunk, then the PCA-initialised projection and BN; the frozen
    # blocks' outputs once for all the M-network steps and feature extractions
    net = _initial_network(backbone, config, len(images), pretrained)
    train_in, val_in, hold_in = _frozen_prefix_outputs(net, config, images, val_images, hold_images)
    pca = net.init_projection(
        _pca_images(config, images, train_in, net.out_dim), whiten=config.whiten_pca
    )
    # b. μ⁽⁰⁾: K-means then a GMM on the (standardised) targets (end of §4.4)
    theta_step = _ThetaStep(config, y)

    rows, posteriors_used = [], []
    best = _Best()
    # read-outs followed beside the predicting one (``tracked_readouts``, an option)
    tracked = {cov: _Tracked(config) for cov in config.tracked_readouts}
    primary_rows = None  # the rows of the predicting read-out, once its patience has ended
    bar = progress_bar(
        total=config.max_outer + 1, desc="outer iterations", disable=not config.progress
    )
    model = mu = None
    for t in range(config.max_outer + 1):
        t0 = time.perf_counter()
        # c. M-network step t: minimise eq. 4.9 as a weighted L2 on the targets t̄_n
        net_loss = math.nan
        if t > 0:
            posteriors_used.append(mu)
            net_loss = _network_step(net, train_in, y, mu, model, config.network, t)

        # θ-step on the new features (the E/M steps of iteration t + 1), then evaluation
        x = features(net, train_in)
        frozen = t < config.frozen_e_steps and t < config.max_outer  # gives step t+1's μ
        model, mu = theta_step(
            x, frozen, theta_step.mu0 if model is None else model.responsibilities_
        )
        val_x = None if val_images is None else features(net, val_in)
        hold = None if hold_in is None else (features(net, hold_in), hold_y)
        readout = _readout(config, model, x, y, hold)
        val_mae = math.nan if val_x is None else mae(readout, val_x, val_y)
        theta_val_mae = val_mae
        if readout is not model and val_x is not None:
            theta_val_mae = mae(model, val_x, val_y)
        rows.append(
            {
                "iteration": t,
                "e_step_frozen": frozen,
                "gllim_iterations": int(model.n_iter_),
                "log_likelihood": float(model.log_likelihood_[-1]),
                "net_loss": net_loss,
                "train_mae": mae(readout, x, y_raw),
                "val_mae": val_mae,
                "theta_val_mae": theta_val_mae,
                **diagnostics(model, x, y, y_raw, val_x, val_y),
                "seconds": time.perf_counter() - t0,
            }
        )
        for cov, track in tracked.items():
            if not track.done:
                other = _readout(
                    dataclasses.replace(config, readout_covariance=cov), model, x, y, hold
                )
                other_val = math.nan if val_x is None else mae(other, val_x, val_y)
                track.update(t, mae(other, x, y_raw), other_val, other, net, val_x is None)
        bar.update(1)
        bar.set_postfix(val_mae=f"{val_mae:.4g}", loss=f"{net_loss:.4g}")

        # d. keep the best network + GLLiM; stop after `patience` rows without improvement
        if primary_rows is None:
            best.update(t, val_mae, readout, net, always=val_images is None)
            if best.bad_rows >= config.patience:
                best.stopped_early = t < config.max_outer
                primary_rows = t + 1
        if primary_rows is not None and all(track.done for track in tracked.values()):
            break
    finish(bar)  # full even when early stopping ended it
    primary_rows = len(rows) if primary_rows is None else primary_rows
    history = pd.DataFrame(rows, columns=list(HISTORY_COLUMNS))
    readouts = {cov: track.result(history, posteriors_used) for cov, track in tracked.items()}
    net.load_state_dict(best.state)
    net.eval()
    return {
        "net_": net,
        "gllim_": best.gllim,
        "pca_": pca,
        "initial_posteriors_": theta_step.mu0,
        "posteriors_": posteriors_used[: primary_rows - 1],
        "history_": history.iloc[:primary_rows].copy(),
        "best_iteration_": int(best.row),
        "stopped_early_": best.stopped_early,
        "readouts_": readouts,
    }


# --------------------------------------------------------------------------------------------
# the steps of fit_deep_ir


def _initial_network(
    backbone: BackboneConfig, config: DeepIRConfig, n_images: int, pretrained: dict | None
) -> DeepIRNet:
    """φ before any training: the (pretrained) trunk, seeded, with the projection and BN."""
    seed_everything(config.seed)
    trunk = build_backbone(backbone)
    if pretrained is not None:
        load_pretrained(trunk, pretrained)
    net = DeepIRNet(trunk, proj_dim=config.proj_dim)
    if n_images < net.out_dim:
        raise ValueError(
            f"the PCA initialisation needs at least proj_dim = {net.out_dim} training images, "
            f"got {n_images}; lower proj_dim"
        )
    return net


def _frozen_prefix_outputs(net: DeepIRNet, config: DeepIRConfig, images, *others):
    """The inputs of φ (training, then each of ``others``): the frozen blocks' outputs.

    Or the images themselves; ``None`` stays ``None``.

    The outputs when they fit in ``config.network.prefix_cache_mb``
    (:func:`~..training.prefix_features`: same results, a fraction of the FLOPs).
    """
    budget = config.network.prefix_cache_mb * 2**20
    cached = prefix_features(net, images, max_bytes=budget) if budget > 0 else None
    if cached is None:
        return images, *others
    budget -= cached.nbytes
    out = [cached]
    for part in others:
        part_cached = None
        if part is not None and budget > 0:
            part_cached = prefix_features(net, part, max_bytes=budget)
        if part_cached is not None:
            budget -= part_cached.nbytes
        out.append(part if part_cached is None else part_cached)
    return tuple(out)


def _holdout_split(config: DeepIRConfig, images, y):
    """(training images, targets, held-out images, targets).

    No held-out part without ``readout_holdout``; it is a random subset (seed ``config.seed``).
    """
    if config.readout_holdout == 0:
        return images, y, None, None
    n_hold = round(config.readout_holdout * len(images))
    least = config.n_components * (y.shape[1] + 2)  # L + 2 samples per affine map (§4.4)
    if n_hold < least or len(images) - n_hold < least:
        raise ValueError(
            f"readout_holdout = {config.readout_holdout} keeps {n_hold} of {len(images)} "
            f"training images apart; each part needs at least K (L + 2) = {least}"
        )
    order = np.random.default_rng(config.seed).permutation(len(images))
    keep, hold = np.sort(order[n_hold:]), np.sort(order[:n_hold])
    return images[keep], y[keep], images[hold], y[hold]


def _readout(config: DeepIRConfig, model: GLLiM, x, y, hold) -> GLLiM:
    """The GLLiM that predicts: the θ-step's ``model``, or one refitted.

    ``readout_covariance``: on the same features ``x``, from ``model``'s posteriors;
    ``readout_holdout``: on the held-out features, ``hold`` = (features, targets).
    """
    if hold is None and config.readout_covariance is None:
        return model
    kw = dict(
        n_components=len(model.weights_),
        covariance_type=config.readout_covariance or config.covariance_type,
        max_iter=config.em_iterations,
        tol=config.em_tol,
        reg_covar=config.reg_covar,
        random_state=config.seed,
    )
    if hold is not None:
        return GLLiM(**kw).fit(*hold)
    return GLLiM(init=model.responsibilities_, **kw).fit(x, y)


def _pca_images(config: DeepIRConfig, images, train_in, out_dim: int):
    """The inputs the PCA is fitted on: all, or a random subset of ``pca_max_images``."""
    if config.pca_max_images is None or config.pca_max_images >= len(images):
        return train_in
    if config.pca_max_images < out_dim:
        raise ValueError(
            f"pca_max_images = {config.pca_max_images} is smaller than proj_dim = {out_dim}"
        )
    rng = np.random.default_rng(config.seed)
    subset = np.sort(rng.choice(len(images), config.pca_max_images, False))
    if isinstance(train_in, PrefixFeatures):
        return PrefixFeatures(train_in.features[subset])
    return images[subset]


class _ThetaStep:
    """The θ-step: E, M-GMM and M-mapping on fixed features, by :class:`~..gllim.GLLiM`.

    Attributes
    ----------
    mu0 : ndarray (N, K)
        μ⁽⁰⁾, the K-means + GMM posteriors of the targets (end of §4.4).
    """

    def __init__(self, config: DeepIRConfig, y: np.ndarray) -> None:
        self.config, self.y = config, y
        self.mu0 = self._gllim().initial_responsibilities(y)

    def _gllim(self, **kw) -> GLLiM:
        return GLLiM(
            n_components=kw.pop("n_components", self.config.n_components),
            covariance_type=self.config.covariance_type,
            reg_covar=self.config.reg_covar,
            random_state=self.config.seed,
            **kw,
        )

    def __call__(self, x: np.ndarray, frozen: bool, warm: np.ndarray) -> tuple[GLLiM, np.ndarray]:
        """The GLLiM on features ``x`` and the posteriors the next M-network step uses.

        Frozen E-step: the M-steps from μ⁽⁰⁾ only (one iteration), μ⁽⁰⁾ kept as the posteriors
        (without the components the GLLiM removed); otherwise EM to convergence, warm-started
        from the posteriors ``warm``.
        """
        if frozen:
            model = self._gllim(init=self.mu0, max_iter=1).fit(x, self.y)
            removed = set(model.removed_components_)
            kept = [k for k in range(self.config.n_components) if k not in removed]
            return model, self.mu0[:, kept]
        model = self._gllim(
            n_components=warm.shape[1],
            init=warm,
            max_iter=self.config.em_iterations,
            tol=self.config.em_tol,
        ).fit(x, self.y)
        return model, model.responsibilities_


def _network_step(
    net: DeepIRNet, train_in, y, mu, gllim: GLLiM, step_config: TrainConfig, t: int
) -> float:
    """M-network step ``t``: eq. 4.9 as the weighted L2 on the targets t̄_n.

    The weights are divided by their mean and the step's seed is offset by ``t``, so that every
    step shuffles differently. Returns the last epoch's training loss.
    """
    targets, weights = network_targets(y, mu, gllim.A_, gllim.b_, precisions(gllim))
    step = dataclasses.replace(step_config, seed=(step_config.seed + t) % 2**32)
    hist = fit(
        net,
        (train_in, targets.astype(np.float32)),
        None,
        step,
        sample_weights=(weights / weights.mean()).astype(np.float32),
    )
    return float(hist.epochs[-1]["train_loss"])


class _Best:
    """The outer iteration kept so far (lowest validation MAE) and the patience count."""

    def __init__(self) -> None:
        self.mae, self.row, self.state, self.gllim = math.inf, 0, None, None
        self.bad_rows, self.stopped_early = 0, False

    def update(self, row: int, mae: float, gllim: GLLiM, net: DeepIRNet, *, always: bool) -> None:
        """Keep row ``row`` if its MAE is the lowest (or ``always``, without validation)."""
        if always or mae < self.mae:
            self.mae, self.row, self.gllim = mae, row, gllim
            self.state = copy.deepcopy(net.state_dict())
            self.bad_rows = 0
        else:
            self.bad_rows += 1


class _Tracked:
    """A read-out followed beside the predicting one (``tracked_readouts``): its rows and best."""

    def __init__(self, config: DeepIRConfig) -> None:
        self.config, self.best, self.rows, self.done = config, _Best(), [], False

    def update(self, row: int, train_mae: float, val_mae: float, gllim, net, always: bool) -> None:
        """Record row ``row``; early-stop exactly as the predicting read-out would."""
        self.rows.append({"train_mae": train_mae, "val_mae": val_mae})
        self.best.update(row, val_mae, gllim, net, always=always)
        if self.best.bad_rows >= self.config.patience:
            self.best.stopped_early, self.done = row < self.config.max_outer, True
        elif row == self.config.max_outer:
            self.done = True

    def result(self, history: pd.DataFrame, posteriors: list) -> dict:
        """An entry of ``readouts_``: the history with its own MAEs, its kept row and model."""
        own = history.iloc[: len(self.rows)].copy()
        for column in ("train_mae", "val_mae"):
            own[column] = [r[column] for r in self.rows]
        return {
            "state": self.best.state,
            "gllim": self.best.gllim,
            "history": own,
            "posteriors": posteriors[: len(self.rows) - 1],
            "best_iteration": int(self.best.row),
            "stopped_early": self.best.stopped_early,
        }
