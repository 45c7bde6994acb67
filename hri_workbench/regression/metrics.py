"""Evaluation metrics of chapters 4–6 (numpy in, numpy or pandas out).

- :func:`mae_per_angle` — mean absolute error per head-pose angle and their mean (Table 4.1,
  Table 6.13);
- :func:`landmark_errors`, :func:`landmark_failure_rate`,
  :func:`landmark_failure_rate_per_landmark` — facial/fashion landmarks: a landmark fails when
  its error exceeds 5% of the face bounding-box width (§5.4.4, Table 6.11);
- :func:`strict_pcp`, :func:`strict_pcp_per_limb`, :data:`PARSE_LIMBS` — strict Percentage of
  Correct Parts of human pose (Ferrari et al. 2008), used on Parse (§6.2.2, Table 6.12);
  :func:`strict_pcp_by_part`, :data:`PCP_PARTS` — the same in percent per Table 6.12 part;
- :func:`outlier_precision_recall` — outlier detection quality (§5.4.4, Fig. 5.8).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd
from sklearn.metrics import precision_score, recall_score

__all__ = [
    "PARSE_LIMBS",
    "PCP_PARTS",
    "landmark_errors",
    "landmark_failure_rate",
    "landmark_failure_rate_per_landmark",
    "mae_per_angle",
    "outlier_precision_recall",
    "strict_pcp",
    "strict_pcp_by_part",
    "strict_pcp_per_limb",
]

#: The 10 limbs of the 14-joint LSP/Parse skeleton, in the standard joint order
#: 0 right ankle, 1 right knee, 2 right hip, 3 left hip, 4 left knee, 5 left ankle, 6 right wrist,
#: 7 right elbow, 8 right shoulder, 9 left shoulder, 10 left elbow, 11 left wrist, 12 neck,
#: 13 head top. A limb is a pair of endpoints; an endpoint is a joint index, or a tuple of joint
#: indices standing for their midpoint. The torso runs from the hips' midpoint ``(2, 3)`` to the
#: neck ``12`` (the stick-man torso of Ferrari et al. 2008); the head from the neck to the head top.
PARSE_LIMBS: dict[str, tuple[int | tuple[int, ...], int | tuple[int, ...]]] = {
    "right lower leg": (0, 1),
    "right upper leg": (1, 2),
    "left upper leg": (3, 4),
    "left lower leg": (4, 5),
    "right lower arm": (6, 7),
    "right upper arm": (7, 8),
    "left upper arm": (9, 10),
    "left lower arm": (10, 11),
    "torso": ((2, 3), 12),
    "head": (12, 13),
}


def _array(x, name: str) -> np.ndarray:
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be an array of numbers: {exc}") from exc
    return arr


def _pair(pred, true, layout: str, last: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``pred`` and ``true`` as float arrays of one shape ``layout``; ``last``: last axis size."""
    ndim = layout.count(",") + 1
    p, t = _array(pred, "pred"), _array(true, "true")
    if p.shape != t.shape:
        raise ValueError(f"pred and true must have the same shape; got {p.shape} and {t.shape}")
    if p.ndim != ndim or p.shape[0] == 0 or (last is not None and p.shape[-1] != last):
        raise ValueError(f"pred and true must have shape {layout} with N ≥ 1; got {p.shape}")
    return p, t


def mae_per_angle(pred, true, names: Sequence[str] = ("pitch", "yaw", "roll")) -> pd.Series:
    """Mean absolute error of each output component, and their mean (Table 4.1's columns).

    Parameters
    ----------
    pred, true : array-like, shape (N, K)
        Predicted and true angles (degrees), one column per name.
    names : sequence of str, length K

    Returns
    -------
    pandas.Series
        Indexed by ``names`` followed by ``"mean"``, the mean of the K per-angle MAEs.
    """
    p, t = _pair(pred, true, "(N, K)")
    names = list(names)
    if len(names) != p.shape[1]:
        raise ValueError(
            f"names has {len(names)} entries ({names}) but pred and true have {p.shape[1]} "
            f"columns (shape {p.shape})"
        )
    if "mean" in names:
        raise ValueError(f"names must not contain 'mean', which is the added column; got {names}")
    mae = np.abs(p - t).mean(axis=0)
    return pd.Series([*mae, mae.mean()], index=[*names, "mean"], name="MAE")


