"""Improved Fisher vectors of sets of local descriptors (Perronnin, Sánchez & Mensink 2010) [152].

Each box's (or pair's) *set* of local descriptors is reduced to half its dimension by PCA and
encoded as an improved Fisher vector of a diagonal Gaussian mixture of κ components:
:class:`FisherVectorEncoder`, of dimension ``2·κ·d'`` with ``d' = round(d/2)``. The thesis uses
κ = 128 and then reduces the Fisher vectors to 1500 dimensions by a PCA trained on a balanced
set (§2.7); that last step belongs to the model.
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.decomposition import PCA
from sklearn.mixture import GaussianMixture
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted

from ...validation import check_real

__all__ = ["FisherVectorEncoder"]


def _check_sets(sets, n_features: int | None = None) -> list[np.ndarray]:
    if isinstance(sets, np.ndarray) and sets.ndim == 2:
        raise TypeError("sets must be a list of (n_i, d) arrays (one per box), not one array")
    out = []
    for i, s in enumerate(sets):
        s = np.asarray(s, dtype=float)
        if s.ndim == 1 and s.size == 0 and n_features is not None:
            s = s.reshape(0, n_features)
        if s.ndim != 2:
            raise ValueError(f"sets[{i}] must be a 2-D array (n_i, d), got shape {s.shape}")
        if n_features is None:
            n_features = s.shape[1]
        if s.shape[1] != n_features:
            raise ValueError(f"sets[{i}] has {s.shape[1]} features, expected {n_features}")
        if not np.isfinite(s).all():
            raise ValueError(f"sets[{i}] holds non-finite values")
        out.append(s)
    return out


class FisherVectorEncoder(TransformerMixin, BaseEstimator):
    """PCA + diagonal GMM + improved Fisher vector of sets of local descriptors (§2.6).

    ``fit`` stacks the training sets' descriptors (at most ``max_fit_samples`` of them, drawn
    at random), reduces them to ``d' = max(1, round(pca_fraction · d))`` dimensions by PCA
    (the D/2 of §2.6) and fits a diagonal :class:`~sklearn.mixture.GaussianMixture` of κ
    components. ``transform`` maps each set X = {x_n} (N descriptors, PCA-projected) to the
    gradients of the average log-likelihood with respect to the means and standard deviations,
    written here by hand (no installed library computes Fisher vectors)::

        G_μk = 1/(N √w_k)  Σ_n γ_nk (x_n − μ_k) / σ_k
        G_σk = 1/(N √2w_k) Σ_n γ_nk [(x_n − μ_k)² / σ_k² − 1]

    (γ_nk the posteriors), concatenated as [G_μ1 … G_μκ, G_σ1 … G_σκ] (dimension 2·κ·d'), then
    power-normalised (sign(z)|z|^power) and L2-normalised (the "improved" Fisher vector). An
    empty set gives the zero vector.

    Parameters
    ----------
    n_components : int
        κ (128 in §2.7).
    pca_fraction : float
        Fraction of the descriptor dimension kept by the PCA.
    power : float
        Exponent of the power normalisation (1 disables it).
    normalize : bool
        Apply the power and L2 normalisations (False gives the raw gradients).
    var_floor : float
        Variance floor of the mixture, relative to the mean variance of the projected
        descriptors (passed as ``reg_covar``): static trajectories give many identical
        descriptors, on which a mixture component would otherwise collapse.
    max_fit_samples : int
        Descriptors used to fit the PCA and the mixture.
    max_iter : int
        EM iterations of the mixture.
    random_state : int, RandomState or None

    Attributes
    ----------
    pca_ : PCA
    gmm_ : GaussianMixture
    n_features_in_ : int
        d.
    n_features_out_ : int
        2·κ·d'.
    """

    def __init__(
        self,
        n_components: int = 16,
        pca_fraction: float = 0.5,
        *,
        power: float = 0.5,
        normalize: bool = True,
        var_floor: float = 1e-3,
        max_fit_samples: int = 100_000,
        max_iter: int = 100,
        random_state=None,
    ):
        self.n_components = n_components
        self.pca_fraction = pca_fraction
        self.power = power
        self.normalize = normalize
        self.var_floor = var_floor
        self.max_fit_samples = max_fit_samples
        self.max_iter = max_iter
        self.random_state = random_state

    def fit(self, sets, y=None):
        """Fit the PCA and the mixture on the descriptors of the training ``sets``.

        Parameters
        ----------
        sets : sequence of arrays (n_i, d)
            One set of local descriptors per box (or pair) of the training scenes.
        """
        sets = _check_sets(sets)
        if not sets:
            raise ValueError("fit needs at least one set of descriptors")
        x = np.concatenate(sets)
        d = x.shape[1]
        check_real(self.pca_fraction, "pca_fraction", low=0.0, high=1.0, low_open=True)
        n_pca = max(1, round(self.pca_fraction * d))
        rng = check_random_state(self.random_state)
        if len(x) > self.max_fit_samples:
            x = x[rng.choice(len(x), self.max_fit_samples, replace=False)]
        if len(x) < max(self.n_components, n_pca):
            raise ValueError(
                f"fit needs at least {max(self.n_components, n_pca)} descriptors "
                f"(n_components={self.n_components}, PCA dimension {n_pca}), got {len(x)}"
            )
        self.pca_ = PCA(n_components=n_pca, random_state=rng).fit(x)
        z = self.pca_.transform(x)
        floor = self.var_floor * max(float(z.var(axis=0).mean()), np.finfo(float).tiny)
        self.gmm_ = GaussianMixture(
            n_components=self.n_components,
            covariance_type="diag",
            reg_covar=floor,
            max_iter=self.max_iter,
            random_state=rng,
        ).fit(z)
        self.n_features_in_ = d
        self.n_features_out_ = 2 * self.n_components * n_pca
        return self

    def transform(self, sets) -> np.ndarray:
        """Fisher vectors of the ``sets``: float array (n_sets, 2·κ·d')."""
        check_is_fitted(self, "gmm_")
        sets = _check_sets(sets, self.n_features_in_)
        n_sets = len(sets)
        counts = np.array([len(s) for s in sets], dtype=int)
        out = np.zeros((n_sets, self.n_features_out_))
        if counts.sum() == 0:
            return out
        z = self.pca_.transform(np.concatenate(sets))
        gamma = np.concatenate(
            [self.gmm_.predict_proba(z[i : i + 50_000]) for i in range(0, len(z), 50_000)]
        )
        # zero-, first- and second-order statistics of each set (one matrix product per set)
        w, mu, var = self.gmm_.weights_, self.gmm_.means_, self.gmm_.covariances_  # (κ, d')
        s0 = np.zeros((n_sets, self.n_components))
        s1 = np.zeros((n_sets, *mu.shape))
        s2 = np.zeros((n_sets, *mu.shape))
        bounds = np.concatenate([[0], np.cumsum(counts)])
        z2 = z * z
        for i in np.flatnonzero(counts):
            lo, hi = bounds[i], bounds[i + 1]
            s0[i] = gamma[lo:hi].sum(axis=0)
            s1[i] = gamma[lo:hi].T @ z[lo:hi]
            s2[i] = gamma[lo:hi].T @ z2[lo:hi]
        n = np.maximum(counts, 1)[:, None, None].astype(float)
        s0 = s0[:, :, None]
        g_mu = (s1 - mu * s0) / (np.sqrt(var) * n * np.sqrt(w)[:, None])
        g_sig = ((s2 - 2 * mu * s1 + mu**2 * s0) / var - s0) / (n * np.sqrt(2 * w)[:, None])
        out = np.concatenate([g_mu.reshape(n_sets, -1), g_sig.reshape(n_sets, -1)], axis=1)
        if self.normalize:
            out = np.sign(out) * np.abs(out) ** self.power
            norm = np.linalg.norm(out, axis=1, keepdims=True)
            out = np.divide(out, norm, out=np.zeros_like(out), where=norm > 0)
        return out
