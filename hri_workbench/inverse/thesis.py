"""The thesis's numbers for chapter 4 (§4.5) and the claims that notebook 04 checks against a run.

Tables 4.1, 4.2 and 4.4 as printed (MAE in degrees), the names of Table 4.1's seven regressors,
and :func:`claims`, the chapter's findings as :class:`~hri_workbench.reports.Claim` objects
built from a run's mean MAE. Notebook 01 shows the two rows of Table 4.1 it reproduces
(:data:`VANILLA_ROWS`).
"""

from __future__ import annotations

import pandas as pd

from ..reports import Claim

__all__ = [
    "ANGLES",
    "CNN_METHODS",
    "HOG_METHODS",
    "METHODS",
    "THESIS_TABLE_4_1",
    "THESIS_TABLE_4_2",
    "THESIS_TABLE_4_4",
    "VANILLA_ROWS",
    "claims",
]

ANGLES = ("pitch", "yaw", "roll")

#: Table 4.1's rows, in its order. "VGG" is the VGG-16 topology of the regression core.
METHODS = (
    "(0°, 0°, 0°)",
    "HOG-SVR",
    "HOG-IR",
    "VGG-SVR",
    "VGG-IR",
    "VGG-FCL-FT",
    "VGG-IR-FT",
)
HOG_METHODS = ("HOG-SVR", "HOG-IR")
CNN_METHODS = ("VGG-SVR", "VGG-IR", "VGG-FCL-FT", "VGG-IR-FT")

#: The rows of Table 4.1 that notebook 01 reproduces: the mean pose and vanilla deep regression.
VANILLA_ROWS = ("(0°, 0°, 0°)", "VGG-FCL-FT")

#: Table 4.1 of the thesis (Biwi, MAE in degrees): pitch, yaw, roll, mean.
THESIS_TABLE_4_1 = pd.DataFrame(
    [
        [23.92, 28.50, 8.48, 20.30],
        [8.50, 6.45, 5.04, 6.66],
        [6.39, 5.69, 4.77, 5.62],
        [10.60, 19.34, 7.79, 12.57],
        [15.26, 26.79, 10.76, 17.60],
        [5.65, 4.44, 2.93, 4.34],
        [4.68, 3.12, 3.07, 3.62],
    ],
    index=pd.Index(METHODS, name="method"),
    columns=[*ANGLES, "mean"],
)

#: Table 4.2 of the thesis: VGG-IR-FT's pitch/yaw/roll MAE per data set and K.
THESIS_TABLE_4_2 = pd.DataFrame(
    [
        ["biwi", 1, 5.12, 3.45, 3.39],
        ["biwi", 2, 4.68, 3.12, 3.07],
        ["biwi", 5, 5.55, 3.74, 4.01],
        ["biwi", 10, 5.93, 3.45, 3.99],
        ["s2g", 1, 2.87, 3.54, 1.65],
        ["s2g", 2, 2.53, 3.36, 1.97],
        ["s2g", 5, 2.63, 3.33, 1.94],
        ["s2g", 10, 2.89, 3.35, 2.06],
        ["ssv", 1, 3.12, 3.75, 2.01],
        ["ssv", 2, 2.86, 3.83, 2.04],
        ["ssv", 5, 2.77, 4.12, 1.95],
        ["ssv", 10, 2.74, 3.91, 2.18],
    ],
    columns=["dataset", "K", *ANGLES],
).set_index(["dataset", "K"])
THESIS_TABLE_4_2["mean"] = THESIS_TABLE_4_2[list(ANGLES)].mean(axis=1).round(2)

#: Table 4.4 of the thesis: VGG-IR-FT on a fraction of the Biwi training set.
THESIS_TABLE_4_4 = pd.DataFrame(
    [
        [0.2, 9.36, 7.00, 6.19, 7.55],
        [0.4, 6.2, 5.00, 5.14, 5.45],
        [0.6, 6.33, 4.33, 4.18, 4.95],
        [0.8, 5.49, 3.77, 4.12, 4.46],
        [1.0, 4.68, 3.12, 3.07, 3.62],
    ],
    columns=["fraction", *ANGLES, "mean"],
).set_index("fraction")

#: Table 4.1's findings: (claim, the method said better, the method said worse).
TABLE_4_1_FINDINGS = (
    ("VGG-IR-FT beats VGG-FCL-FT", "VGG-IR-FT", "VGG-FCL-FT"),
    ("HOG-IR beats HOG-SVR", "HOG-IR", "HOG-SVR"),
    ("HOG-SVR beats VGG-SVR (pose-invariant pretrained features)", "HOG-SVR", "VGG-SVR"),
    ("VGG-FCL-FT beats HOG-IR (fine-tuning pays)", "VGG-FCL-FT", "HOG-IR"),
    ("every method beats the mean pose: VGG-IR", "VGG-IR", "(0°, 0°, 0°)"),
)


def claims(mean_4_1: pd.Series, mean_4_4: pd.Series) -> list[Claim]:
    """Chapter 4's findings checked on a run: Table 4.1's comparisons and Table 4.4's trend.

    Parameters
    ----------
    mean_4_1 : pandas.Series
        This run's mean MAE (over the angles and runs) per method of Table 4.1.
    mean_4_4 : pandas.Series
        This run's mean MAE per training-set fraction of Table 4.4.

    Returns
    -------
    list of Claim
        "A beats B" for each of :data:`TABLE_4_1_FINDINGS` (the lower MAE wins), and "more
        training data helps": the largest fraction beats the smallest.
    """
    thesis = THESIS_TABLE_4_1["mean"]
    out = [
        Claim.versus(claim, (mean_4_1[a], mean_4_1[b]), (thesis[a], thesis[b]))
        for claim, a, b in TABLE_4_1_FINDINGS
    ]
    by_fraction = mean_4_4.sort_index()
    fractions = THESIS_TABLE_4_4["mean"]
    out.append(
        Claim.versus(
            "more training data helps (Table 4.4: 20 % vs 100 %)",
            (by_fraction.iloc[-1], by_fraction.iloc[0]),
            (fractions[1.0], fractions[0.2]),
        )
    )
    return out
