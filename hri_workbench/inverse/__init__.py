"""Chapter 4: deep mixture of linear inverse regressions — the experiments of notebook 04.

The models are the regression core's (``hw.regression.GLLiM``, ``hw.regression.deep_ir``); this
folder holds what chapter 4 does with them:

=====================  =========================================================================
:mod:`.experiments`    the runs of Tables 4.1, 4.2 and 4.4
:mod:`.methods`        the seven regressors of Table 4.1, each fitted once on a split
:mod:`.variants`       what makes VGG-IR-FT work: the proposal's variants beside VGG-FCL-FT
:mod:`.protocol`       identity-disjoint splits, §4.5's fold protocol, Table 4.4's subsampling
:mod:`.tables`         results as tables: one row per fit, mean ± std over runs, paired errors
:mod:`.baselines`      the HOG-SVR, HOG-IR, VGG-SVR and VGG-IR pipelines
:mod:`.hog`            the HOG pyramid (p-HOG) of [42]
:mod:`.cnn_features`   the features of a pretrained network, not fine-tuned
:mod:`.toy`            Fig. 4.2's EM toy
:mod:`.plots`          the chapter's figures
:mod:`.thesis`         the thesis's numbers and the claims notebook 04 checks
:mod:`.sizes`          the sizes per profile, ``hw.profile().inverse``
=====================  =========================================================================

Submodules load on first use; so do the names below (``hw.inverse.run_table_4_1``).
"""

from __future__ import annotations

from .._lazy import lazy_getattr
from . import sizes as sizes  # registers hw.profile().inverse

_EXPORTS = {
    "Chapter4Sizes": "sizes",
    "FitResult": "methods",
    "Setup": "methods",
    "fit_predict": "methods",
    "run_methods": "methods",
    "fold_protocol": "protocol",
    "split_train_val_test": "protocol",
    "subsample": "protocol",
    "pooled_errors": "tables",
    "results_frame": "tables",
    "summary_table": "tables",
    "run_table_4_1": "experiments",
    "run_table_4_2": "experiments",
    "run_table_4_4": "experiments",
    "table_4_2_data": "experiments",
    "stored_table_4_2": "experiments",
    "METHODS": "thesis",
    "HOG_METHODS": "thesis",
    "CNN_METHODS": "thesis",
    "ANGLES": "thesis",
    "IR_FT_VARIANTS": "variants",
    "TRACKED_READOUTS": "variants",
    "run_ir_ft_variants": "variants",
    "variants_table": "variants",
    "variants_history": "variants",
}

__getattr__ = lazy_getattr(__name__, _EXPORTS)
