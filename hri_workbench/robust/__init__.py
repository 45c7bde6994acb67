"""Chapter 5: robust deep regression with DeepGUM — the experiments of notebook 05.

The models are the regression core's (``hw.regression.GaussianUniformMixture``,
``hw.regression.deepgum``); this folder holds what chapter 5 does with them: the controlled
outliers of §5.4.4 and the two-step labels of §5.4.3 (:mod:`.outliers`), the runs of Fig. 5.8
and Table 5.4 (:mod:`.experiments`), the sizes per profile (:mod:`.sizes`,
``hw.profile().robust``) and the thesis's numbers (:mod:`.thesis`). Submodules load on first
use.
"""

from __future__ import annotations

from .._lazy import lazy_getattr
from . import sizes as sizes  # registers hw.profile().robust

__getattr__ = lazy_getattr(__name__, {})
