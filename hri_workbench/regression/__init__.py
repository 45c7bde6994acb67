"""The shared models of chapters 4–6 (no chapter experiments here; those are in inverse/, robust/).

Submodules load on first use (``hw.regression.training`` …):

- ``backbones`` — VGG-16 and ResNet-50 with the block names and variants of chapter 6;
- ``training`` — the training loop and what it is made of (config, mirroring, the frozen prefix);
- ``metrics`` — the errors of the thesis's tables;
- ``vanilla`` — vanilla deep regression (VGG-FCL-FT, the L2 baseline); ``pretraining`` — the
  classification pretext task that stands in for ImageNet;
- ``gllim`` — GLLiM (§4.3–4.4); ``deep_ir`` — deep inverse regression, VGG-IR-FT (§4.5);
- ``gum`` — the Gaussian-uniform mixture (§5.3.1); ``deepgum`` — DeepGUM (Algorithm 2) and its
  baselines, with ``biweight``;
- ``arrays`` — the estimators' array inputs; ``sizes`` — the profile's sizes.
"""

from __future__ import annotations

from .._lazy import lazy_getattr
from . import sizes as sizes  # registers hw.profile().regression

# public names of DESIGN §5, importable from the package itself: hw.regression.GLLiM
_EXPORTS = {
    "GLLiM": "gllim",
    "GaussianUniformMixture": "gum",
    "DeepInverseRegressor": "deep_ir",
    "DeepRegressor": "vanilla",
}


__getattr__ = lazy_getattr(__name__, _EXPORTS)
