r"""Two-person mapping: interaction descriptors and pose-activity words — thesis §2.4.

Two persons standing on the ground at the "projection-free 3D positions" :math:`P_i, P_j`
(Fig. 2.2) are described by the interaction descriptor

.. math:: \mathbf p_{ij} = (d_{ij}, \theta_i, \theta_j, a_i, a_j),

with :math:`d_{ij} = \|P_i - P_j\|_2` and :math:`\theta_i, \theta_j` the angles between the
line :math:`P_i P_j` and the two persons' pose vectors. A dictionary of *pose-activity words* is
learned from the training descriptors by spectral clustering with the similarity
:math:`\delta = e^{-f^2}` of eq. 2.5-2.6 (:class:`PoseActivityWords`). The words are only
computed on the training pairs: at test time the two-person mapping :math:`\phi_2` of eq. 2.4 is a
classifier of the pairwise features that outputs word posteriors (see
:mod:`hri_workbench.activity.model`).

Written by hand here (no library has them): the back-projection of box bottoms onto the ground,
the descriptor geometry and the distance :math:`f`; the clustering itself is scikit-learn's
:class:`~sklearn.cluster.SpectralClustering` on the precomputed affinity.

Conventions
-----------
*Ground positions* are world :math:`(x, y)` in metres on the plane :math:`z = 0`; the camera dict
holds ``K`` (3, 3), ``R`` (3, 3) world -> camera (OpenCV axes: x right, y down, z forward) and
``t`` (3,), so a world point :math:`X` has camera coordinates :math:`R X + t` and the camera
centre is :math:`C = -R^\top t`.

*Angles* :math:`\theta_i` are measured from the direction :math:`P_j - P_i` (person *i* looking
at person *j*) to person *i*'s heading, and :math:`\theta_j` from :math:`P_i - P_j` to person
*j*'s heading, both signed, counter-clockwise seen from above, in :math:`(-\pi, \pi]`: two
persons facing each other have :math:`(\theta_i, \theta_j) = (0, 0)` (the *talking* cluster of
Fig. 2.3), and swapping the persons gives
:math:`\mathbf p_{ji} = (d_{ij}, \theta_j, \theta_i, a_j, a_i)`.

*Pose labels* (thesis §2.7: right, front-right, front, front-left, left, back-left, back,
back-right) are turned into headings by :func:`pose_heading`: pose ``q`` of ``Q`` is the centre of
its sector, :math:`\beta_q = (Q/4 - q)\,2\pi/Q` counter-clockwise from the direction of the
camera (``front`` = facing the camera, ``right`` = facing the image's right).
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.cluster import SpectralClustering
from sklearn.utils.validation import validate_data

__all__ = [
    "PoseActivityWords",
    "f",
    "f_matrix",
    "ground_positions",
    "interaction_descriptor",
    "mu",
    "pose_heading",
    "word_affinity",
    "wrap_angle",
]

LAMBDA1 = 0.33  # thesis §2.7: weight of the angle terms of eq. 2.5
LAMBDA2 = 0.25  # thesis §2.7: weight of the distance term of eq. 2.5


def wrap_angle(angle):
    r"""Wrap angles to :math:`(-\pi, \pi]`."""
    angle = np.asarray(angle, dtype=float)
    wrapped = np.mod(angle + np.pi, 2.0 * np.pi) - np.pi
    return np.where(wrapped == -np.pi, np.pi, wrapped)


def _camera_arrays(camera):
    try:
        K = np.asarray(camera["K"], dtype=float)
        R = np.asarray(camera["R"], dtype=float)
        t = np.asarray(camera["t"], dtype=float).reshape(-1)
    except (KeyError, TypeError) as err:
        raise ValueError(f"camera must be a dict with 'K', 'R' and 't'; got {camera!r}") from err
    if K.shape != (3, 3) or R.shape != (3, 3) or t.shape != (3,):
        raise ValueError(
            f"camera has K {K.shape}, R {R.shape}, t {t.shape}; expected (3, 3), (3, 3), (3,)"
        )
    return K, R, t


def camera_centre(camera) -> np.ndarray:
    r"""Camera centre :math:`C = -R^\top t` in world coordinates, shape (3,)."""
    _, R, t = _camera_arrays(camera)
    return -R.T @ t


def ground_positions(boxes, camera) -> np.ndarray:
    r"""Projection-free 3D positions of Fig. 2.2: box bottoms back-projected onto the ground.

    The bottom centre :math:`((x_0 + x_1)/2, y_1)` of each box is taken as the image of the
    person's feet; its viewing ray :math:`C + s R^\top K^{-1} (u, v, 1)^\top` is cut with the
    ground plane :math:`z = 0` (thesis §2.4, after ref. [70]).

    Parameters
    ----------
    boxes : array_like, shape (..., 4)
        ``[x0, y0, x1, y1]`` in pixels; NaN rows give NaN positions.
    camera : dict
        ``K``, ``R`` (world -> camera), ``t`` (module docstring).

    Returns
    -------
    ndarray, shape (..., 2)
        Ground-plane :math:`(x, y)` in metres; NaN where the ray does not reach the ground in
        front of the camera (a box bottom above the horizon).
    """
    boxes = np.asarray(boxes, dtype=float)
    if boxes.shape[-1:] != (4,):
        raise ValueError(f"boxes must have shape (..., 4); got {boxes.shape}")
    K, R, _ = _camera_arrays(camera)
    C = camera_centre(camera)
    pixels = np.stack(
        [(boxes[..., 0] + boxes[..., 2]) / 2.0, boxes[..., 3], np.ones(boxes.shape[:-1])], axis=-1
    )
    rays = pixels @ np.linalg.inv(K).T @ R  # (R^T K^-1 u)^T = u^T K^-T R
    with np.errstate(divide="ignore", invalid="ignore"):
        s = -C[2] / rays[..., 2]
    s = np.where(s > 0, s, np.nan)
    points = C[:2] + s[..., None] * rays[..., :2]
    return points


def pose_heading(pose, camera, positions, n_poses: int = 8) -> np.ndarray:
    r"""World headings (radians) of discrete pose labels (module docstring, *Pose labels*).

    The pose is relative to the camera: sector centre :math:`\beta_q` is measured from the
    direction from the person to the camera centre, counter-clockwise seen from above, with the
    handedness of the image (``right`` = facing the image's right).

    Parameters
    ----------
    pose : array_like of int, shape (...)
        Pose indices in ``0 .. n_poses - 1`` (thesis §2.7 order).
    camera : dict
    positions : array_like, shape (..., 2)
        Ground positions of the persons.
    n_poses : int, default 8
    """
    pose = np.asarray(pose)
    positions = np.asarray(positions, dtype=float)
    if positions.shape != (*pose.shape, 2):
        raise ValueError(f"positions {positions.shape} must be pose's shape {pose.shape} + (2,)")
    if np.any((pose < 0) | (pose >= n_poses)):
        raise ValueError(f"pose labels must be in 0..{n_poses - 1}; got {np.unique(pose)}")
    _, R, _ = _camera_arrays(camera)
    C = camera_centre(camera)
    # Image right (R[0]) and forward (R[2]) on the ground: is "towards the image's right" a
    # counter-clockwise turn from "towards the camera" seen from above (z up)?
    right, forward = R[0, :2], R[2, :2]
    up = 1.0 if C[2] >= 0 else -1.0
    handed = np.sign(up * (right[0] * forward[1] - right[1] * forward[0])) or 1.0
    towards_camera = np.arctan2(C[1] - positions[..., 1], C[0] - positions[..., 0])
    beta = (n_poses / 4.0 - pose) * (2.0 * np.pi / n_poses)
    return wrap_angle(towards_camera + handed * beta)


def interaction_descriptor(P_i, P_j, pose_angle_i, pose_angle_j, a_i, a_j) -> np.ndarray:
    r"""Interaction descriptor :math:`\mathbf p_{ij} = (d_{ij}, \theta_i, \theta_j, a_i, a_j)`.

    Thesis §2.4, Fig. 2.2 (right). Vectorised: all arguments broadcast together.

    Parameters
    ----------
    P_i, P_j : array_like, shape (..., 2)
        Ground positions.
    pose_angle_i, pose_angle_j : array_like, shape (...)
        World headings of the two persons (radians, e.g. from :func:`pose_heading`).
    a_i, a_j : array_like, shape (...)
        Activity labels.

    Returns
    -------
    ndarray, shape (..., 5)
        Columns ``d, theta_i, theta_j, a_i, a_j`` (angles as in the module docstring).
    """
    P_i = np.asarray(P_i, dtype=float)
    P_j = np.asarray(P_j, dtype=float)
    delta = P_j - P_i
    d = np.hypot(delta[..., 0], delta[..., 1])
    line = np.arctan2(delta[..., 1], delta[..., 0])
    theta_i = wrap_angle(np.asarray(pose_angle_i, dtype=float) - line)
    theta_j = wrap_angle(np.asarray(pose_angle_j, dtype=float) - (line + np.pi))
    parts = np.broadcast_arrays(d, theta_i, theta_j, np.asarray(a_i), np.asarray(a_j))
    return np.stack([np.asarray(p, dtype=float) for p in parts], axis=-1)


def mu(theta, theta_prime) -> np.ndarray:
    r"""Angle difference invariant to :math:`2\pi` shifts, eq. 2.6.

    :math:`\mu(\theta, \theta') = \min_{k \in \{1, 0, -1\}} |\theta - (\theta' + 2k\pi)|`
    for angles in :math:`(-\pi, \pi]` (whose difference is within :math:`2\pi`); computed as
    the circular distance :math:`|\mathrm{wrap}(\theta - \theta')| \in [0, \pi]`, which equals
    eq. 2.6 there and stays invariant to shifts of either angle by any multiple of :math:`2\pi`.
    """
    diff = np.asarray(theta, dtype=float) - np.asarray(theta_prime, dtype=float)
    return np.abs(np.mod(diff + np.pi, 2.0 * np.pi) - np.pi)


def f(p, q, lambda1: float = LAMBDA1, lambda2: float = LAMBDA2) -> np.ndarray:
    r"""Distance between two interaction descriptors, eq. 2.5.

    .. math::
        f(\mathbf p_{ij}, \mathbf p_{kl}) = \min\{
            2 - (\mathbb 1(a_i = a_k) + \mathbb 1(a_j = a_l))
              + \lambda_1 (\mu(\theta_i, \theta_k) + \mu(\theta_j, \theta_l)),
            2 - (\mathbb 1(a_i = a_l) + \mathbb 1(a_j = a_k))
              + \lambda_1 (\mu(\theta_i, \theta_l) + \mu(\theta_j, \theta_k)) \}
          + \lambda_2 |d_{ij} - d_{kl}|

    The min over the two orderings makes :math:`f` zero for a descriptor and its swap
    :math:`\mathbf p_{ji}` (thesis §2.4). Vectorised: ``p`` and ``q`` (..., 5) broadcast.
    """
    p = np.asarray(p, dtype=float)
    q = np.asarray(q, dtype=float)
    if p.shape[-1:] != (5,) or q.shape[-1:] != (5,):
        raise ValueError(f"descriptors must have shape (..., 5); got {p.shape} and {q.shape}")
    d1, ti, tj, ai, aj = np.moveaxis(p, -1, 0)
    d2, tk, tl, ak, al = np.moveaxis(q, -1, 0)
    same = 2.0 - ((ai == ak).astype(float) + (aj == al)) + lambda1 * (mu(ti, tk) + mu(tj, tl))
    swap = 2.0 - ((ai == al).astype(float) + (aj == ak)) + lambda1 * (mu(ti, tl) + mu(tj, tk))
    return np.minimum(same, swap) + lambda2 * np.abs(d1 - d2)


def f_matrix(P, lambda1: float = LAMBDA1, lambda2: float = LAMBDA2) -> np.ndarray:
    """All pairwise distances eq. 2.5 of a set of descriptors ``P`` (N, 5) -> (N, N)."""
    P = np.asarray(P, dtype=float)
    if P.ndim != 2 or P.shape[1] != 5:
        raise ValueError(f"P must have shape (N, 5); got {P.shape}")
    return f(P[:, None, :], P[None, :, :], lambda1, lambda2)


def word_affinity(P, lambda1: float = LAMBDA1, lambda2: float = LAMBDA2) -> np.ndarray:
    r"""Similarity :math:`\delta = e^{-f^2}` of thesis §2.4 between all descriptors, (N, N)."""
    return np.exp(-(f_matrix(P, lambda1, lambda2) ** 2))


class PoseActivityWords(BaseEstimator):
    r"""Dictionary of pose-activity words learned by spectral clustering, thesis §2.4.

    Parameters
    ----------
    n_words : int, default 30
        Dictionary size :math:`|\mathcal K|` (thesis §2.7: 30 for dataset A, 12 for A' and B).
    lambda1, lambda2 : float
        Weights of eq. 2.5 (thesis §2.7: 0.33 and 0.25).
    random_state : int or None

    Attributes
    ----------
    labels_ : ndarray of int, shape (N,)
        The word :math:`\tilde\xi_{ij}` of each training descriptor.
    affinity_ : ndarray, shape (N, N)
        The precomputed similarity :math:`e^{-f^2}` that was clustered.

    Notes
    -----
    There is no ``predict``: the thesis never assigns words at test time; the two-person mapping
    :math:`\phi_2` predicts word posteriors from the pairwise features instead (eq. 2.4).
    """

    def __init__(self, n_words=30, lambda1=LAMBDA1, lambda2=LAMBDA2, random_state=None):
        self.n_words = n_words
        self.lambda1 = lambda1
        self.lambda2 = lambda2
        self.random_state = random_state

    def fit(self, descriptors, y=None):
        """Cluster training descriptors (N, 5) into ``n_words`` words."""
        P = validate_data(self, descriptors, dtype=np.float64, ensure_all_finite=False)
        if P.shape[1] != 5:
            raise ValueError(f"descriptors must have shape (N, 5); got {P.shape}")
        if not np.all(np.isfinite(P)):
            raise ValueError("descriptors contain NaN or inf (absent persons?)")
        if P.shape[0] <= self.n_words:
            raise ValueError(f"need more than n_words={self.n_words} descriptors; got {len(P)}")
        self.affinity_ = word_affinity(P, self.lambda1, self.lambda2)
        clustering = SpectralClustering(
            n_clusters=self.n_words, affinity="precomputed", random_state=self.random_state
        )
        self.labels_ = clustering.fit_predict(self.affinity_)
        return self