def landmark_errors(pred, true) -> np.ndarray:
    """Euclidean distance between predicted and true landmarks.

    Parameters
    ----------
    pred, true : array-like, shape (N, L, 2)
        Landmark positions in pixels. A network's flat output (N, 2L) ordered x₁, y₁, x₂, ... is
        ``pred.reshape(N, -1, 2)``.

    Returns
    -------
    numpy.ndarray, shape (N, L)
    """
    p, t = _pair(pred, true, "(N, L, 2)", last=2)
    return np.hypot(p[..., 0] - t[..., 0], p[..., 1] - t[..., 1])


def _failures(pred, true, face_width, threshold, visible) -> tuple[np.ndarray, np.ndarray]:
    """Boolean failure matrix (N, L) and the mask (N, L) of the pairs that count."""
    errors = landmark_errors(pred, true)
    n, n_landmarks = errors.shape
    width = _array(face_width, "face_width")
    if width.shape != (n,):
        raise ValueError(
            f"face_width must have shape (N,) = ({n},), one width per image; got {width.shape}"
        )
    if not np.all(np.isfinite(width) & (width > 0)):
        raise ValueError("face_width must be positive and finite")
    if not np.isfinite(threshold) or threshold <= 0:
        raise ValueError(
            f"threshold must be a positive fraction of the face width, got {threshold}"
        )
    if visible is None:
        counted = np.ones((n, n_landmarks), dtype=bool)
    else:
        counted = np.asarray(visible)
        if counted.dtype != np.bool_:
            raise ValueError(f"visible must be a boolean mask, got dtype {counted.dtype}")
        if counted.shape != (n, n_landmarks):
            raise ValueError(
                f"visible must have shape (N, L) = {(n, n_landmarks)}; got {counted.shape}"
            )
    return errors > threshold * width[:, None], counted


def landmark_failure_rate(pred, true, face_width, threshold: float = 0.05, visible=None) -> float:
    """Fraction of (image, landmark) pairs whose error exceeds ``threshold × face_width``.

    §5.4.4 and Table 6.11: "errors larger than 5% of the face bounding-box width are counted as
    failures".

    Parameters
    ----------
    pred, true : array-like, shape (N, L, 2)
        Landmark positions in pixels.
    face_width : array-like, shape (N,)
        Width of each image's face bounding box, in the same pixels.
    threshold : float
        Fraction of the face width, 0.05.
    visible : array-like of bool, shape (N, L), optional
        Count only the visible landmarks.

    Returns
    -------
    float
        In [0, 1] (multiply by 100 for the thesis's percentages).

    Raises
    ------
    ValueError
        On shape mismatches, non-positive widths, or when ``visible`` selects no landmark.
    """
    failed, counted = _failures(pred, true, face_width, threshold, visible)
    if not counted.any():
        raise ValueError("visible selects no landmark: the failure rate is undefined")
    return float(failed[counted].mean())


def landmark_failure_rate_per_landmark(
    pred, true, face_width, threshold: float = 0.05, visible=None
) -> np.ndarray:
    """Failure rate of each landmark over the images (see :func:`landmark_failure_rate`).

    Returns
    -------
    numpy.ndarray, shape (L,)
        NaN for a landmark that ``visible`` hides in every image.
    """
    failed, counted = _failures(pred, true, face_width, threshold, visible)
    n_counted = counted.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n_counted > 0, (failed & counted).sum(axis=0) / n_counted, np.nan)


