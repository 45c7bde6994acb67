"""Chapter 5: robust deep regression with DeepGUM — the experiments of notebook 05.

The models are the regression core's (``hw.regression.GaussianUniformMixture``,
``hw.regression.deepgum``); this folder holds what chapter 5 does with them:

===================  ===========================================================================
:mod:`.experiments`  the runs of Tables 5.1–5.4 and Figs. 5.3–5.8
:mod:`.datasets`     each experiment's data: the synthetic analogue or the registered real set
:mod:`.accuracy`     the L2 baseline's accuracy against its cost (what limits it)
:mod:`.fits`         one of L2, Biweight, DeepGUM trained once on a frozen pretrained trunk
:mod:`.outliers`     the controlled outliers of §5.4.4, the two-step yaw labels of §5.4.3
:mod:`.tables`       the results as notebook 05 shows them
:mod:`.plots`        the chapter's figures
:mod:`.thesis`       the thesis's numbers and the claims notebook 05 checks
:mod:`.sizes`        the sizes per profile, ``hw.profile().robust``
===================  ===========================================================================

Submodules load on first use; so do the names below (``hw.robust.run_figure_5_8``).
"""

from __future__ import annotations

from .._lazy import lazy_getattr
from . import sizes as sizes  # registers hw.profile().robust

_EXPORTS = {
    "Chapter5Sizes": "sizes",
    "Net": "fits",
    "RobustFit": "fits",
    "fit_robust": "fits",
    "run_figure_5_8": "experiments",
    "run_table_5_4": "experiments",
    "run_table_5_3": "experiments",
    "run_fashion": "experiments",
    "run_clean_seeds": "experiments",
    "run_tables_5_1_5_2": "experiments",
    "failure_curves": "experiments",
    "accuracy_vs_cost": "accuracy",
    "CostPoint": "accuracy",
    "figure_5_8_split": "experiments",
    "residual_mixture": "experiments",
}

__getattr__ = lazy_getattr(__name__, _EXPORTS)
