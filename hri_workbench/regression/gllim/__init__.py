"""GLLiM: a Gaussian mixture of linear inverse regressions (thesis §4.3–4.4, eq. 4.1–4.6).

The regression layer of chapter 4's *deep mixture of linear inverse regressions* is the
Gaussian Locally-Linear Mapping (GLLiM) of Deleforge, Forbes & Horaud (2015), "High-dimensional
regression with Gaussian mixtures and partially-latent response variables" (thesis ref. [37]),
in its fully observed ("hybrid" with no latent response W) form. It is written here by hand
because no maintained Python library implements it (scikit-learn has no mixture of regressions;
the authors' reference implementations are MATLAB and the R package ``xLLiM``).

Model (inverse regression, eq. 4.1), with a low-dimensional target y ∈ ℝᴸ as the *input* and a
high-dimensional feature vector x ∈ ℝᴰ as the *output*::

    P(Z = k) = π_k,     y | Z=k ~ N(c_k, Γ_k),     x | y, Z=k ~ N(A_k y + b_k, Σ_k).

The inverse parameters θ = {π_k, c_k, Γ_k, A_k, b_k, Σ_k} are estimated by EM (§4.4,
Algorithm 1 without its M-network step); the forward parameters θ* of p(y | x) (eq. 4.3) follow
in closed form (the formulas after eq. 4.3) and give the prediction ŷ = E[y | x] (eq. 4.4).

Its parts: :mod:`.em` (the E-, M-GMM and M-mapping steps, derived there from eq. 4.7),
:mod:`.params` (the inverse parameters θ and the forward ones θ* with the Woodbury evaluation
of the gate), :mod:`.linalg` (regularised Cholesky factors and Gaussian log-densities) and
:mod:`.estimator` (:class:`GLLiM`, the scikit-learn estimator that runs the EM loop). The names
of the former module ``gllim.py`` are importable from this package.
"""

from __future__ import annotations

from .estimator import GLLiM
from .linalg import GLLiMWarning
from .params import ForwardParams, InverseParams

__all__ = ["ForwardParams", "GLLiM", "GLLiMWarning", "InverseParams"]
