"""Shared fixtures of the chapter-6 tests: a hand-made store of runs (no training)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from hri_workbench.analysis.runs import BASELINE_VARIANT

_BASE_PRE = {"biwi": "224", "fld": "eps-5", "parse": "120x80"}


class HandMadeStore:
    """What the tables read of a study store: ``results()`` and ``arrays(key)``."""

    def __init__(self):
        self.rows: list[dict] = []
        self._arrays: dict[str, dict] = {}

    def add(self, config: dict, seed: int, test_ae, metric_test: float = 1.0, **extra) -> str:
        """One finished run of ``config`` whose per-sample test errors are ``test_ae``."""
        key = f"run{len(self.rows)}"
        test_ae = np.asarray(test_ae, float)
        self.rows.append(
            {
                "key": key,
                "run": "analysis.deep_regression",
                "seed": seed,
                "profile": "ci",
                **config,
                "mae_test": float(test_ae.mean()),
                "metric_test": metric_test,
                **extra,
            }
        )
        n = test_ae.size
        se = test_ae**2
        self._arrays[key] = {
            "test_ae": test_ae,
            "test_ae_common": 2 * test_ae,
            "train_se": se / 2,
            "val_se": se,
            "test_se": se,
            "train_se_common": 4 * se / 2,
            "val_se_common": 4 * se,
            "test_se_common": 4 * se,
            "test_metric": np.ones((n, 3)),
            "train_loss": np.linspace(2, 1, 5),
            "val_loss": np.linspace(2.5, 1.5, 5),
        }
        return key

    def results(self, grid=None, run=None, where=None) -> pd.DataFrame:
        return pd.DataFrame(self.rows)

    def arrays(self, key: str) -> dict:
        return self._arrays[key]


def full_config(network: str, problem: str, **changes) -> dict:
    """A configuration with every factor written out, as the grids write them."""
    return {
        "problem": problem,
        "network": network,
        **BASELINE_VARIANT[network],
        "mirror": True,
        "preprocessing": _BASE_PRE[problem],
        "profile": "ci",
        **changes,
    }


@pytest.fixture
def hand_made_store():
    """A function ``() -> HandMadeStore`` (a fresh, empty store)."""
    return HandMadeStore
