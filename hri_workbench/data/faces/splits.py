"""Identity-disjoint splits and folds of rendered heads: no person in two parts (thesis §4.5).

§4.5 insists that "no person appears both in training and test sets". Every split of a
:class:`~hri_workbench.data.faces.HeadPoseData` here deals out *people*, shuffled once by
``numpy.random.default_rng(seed)``, and takes their images:

* :func:`identity_split` — parts of given shares of the people (train / validation / test);
* :func:`identity_folds` — the people dealt into k test groups, for k-fold cross-validation
  by person (chapter 4's fold protocol, chapter 5's Table 5.4);
* :func:`fold_indices` — one fold's rows: its test people's, and the others' split by person
  into training and validation (§4.5: "we used 20% of the training set as validation set").
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...validation import check_int, check_real

if TYPE_CHECKING:  # pragma: no cover
    from .dataset import HeadPoseData

__all__ = ["fold_indices", "identity_folds", "identity_split"]


def _shuffled_people(identity, seed: int) -> np.ndarray:
    """The distinct identities, in the order ``seed`` deals them."""
    return np.random.default_rng(seed).permutation(np.unique(identity))


def identity_split(
    data: HeadPoseData, fractions=(0.6, 0.2, 0.2), seed: int = 0
) -> tuple[HeadPoseData, ...]:
    """Split by identity, so that no person appears in two parts (as the thesis insists, §4.5).

    Parameters
    ----------
    data : HeadPoseData
    fractions : sequence of float
        Share of the *identities* in each part (e.g. train, validation, test); they must sum to 1.
    seed : int
        Which identities go where.

    Returns
    -------
    tuple of HeadPoseData
        One part per fraction, each with at least one person.
    """
    fractions = np.asarray(fractions, dtype=float)
    if fractions.ndim != 1 or (fractions <= 0).any() or not np.isclose(fractions.sum(), 1.0):
        raise ValueError(f"fractions must be positive and sum to 1, got {fractions.tolist()}")
    n_people = len(np.unique(data.identity))
    if n_people < len(fractions):
        raise ValueError(f"{n_people} identities cannot fill {len(fractions)} disjoint parts")
    people = _shuffled_people(data.identity, seed)
    counts = np.maximum(1, np.round(fractions * len(people)).astype(int))
    counts[-1] = len(people) - counts[:-1].sum()
    if counts[-1] < 1:
        raise ValueError(
            f"{len(people)} identities are too few for the fractions {fractions.tolist()}"
        )
    bounds = np.cumsum(counts)[:-1]
    return tuple(
        data[np.flatnonzero(np.isin(data.identity, group))] for group in np.split(people, bounds)
    )


def identity_folds(data: HeadPoseData, n_folds: int, seed: int = 0) -> list[np.ndarray]:
    """The people of ``data`` dealt into ``n_folds`` disjoint test groups (sorted identities).

    Every person is in exactly one group; the groups' sizes differ by one at most (the first
    groups take the extra people).

    Raises
    ------
    ValueError
        When ``n_folds`` is not an integer >= 2, or with fewer people than folds.
    """
    n_folds = check_int(n_folds, "n_folds", low=2)
    n_people = len(np.unique(data.identity))
    if n_people < n_folds:
        raise ValueError(f"{n_people} identities cannot fill {n_folds} folds")
    people = _shuffled_people(data.identity, seed)
    return [np.sort(g) for g in np.array_split(people, n_folds)]


def fold_indices(
    identity, test_people, seed: int, val_fraction: float = 0.2
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Row indices (train, validation, test) of one fold, disjoint in people.

    The test rows are those of ``test_people``; the other people are shuffled with ``seed`` and
    ``round(val_fraction · n)`` of them (at least one) validate, the rest train.

    Parameters
    ----------
    identity : array-like of int, shape (N,)
        The person of each row (``HeadPoseData.identity``).
    test_people : array-like of int
        One group of :func:`identity_folds`.
    seed : int
        Which of the other people validate.
    val_fraction : float in (0, 1), default 0.2
        §4.5's 20 %.
    """
    val_fraction = check_real(
        val_fraction, "val_fraction", low=0, high=1, low_open=True, high_open=True
    )
    identity = np.asarray(identity)
    is_test = np.isin(identity, test_people)
    people = _shuffled_people(identity[~is_test], seed)
    val_people = people[: max(1, round(val_fraction * len(people)))]
    is_val = ~is_test & np.isin(identity, val_people)
    return np.flatnonzero(~is_test & ~is_val), np.flatnonzero(is_val), np.flatnonzero(is_test)
