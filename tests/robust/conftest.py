"""Fixtures of the chapter-5 tests: result frames of Fig. 5.8 and Table 5.4 with known values."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest


@pytest.fixture
def figure_5_8_frame() -> pd.DataFrame:
    """Rows of ``run_figure_5_8`` for g-UGO then l-UGO at 0 % and 30 %; at 30 % DeepGUM fails
    less than L2 under g-UGO only and finds more outliers than Biweight under both."""
    values = {  # (type, rate, method): failure rate, recall, seconds
        ("g-UGO", 0.0, "L2"): (10.0, np.nan, 1.0),
        ("g-UGO", 0.0, "Biweight"): (11.0, np.nan, 1.0),
        ("g-UGO", 0.0, "DeepGUM"): (10.5, np.nan, 3.0),
        ("g-UGO", 0.3, "L2"): (40.0, np.nan, 1.0),
        ("g-UGO", 0.3, "Biweight"): (30.0, 20.0, 1.0),
        ("g-UGO", 0.3, "DeepGUM"): (20.0, 90.0, 3.0),
        ("l-UGO", 0.0, "L2"): (10.0, np.nan, 1.0),
        ("l-UGO", 0.0, "Biweight"): (11.0, np.nan, 1.0),
        ("l-UGO", 0.0, "DeepGUM"): (10.5, np.nan, 3.0),
        ("l-UGO", 0.3, "L2"): (50.0, np.nan, 1.0),
        ("l-UGO", 0.3, "Biweight"): (45.0, 10.0, 1.0),
        ("l-UGO", 0.3, "DeepGUM"): (50.0, 60.0, 3.0),
    }
    return pd.DataFrame(
        [
            {
                "type": kind,
                "rate": rate,
                "method": method,
                "failure_rate": failure,
                "precision": recall,
                "recall": recall,
                "seconds": seconds,
            }
            for (kind, rate, method), (failure, recall, seconds) in values.items()
        ]
    )


@pytest.fixture
def table_5_4_frame() -> pd.DataFrame:
    """Rows of ``run_table_5_4`` for two folds: mean MAE DeepGUM 7, L2 8, Biweight 9."""
    mae = {"L2": (7.0, 9.0), "Biweight": (8.0, 10.0), "DeepGUM": (6.0, 8.0)}
    return pd.DataFrame(
        [
            {"fold": fold, "method": m, "MAE": v[fold], "RMSE": 2 * v[fold]}
            for fold in (0, 1)
            for m, v in mae.items()
        ]
    )
