"""Algorithm 3's pieces shared by the simulated field and the NAO scene's crowd.

A.1's probabilities of moving and the random directions of a stay, for :mod:`.env` and
:mod:`.nao.people`.

A.1 biases the people's motion so that the robot must find people and then track them: a person
never seen does not move; one in the field of view F_t moves with probability 95 %; one farther
than τ from the head orientation θ_t with 25 %; one near the view, or unreachable (outside
[−1, 1]²), with 85 %.
"""

from __future__ import annotations

import numpy as np

from .config import PeopleConfig

__all__ = [
    "P_MOVE_FAR",
    "P_MOVE_IN_VIEW",
    "P_MOVE_NEAR",
    "move_probabilities",
    "signed_uniform",
]

# A.1's probabilities of moving
P_MOVE_IN_VIEW = 0.95
P_MOVE_FAR = 0.25
P_MOVE_NEAR = 0.85


def signed_uniform(rng: np.random.Generator, shape, low: float = 0.5, high: float = 1.0):
    """𝒰([−high, −low] ∪ [low, high]) (Algorithm 3's initial and new velocities)."""
    return rng.uniform(low, high, size=shape) * rng.choice((-1.0, 1.0), size=shape)


def move_probabilities(
    seen, in_view, head_uv, theta_uv, tau: float = PeopleConfig.tau
) -> np.ndarray:
    """A.1's probability that each person moves this step.

    Parameters
    ----------
    seen : bool array (...)
        Whether the person's head has ever been in the view (this step included).
    in_view : bool array (...)
        Whether it is in the view now.
    head_uv : array (..., 2)
        The head's position in field units (u to the robot's right, v up; 1 = 90°).
    theta_uv : array (..., 2)
        The robot's head orientation θ_t, broadcast against ``head_uv``.
    tau : float
        A.1's distance τ (:class:`~.config.PeopleConfig`'s by default).

    Returns
    -------
    float array (...)
        0 if never seen; 0.95 in view; otherwise 0.85 if unreachable (|u| or |v| > 1) or within
        τ of θ, 0.25 if farther.
    """
    seen = np.asarray(seen, dtype=bool)
    in_view = np.asarray(in_view, dtype=bool)
    h = np.asarray(head_uv, dtype=np.float64)
    far = np.linalg.norm(h - np.asarray(theta_uv, dtype=np.float64), axis=-1) > tau
    unreachable = (np.abs(h) > 1.0).any(axis=-1)
    prob = np.where(
        in_view,
        P_MOVE_IN_VIEW,
        np.where(unreachable, P_MOVE_NEAR, np.where(far, P_MOVE_FAR, P_MOVE_NEAR)),
    )
    return np.where(seen | in_view, prob, 0.0)
