r"""Energy of a labelling and its maximisation — thesis §2.3 (eq. 2.1-2.3) and eq. 2.7.

The energy of activity labels :math:`\mathbf A = (a_1, \dots, a_I)` of the persons of a frame is
(eq. 2.3)

.. math::
    E(\mathbf X, \mathbf Y, \mathbf A) = \sum_i \mathbf w^{1\top}_{a_i} \phi_1(\mathbf x_i)
      + \sum_{i \neq j} \mathbf w^{2\top}_{a_i, a_j} \phi_2(\mathbf y_{ij})
        \mathbb 1(a_i = a_j)
      + \mathbf w^{3\top} \phi_3(\mathbf A),

linear in :math:`\mathbf w = (\mathbf w^1_{l_1}, \dots, \mathbf w^1_{l_M},
\mathbf w^2_{l_1}, \dots, \mathbf w^2_{l_M}, \mathbf w^3)`:
:math:`E = \mathbf w^\top \phi(\mathbf X, \mathbf Y, \mathbf A)` with the joint feature
of eq. 2.7 (:func:`joint_feature`). Because of the indicator the pairwise weights only depend on
the common label, :math:`\mathbf w^2_{a_i, a_i} = \mathbf w^2_{a_i}` (eq. 2.7). :math:`\phi_3`
is the one-hot of the number of distinct activities.

Inference (eq. 2.1, :math:`\mathbf A^* = \arg\max E`) works on the *potentials* of a frame
(:func:`potentials`): unary scores (I, M), pairwise scores (I, I, M) of pairs sharing a label and
the regulariser's scores (I_max,). :func:`infer_exact` enumerates the :math:`M^I` labellings
(vectorised), :func:`infer_icm` runs iterated conditional modes from several starts, and
:func:`infer` picks one. All three accept ``truth`` for *loss-augmented* inference, the maximum of
:math:`E(\mathbf A) + \Delta(\tilde{\mathbf A}, \mathbf A)` with the unnormalised Hamming loss
of §2.5 that structured-SVM training needs (eq. 2.8). Written by hand: no library does this
energy's inference.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

__all__ = [
    "MAX_ENUMERATION",
    "energy",
    "hamming_loss",
    "infer",
    "infer_exact",
    "infer_icm",
    "joint_feature",
    "joint_feature_size",
    "n_distinct",
    "phi3",
    "potentials",
    "score_labellings",
]

MAX_ENUMERATION = 50_000  # largest M^I that infer() enumerates


def n_distinct(A) -> int:
    r""":math:`\nu(\mathbf A)`, the number of different activities in a labelling."""
    return int(np.unique(np.asarray(A)).size)


def phi3(A, i_max: int) -> np.ndarray:
    r"""Regulariser feature of thesis §2.3, the one-hot number of distinct activities.

    :math:`\phi_3(\mathbf A) = (\mathbb 1(\nu(\mathbf A) = i))_{1 \le i \le I_{max}}`. For
    :math:`\mathbf A = \{l_1, l_3, l_3, l_5\}`, :math:`\nu = 3` and
    :math:`\phi_3 = (0, 0, 1, 0, \dots, 0)`.
    """
    nu = n_distinct(A)
    if not 1 <= nu <= i_max:
        raise ValueError(f"A has {nu} distinct activities; phi3 needs 1 <= nu <= i_max={i_max}")
    out = np.zeros(i_max)
    out[nu - 1] = 1.0
    return out


def hamming_loss(truth, A) -> int:
    r"""The Hamming loss of thesis §2.5, deliberately not normalised.

    :math:`\Delta(\tilde{\mathbf A}, \mathbf A) = \sum_i \mathbb 1(\tilde a_i \neq a_i)`.
    """
    return int(np.sum(np.asarray(truth) != np.asarray(A)))


def _check_frame(phi1, phi2, mask):
    phi1 = np.asarray(phi1, dtype=float)
    if phi1.ndim != 2:
        raise ValueError(f"phi1 must have shape (I, D1); got {phi1.shape}")
    n = phi1.shape[0]
    if phi2 is not None:
        phi2 = np.asarray(phi2, dtype=float)
        if phi2.ndim != 3 or phi2.shape[:2] != (n, n):
            raise ValueError(f"phi2 must have shape (I, I, D2) with I={n}; got {phi2.shape}")
    if mask is not None:
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != (n, n):
            raise ValueError(f"mask must have shape (I, I) with I={n}; got {mask.shape}")
    return phi1, phi2, mask


def joint_feature_size(d1: int, d2: int | None, n_labels: int, i_max: int, regulariser=True):
    """Length of :func:`joint_feature`: ``M*D1 + M*D2 + I_max`` (the blocks that are used)."""
    return n_labels * d1 + (n_labels * d2 if d2 else 0) + (i_max if regulariser else 0)


def joint_feature(phi1, phi2, A, n_labels, i_max, mask=None, regulariser=True) -> np.ndarray:
    r"""Joint feature :math:`\phi(\mathbf X, \mathbf Y, \mathbf A)` of eq. 2.7.

    Parameters
    ----------
    phi1 : array_like, shape (I, D1)
        Single-person mapping :math:`\phi_1(\mathbf x_i)`.
    phi2 : array_like, shape (I, I, D2), or None
        Two-person mapping :math:`\phi_2(\mathbf y_{ij})` (diagonal ignored); None drops the
        pairwise block (the *single person* variant of §2.7.1).
    A : array_like of int, shape (I,)
        Labels in ``0 .. n_labels - 1``.
    n_labels : int
        M.
    i_max : int
        Length of :math:`\phi_3`.
    mask : array_like of bool, shape (I, I), optional
        Pairs summed in the pairwise term (the *4 meter threshold* variant keeps the pairs closer
        than 4 m, §2.7.1); default all pairs ``i != j``.
    regulariser : bool, default True
        Whether the :math:`\phi_3` block is present (False: *without regularization*, §2.7.1).

    Returns
    -------
    ndarray
        ``[sum_i phi1_i 1(a_i = l_m)]_m``, ``[sum_{i != j} phi2_ij 1(a_i = a_j = l_m)]_m``,
        :math:`\phi_3(\mathbf A)`, concatenated.
    """
    phi1, phi2, mask = _check_frame(phi1, phi2, mask)
    A = np.asarray(A)
    n = phi1.shape[0]
    if A.shape != (n,):
        raise ValueError(f"A must have shape ({n},); got {A.shape}")
    if np.any((A < 0) | (A >= n_labels)):
        raise ValueError(f"labels must be in 0..{n_labels - 1}; got {A}")
    onehot = np.eye(n_labels)[A]  # (I, M)
    parts = [(onehot.T @ phi1).ravel()]
    if phi2 is not None:
        same = (A[:, None] == A[None, :]) & ~np.eye(n, dtype=bool)
        if mask is not None:
            same &= mask
        # sum over ordered pairs (i, j) with a_i = a_j = l_m of phi2_ij
        pair_sum = np.einsum("ij,im,ijd->md", same.astype(float), onehot, phi2)
        parts.append(pair_sum.ravel())
    if regulariser:
        parts.append(phi3(A, i_max))
    return np.concatenate(parts)


def energy(w, phi1, phi2, A, n_labels, i_max, mask=None, regulariser=True) -> float:
    r""":math:`E = \mathbf w^\top \phi(\mathbf X, \mathbf Y, \mathbf A)`, eq. 2.7."""
    return float(np.dot(w, joint_feature(phi1, phi2, A, n_labels, i_max, mask, regulariser)))


def potentials(w, phi1, phi2, n_labels, i_max, mask=None, regulariser=True):
    r"""Split :math:`\mathbf w` into the potentials of one frame.

    Returns
    -------
    unary : ndarray, shape (I, M)
        :math:`\mathbf w^{1\top}_{l_m} \phi_1(\mathbf x_i)`.
    pairwise : ndarray, shape (I, I, M), or None
        Symmetrised score of pair ``{i, j}`` when both take ``l_m``:
        :math:`\mathbf w^{2\top}_{l_m} (\phi_2(\mathbf y_{ij}) + \phi_2(\mathbf y_{ji}))`
        for the unmasked pairs, zero on the diagonal and for masked pairs.
    reg : ndarray, shape (i_max,), or None
        :math:`\mathbf w^3`, the score of each number of distinct activities.
    """
    phi1, phi2, mask = _check_frame(phi1, phi2, mask)
    n, d1 = phi1.shape
    d2 = phi2.shape[2] if phi2 is not None else None
    w = np.asarray(w, dtype=float)
    size = joint_feature_size(d1, d2, n_labels, i_max, regulariser)
    if w.shape != (size,):
        raise ValueError(f"w has shape {w.shape}; this model's joint feature has length {size}")
    w1 = w[: n_labels * d1].reshape(n_labels, d1)
    unary = phi1 @ w1.T
    offset = n_labels * d1
    pairwise = None
    if phi2 is not None:
        w2 = w[offset : offset + n_labels * d2].reshape(n_labels, d2)
        offset += n_labels * d2
        keep = ~np.eye(n, dtype=bool) if mask is None else (mask & ~np.eye(n, dtype=bool))
        directed = (phi2 @ w2.T) * keep[:, :, None]
        pairwise = directed + directed.transpose(1, 0, 2)
    reg = w[offset : offset + i_max] if regulariser else None
    return unary, pairwise, reg


def _augment(unary, truth):
    if truth is None:
        return unary
    truth = np.asarray(truth)
    if truth.shape != (unary.shape[0],):
        raise ValueError(f"truth must have shape ({unary.shape[0]},); got {truth.shape}")
    # loss augmentation: + 1 for every label that differs from the truth (Hamming, §2.5)
    return unary + (np.arange(unary.shape[1])[None, :] != truth[:, None])


def score_labellings(labellings, unary, pairwise=None, reg=None, truth=None) -> np.ndarray:
    """Energy (plus Hamming loss when ``truth`` is given) of labellings (N, I) -> (N,)."""
    L = np.atleast_2d(np.asarray(labellings))
    unary = _augment(np.asarray(unary, dtype=float), truth)
    n = unary.shape[0]
    score = unary[np.arange(n)[None, :], L].sum(axis=1)
    if pairwise is not None and n > 1:
        ii, jj = np.triu_indices(n, k=1)
        same = L[:, ii] == L[:, jj]
        score += np.where(same, pairwise[ii[None, :], jj[None, :], L[:, ii]], 0.0).sum(axis=1)
    if reg is not None:
        nu = _count_distinct(L)
        if nu.max() > len(reg):
            raise ValueError(f"a labelling has {nu.max()} distinct activities > i_max={len(reg)}")
        score += np.asarray(reg)[nu - 1]
    return score


def _count_distinct(L):
    S = np.sort(L, axis=1)
    return 1 + np.count_nonzero(np.diff(S, axis=1), axis=1)


@lru_cache(maxsize=32)
def _all_labellings(n_labels: int, n_persons: int):
    grid = np.indices((n_labels,) * n_persons).reshape(n_persons, -1).T
    L = np.ascontiguousarray(grid, dtype=np.int16 if n_labels > 127 else np.int8)
    L.setflags(write=False)
    return L


def infer_exact(unary, pairwise=None, reg=None, truth=None, candidates=None):
    r"""Exact :math:`\arg\max_{\mathbf A}` (eq. 2.1) by enumerating all :math:`M^I` labellings.

    Parameters
    ----------
    unary, pairwise, reg
        Potentials from :func:`potentials`.
    truth : array_like of int, shape (I,), optional
        For loss-augmented inference: maximise :math:`E + \Delta(\text{truth}, \mathbf A)`.
    candidates : array_like of int, shape (N, I), optional
        Restrict the maximisation to these labellings (e.g. the M uniform labellings for the
        prior "everyone performs the same activity" of §2.7.1).

    Returns
    -------
    A : ndarray of int, shape (I,)
    score : float
        Its energy (loss-augmented when ``truth`` is given).
    """
    unary = np.asarray(unary, dtype=float)
    n, m = unary.shape
    if candidates is None:
        L = _all_labellings(m, n)
    else:
        L = np.asarray(candidates)
        if L.ndim != 2 or L.shape[1] != n:
            raise ValueError(f"candidates must have shape (N, {n}); got {L.shape}")
    scores = score_labellings(L, unary, pairwise, reg, truth)
    best = int(np.argmax(scores))
    return L[best].astype(int), float(scores[best])


def _icm_sweep(L, unary, pairwise, reg):
    """One pass of single-person moves over all persons, for all states ``L`` (R, I) in place."""
    R, n = L.shape
    m = unary.shape[1]
    labels = np.arange(m)
    changed = False
    for i in range(n):
        others = np.delete(L, i, axis=1)  # (R, I-1)
        scores = np.broadcast_to(unary[i], (R, m)).copy()
        if pairwise is not None and n > 1:
            pw = np.delete(pairwise[i], i, axis=0)  # (I-1, M)
            same = (others[:, :, None] == labels[None, None, :]).astype(float)
            scores += np.einsum("rjm,jm->rm", same, pw)
        if reg is not None:
            present = np.zeros((R, m), dtype=bool)
            if n > 1:
                present[np.arange(R)[:, None], others] = True
            nu = present.sum(axis=1, keepdims=True) + ~present
            scores += np.asarray(reg)[nu - 1]
        new = scores.argmax(axis=1)
        # keep the current label on ties so that ICM terminates
        current = scores[np.arange(R), L[:, i]]
        new = np.where(scores[np.arange(R), new] > current + 1e-12, new, L[:, i])
        if np.any(new != L[:, i]):
            changed = True
            L[:, i] = new
    return changed


def _block_moves(L, unary, pairwise, reg, pairs=True):
    """Best larger move of each state ``L`` (R, I), in place; returns whether any improved.

    The moves: give all the persons of one label another label (a merge when it is in use),
    swap two groups' labels, or (``pairs``) relabel two persons at once.
    """
    R, n = L.shape
    m = unary.shape[1]
    cands = []
    for a in range(m):
        in_a = L == a
        for b in range(m):
            if b != a:
                cands.append(np.where(in_a, b, L))
                cands.append(np.where(in_a, b, np.where(L == b, a, L)))
    if pairs and n > 1:
        ii, jj = np.triu_indices(n, k=1)
        la, lb = np.divmod(np.arange(m * m), m)
        for i, j in zip(ii, jj, strict=True):
            pair = np.repeat(L[:, None, :], m * m, axis=1)  # (R, M*M, I)
            pair[:, :, i] = la
            pair[:, :, j] = lb
            cands.extend(np.moveaxis(pair, 1, 0))
    cands = np.stack(cands, axis=1)  # (R, C, I)
    scores = score_labellings(cands.reshape(-1, n), unary, pairwise, reg).reshape(R, -1)
    current = score_labellings(L, unary, pairwise, reg)
    best = scores.argmax(axis=1)
    better = scores[np.arange(R), best] > current + 1e-12
    L[better] = cands[np.flatnonzero(better), best[better]]
    return bool(better.any())


def infer_icm(
    unary, pairwise=None, reg=None, truth=None, restarts=8, seed=0, max_sweeps=100, refine=3
):
    r"""Approximate :math:`\arg\max_{\mathbf A}` by iterated conditional modes (ICM).

    Each person in turn takes the label that maximises the energy given the others' labels,
    until a whole sweep changes nothing; then the best *block move* is tried — give all the
    persons of one label another label (merging two groups), swap two groups' labels, or relabel
    two persons at once — since a group held together by its pairwise terms cannot change its
    activity one person at a time; sweeps resume after any improving block move. ICM runs from
    ``M + 1 + restarts`` starts in parallel — the unary argmax, the M uniform labellings (one
    group doing one activity) and ``restarts`` random labellings — with the group moves only
    (the two-person moves cost :math:`O(I^4 M^2)`); the ``refine`` best distinct local maxima are
    then refined with all the moves.

    Parameters
    ----------
    unary, pairwise, reg, truth
        As in :func:`infer_exact`.
    restarts : int, default 8
        Random starts.
    seed : int or numpy Generator
    max_sweeps : int, default 100
        Most single-person sweeps per stage.
    refine : int, default 3
        Local maxima refined with the two-person moves.

    Returns
    -------
    A : ndarray of int, shape (I,)
    score : float
    """
    unary = _augment(np.asarray(unary, dtype=float), truth)
    n, m = unary.shape
    if reg is not None and len(reg) < min(n, m):
        raise ValueError(f"reg has {len(reg)} entries; labellings may have {min(n, m)} activities")
    rng = np.random.default_rng(seed)
    starts = [unary.argmax(axis=1)[None, :], np.repeat(np.arange(m)[:, None], n, axis=1)]
    if restarts:
        starts.append(rng.integers(0, m, size=(restarts, n)))
    L = np.concatenate(starts, axis=0)
    for pairs in (False, True):
        for _ in range(max_sweeps):
            if _icm_sweep(L, unary, pairwise, reg):
                continue
            if not _block_moves(L, unary, pairwise, reg, pairs=pairs):
                break
        # refine the best few distinct local maxima with all the moves
        L = np.unique(L, axis=0)
        final = score_labellings(L, unary, pairwise, reg)
        L = L[np.argsort(-final, kind="stable")[:refine]].copy()
    final = score_labellings(L, unary, pairwise, reg)
    best = int(np.argmax(final))
    return L[best].astype(int), float(final[best])


def infer(
    unary,
    pairwise=None,
    reg=None,
    truth=None,
    max_enumeration=MAX_ENUMERATION,
    restarts=8,
    seed=0,
    single_activity=False,
):
    r""":math:`\mathbf A^*` of eq. 2.1: exact when :math:`M^I` <= ``max_enumeration``, else ICM.

    ``single_activity=True`` restricts the labellings to the M uniform ones, the prior "all the
    persons perform the same activity" that §2.7.1 uses for dataset B. Returns ``(A, score)``.
    """
    unary = np.asarray(unary, dtype=float)
    n, m = unary.shape
    if single_activity:
        return infer_exact(
            unary, pairwise, reg, truth, candidates=np.repeat(np.arange(m)[:, None], n, axis=1)
        )
    if float(m) ** n <= max_enumeration:
        return infer_exact(unary, pairwise, reg, truth)
    return infer_icm(unary, pairwise, reg, truth, restarts=restarts, seed=seed)
