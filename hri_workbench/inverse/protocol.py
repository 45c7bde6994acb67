"""How chapter 4 splits its heads (§4.5): by person, at random or by the thesis's fold protocol.

* :func:`split_train_val_test` — one random identity split, 60 / 20 / 20 % of the people, "no
  person appears both in training and test sets": a run of the ``ci`` and ``class`` profiles.
* :func:`fold_protocol` — the ``full`` profile's: the thesis ran HOG-SVR on 8 identity-disjoint
  folds, ordered the folds by their MSE, and kept "the best performing fold for the HOG-based
  methods and the median performing fold for the VGG-based methods", with 20 % of each
  training set as validation. The folds are :func:`hri_workbench.data.faces.identity_folds`.
* :func:`subsample` — Table 4.4's random fraction of a training set.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from tqdm.auto import tqdm

from ..data.faces import fold_indices, identity_folds, identity_split
from ..validation import check_real
from .baselines import make_hog_svr

__all__ = ["fold_protocol", "split_train_val_test", "subsample"]


def split_train_val_test(data, seed: int = 0):
    """Identity-disjoint train / validation / test parts of 60 / 20 / 20 % of the people."""
    return identity_split(data, (0.6, 0.2, 0.2), seed=seed)


def _fold_parts(data, test_people: np.ndarray, seed: int):
    """(train, validation, test) of one fold (:func:`~hri_workbench.data.faces.fold_indices`)."""
    return tuple(data[idx] for idx in fold_indices(data.identity, test_people, seed))


def _hog_svr_mse(train, val, test) -> float:
    """The test MSE of HOG-SVR trained on train + validation: the thesis's fold score."""
    images = np.concatenate([train.images, val.images])
    pose = np.concatenate([train.pose, val.pose])
    pred = make_hog_svr().fit(images, pose).predict(test.images)
    return float(np.mean((pred - test.pose) ** 2))


def fold_protocol(
    data,
    n_folds: int = 8,
    seed: int = 0,
    *,
    score: Callable | None = None,
    progress: bool = True,
) -> dict:
    """§4.5's fair partition: HOG-SVR on every fold, folds ordered by their test MSE.

    Parameters
    ----------
    data : HeadPoseData
    n_folds : int
        Identity-disjoint folds (the thesis: 8, of 21 training and 3 test videos).
    seed : int
        Deals the people into folds; fold i's validation people are drawn with ``seed + i``.
    score : callable, optional
        ``score(train, val, test) -> float``, the test MSE of one fold; default HOG-SVR
        (:func:`~.baselines.make_hog_svr`) trained on train + validation.
    progress : bool

    Returns
    -------
    dict
        ``folds`` (list of (train, val, test)), ``mse`` (per fold), ``order`` (folds from the
        lowest MSE), ``hog`` (index of the best fold, for the HOG methods) and ``cnn`` (the
        median fold, for the VGG methods; the lower median with an even number of folds).
    """
    if score is None:
        score = _hog_svr_mse
    groups = identity_folds(data, n_folds, seed)
    folds = [_fold_parts(data, g, seed + i) for i, g in enumerate(groups)]
    mse = [
        float(score(*f)) for f in tqdm(folds, desc="fold protocol (HOG-SVR)", disable=not progress)
    ]
    order = [int(i) for i in np.argsort(mse, kind="stable")]
    return {
        "folds": folds,
        "mse": mse,
        "order": order,
        "hog": order[0],
        "cnn": order[(len(order) - 1) // 2],
    }


def subsample(data, fraction: float, seed: int = 0):
    """A random ``fraction`` of the images of ``data`` (Table 4.4's down-sampling).

    ``fraction`` is in (0, 1]; 1 returns ``data`` itself.
    """
    fraction = check_real(fraction, "fraction", low=0, high=1, low_open=True)
    n = max(1, round(fraction * len(data)))
    if n == len(data):
        return data
    idx = np.sort(np.random.default_rng(seed).choice(len(data), n, replace=False))
    return data[idx]
