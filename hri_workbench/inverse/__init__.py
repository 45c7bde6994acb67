"""Chapter 4: deep mixture of linear inverse regressions — the experiments of notebook 04.

The models are the regression core's (``hw.regression.GLLiM``, ``hw.regression.deep_ir``); this
folder holds what chapter 4 does with them: Table 4.1's feature baselines (:mod:`.baselines`:
HOG and CNN features, SVR and GLLiM read-outs), Fig. 4.2's EM toy (:mod:`.toy`), the runs of
Tables 4.1, 4.2 and 4.4 and the fold protocol of §4.5 (:mod:`.experiments`), the sizes per
profile (:mod:`.sizes`, ``hw.profile().inverse``) and the thesis's numbers (:mod:`.thesis`).
Submodules load on first use.
"""

from __future__ import annotations

from .._lazy import lazy_getattr
from . import sizes as sizes  # registers hw.profile().inverse

__getattr__ = lazy_getattr(__name__, {})