def _endpoint(joints: np.ndarray, spec, n_joints: int) -> np.ndarray:
    """Positions (N, 2) of a limb endpoint: a joint index or the midpoint of several."""
    indices = (spec,) if isinstance(spec, int | np.integer) else tuple(spec)
    if not indices or not all(
        isinstance(i, int | np.integer) and 0 <= i < n_joints for i in indices
    ):
        raise ValueError(
            f"limb endpoint {spec!r} must be a joint index or a tuple of joint indices in "
            f"[0, {n_joints})"
        )
    return joints[:, list(indices)].mean(axis=1)


def _limb_list(limbs) -> tuple[list, list]:
    if isinstance(limbs, Mapping):
        names, pairs = list(limbs.keys()), list(limbs.values())
    else:
        pairs = list(limbs)
        names = list(range(len(pairs)))
    if not pairs:
        raise ValueError("limbs must hold at least one limb")
    for pair in pairs:
        if not isinstance(pair, Sequence) or len(pair) != 2:
            raise ValueError(f"each limb must be a pair of endpoints, got {pair!r}")
    return names, pairs


def _pcp_correct(pred, true, limbs, threshold: float) -> tuple[list, np.ndarray]:
    """Limb names and the boolean matrix (N, n_limbs) of correctly estimated limbs."""
    p, t = _pair(pred, true, "(N, J, 2)", last=2)
    if not np.isfinite(threshold) or threshold <= 0:
        raise ValueError(
            f"threshold must be a positive fraction of the limb length, got {threshold}"
        )
    names, pairs = _limb_list(limbs)
    n_joints = p.shape[1]
    correct = np.empty((p.shape[0], len(pairs)), dtype=bool)
    for k, (a, b) in enumerate(pairs):
        ta, tb = _endpoint(t, a, n_joints), _endpoint(t, b, n_joints)
        pa, pb = _endpoint(p, a, n_joints), _endpoint(p, b, n_joints)
        tolerance = threshold * np.linalg.norm(ta - tb, axis=1)
        correct[:, k] = (np.linalg.norm(pa - ta, axis=1) <= tolerance) & (
            np.linalg.norm(pb - tb, axis=1) <= tolerance
        )
    return names, correct


def strict_pcp(pred, true, limbs=PARSE_LIMBS, threshold: float = 0.5) -> float:
    """Strict Percentage of Correct Parts (Ferrari et al. 2008; Parse, §6.2.2 and Table 6.12).

    A limb is correct when *both* of its predicted endpoints lie within ``threshold`` times the
    true limb length of their true positions (distance ≤ 0.5 × length by default: §6.7's "smaller
    than 50% of the limb length", with Ferrari's "within" deciding the tie).

    Parameters
    ----------
    pred, true : array-like, shape (N, J, 2)
        Joint positions in pixels.
    limbs : mapping name → (endpoint, endpoint), or sequence of (endpoint, endpoint)
        An endpoint is a joint index or a tuple of joint indices (their midpoint). Default
        :data:`PARSE_LIMBS`.
    threshold : float
        Fraction of the true limb length, 0.5.

    Returns
    -------
    float
        The fraction of correct limbs over all images and limbs, in [0, 1].
    """
    _, correct = _pcp_correct(pred, true, limbs, threshold)
    return float(correct.mean())


def strict_pcp_per_limb(pred, true, limbs=PARSE_LIMBS, threshold: float = 0.5) -> pd.Series:
    """Strict PCP of each limb over the images (see :func:`strict_pcp`).

    Returns
    -------
    pandas.Series
        Indexed by the limb names (or positions, when ``limbs`` is a sequence).
    """
    names, correct = _pcp_correct(pred, true, limbs, threshold)
    return pd.Series(correct.mean(axis=0), index=names, name="strict PCP")


