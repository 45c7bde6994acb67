"""Chapter 6: a comprehensive analysis of deep regression — the study behind notebook 06.

The networks are the regression core's (``hw.regression.backbones``, ``hw.regression.training``);
the statistics are ``hw.stats``'s (§6.4); the runs go through the study engine
(``hw.study``). This folder holds what chapter 6 does with them:

=====================  =========================================================================
:mod:`.problems`       the three problems of §6.2.2 (Biwi-, FLD-, Parse-like), split by identity
:mod:`.preprocessing`  the pre-processing variants of §6.6 and their common spaces
:mod:`.runs`           the study's run function: one variant trained on one problem
:mod:`.tables`         Tables 6.2–6.13 and Fig. 6.4's data, built from the study's store
:mod:`.plots`          Figs. 6.1–6.4
:mod:`.experiments`    what notebook 06 calls
:mod:`.thesis`         the thesis's Tables 6.2–6.13 as printed, and the claims notebook 06 checks
:mod:`.sizes`          the sizes per profile, ``hw.profile().analysis``
=====================  =========================================================================

Submodules load on first use; so do the names below (``hw.analysis.load_problem``).
"""

from __future__ import annotations

from .._lazy import lazy_getattr
from . import sizes as sizes  # registers hw.profile().analysis

_EXPORTS = {
    "AnalysisSizes": "sizes",
    "ProblemData": "problems",
    "load_problem": "problems",
    "deep_regression": "runs",
}

__getattr__ = lazy_getattr(__name__, _EXPORTS)