#: Table 6.12's parts, each a list of limbs of :data:`PARSE_LIMBS` (the same pairs of endpoints):
#: head, torso, upper legs, lower legs, upper arms, lower arms. ``strict_pcp_by_part`` adds the
#: full body (every limb pooled). :data:`hri_workbench.data.bodies.PCP_LIMBS` is the same table.
PCP_PARTS: dict[str, list] = {
    "head": [PARSE_LIMBS["head"]],
    "torso": [PARSE_LIMBS["torso"]],
    "upper_legs": [PARSE_LIMBS["right upper leg"][::-1], PARSE_LIMBS["left upper leg"]],
    "lower_legs": [PARSE_LIMBS["right lower leg"][::-1], PARSE_LIMBS["left lower leg"]],
    "upper_arms": [PARSE_LIMBS["right upper arm"][::-1], PARSE_LIMBS["left upper arm"]],
    "lower_arms": [PARSE_LIMBS["right lower arm"][::-1], PARSE_LIMBS["left lower arm"]],
}


def strict_pcp_by_part(pred, true, parts=PCP_PARTS, threshold: float = 0.5) -> dict[str, float]:
    """Strict PCP in percent per body part and for the full body, as Table 6.12 reports it.

    Each limb is scored as in :func:`strict_pcp` (both endpoints within ``threshold`` × the true
    limb length of their true positions, §6.7); a part's score is the percentage of its limbs,
    over all images, that are correct, and ``"full_body"`` pools every limb of every part.

    Parameters
    ----------
    pred, true : array-like, shape (N, J, 2)
        Joint positions in pixels.
    parts : mapping part name → sequence of limbs
        A limb is a pair of endpoints (a joint index or a tuple of joint indices: their
        midpoint). Default :data:`PCP_PARTS` (also ``hri_workbench.data.bodies.PCP_LIMBS``).
    threshold : float
        Fraction of the true limb length, 0.5.

    Returns
    -------
    dict
        Part name → percentage in [0, 100], in the order of ``parts``, then ``"full_body"``.
    """
    if not isinstance(parts, Mapping) or not parts:
        raise ValueError(f"parts must be a non-empty mapping of part name to limbs, got {parts!r}")
    if "full_body" in parts:
        raise ValueError('parts may not have a part called "full_body" (the pooled score)')
    owner, limbs = [], []
    for name, group in parts.items():
        group = list(group)
        if not group:
            raise ValueError(f"part {name!r} of parts has no limb")
        owner += [name] * len(group)
        limbs += group
    _, correct = _pcp_correct(pred, true, limbs, threshold)
    owner = np.asarray(owner, dtype=object)
    scores = {name: 100.0 * float(correct[:, owner == name].mean()) for name in parts}
    scores["full_body"] = 100.0 * float(correct.mean())
    return scores


def outlier_precision_recall(predicted, truth) -> tuple[float, float]:
    """Precision and recall of outlier detection (§5.4.4, Fig. 5.8).

    Precision: the fraction of the samples classified as outliers that are true outliers; recall:
    the fraction of the true outliers classified as such.

    Parameters
    ----------
    predicted, truth : array-like of bool, same shape
        ``True`` marks an outlier (e.g. ``predicted = r < 0.5`` for DeepGUM's posteriors; the
        masks may be per image or per landmark). Flattened before scoring.

    Returns
    -------
    (float, float)
        ``(precision, recall)``; 0 where undefined (no predicted, or no true, outliers), as
        scikit-learn's ``zero_division=0``.
    """
    pred, true = np.asarray(predicted), np.asarray(truth)
    if pred.shape != true.shape:
        raise ValueError(
            f"predicted and truth must have the same shape; got {pred.shape} and {true.shape}"
        )
    for name, mask in (("predicted", pred), ("truth", true)):
        if mask.dtype != np.bool_:
            raise ValueError(f"{name} must be a boolean mask, got dtype {mask.dtype}")
    if pred.size == 0:
        raise ValueError("predicted and truth are empty")
    y_pred, y_true = pred.ravel(), true.ravel()
    precision = precision_score(y_true, y_pred, zero_division=0)
    recall = recall_score(y_true, y_pred, zero_division=0)
    return float(precision), float(recall)
