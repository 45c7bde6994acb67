"""The gaze-control contract that every environment of chapter 3 keeps (§3.3, eq. 3.1).

:class:`~.env.SimulatedGazeEnv` (Appendix A.1), :class:`~.nao.env.NaoGazeEnv` (§3.6.2) and the
:class:`~.recorded.RecordedGazeEnv` (§3.6.1) are interchangeable for an agent because they share:

* **the spaces** (:func:`gaze_spaces`): an observation O_t = (Θ_t, V_t, W_t) is a dict of
  ``"motor"`` (the head orientation θ_t in field units, float32 (2,)), ``"visual"`` (the J
  binary landmark grids V_t, (K_v, L_v, J)) and ``"audio"`` (the binary speech grid W_t,
  (K_a, L_a)); an action is one of the five of 𝒜 = {∅, ←, ↑, →, ↓} (``Discrete(5)``);
* **the reward** R_t = F_{t+1} + α Σ_{t+1} of eq. (3.1), with α from :func:`speaker_weight`;
* **the info** of every step: ``faces`` (F), ``persons`` and ``speaker_in_view`` (Σ);
* **the episode ends**: by truncation after a fixed number of steps; a vector environment
  resets an ended episode in the same step and hands its last observation in
  ``info["final_obs"]``, marked by ``info["_final_obs"]``.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from ..validation import check_choice, check_real
from . import geometry as geo

__all__ = [
    "OBS_KEYS",
    "REWARDS",
    "SPEAKER_ALPHA",
    "check_targets",
    "end_of_step",
    "gaze_spaces",
    "speaker_weight",
]

#: Keys of an observation dict.
OBS_KEYS: tuple[str, ...] = ("motor", "visual", "audio")
#: *Face_reward* (α = 0) and *Speaker_reward* (α > 0) of eq. (3.1).
REWARDS: tuple[str, ...] = ("face", "speaker")
#: Our α for ``reward="speaker"``: a speaker in view is worth one more face (the thesis only
#: says α > 0).
SPEAKER_ALPHA = 1.0


def gaze_spaces(
    grid: tuple[int, int] = geo.GRID, audio_grid: tuple[int, int] = geo.GRID
) -> tuple[spaces.Dict, spaces.Discrete]:
    """The observation and action spaces of one gaze environment.

    Parameters
    ----------
    grid, audio_grid : (int, int)
        K × L of the visual and audio grids, (7, 5) by default (§3.6.3).

    Returns
    -------
    (gymnasium.spaces.Dict, gymnasium.spaces.Discrete)
        The observation space (``"motor"``, ``"visual"``, ``"audio"``; see the module
        docstring) and the action space of :data:`~.geometry.ACTIONS`.
    """
    observation_space = spaces.Dict(
        {
            "motor": spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32),
            "visual": spaces.MultiBinary((*grid, geo.J)),
            "audio": spaces.MultiBinary(tuple(audio_grid)),
        }
    )
    return observation_space, spaces.Discrete(len(geo.ACTIONS))


def speaker_weight(reward: str, alpha: float | None = None) -> float:
    """α of eq. (3.1) for a reward kind, checked.

    Parameters
    ----------
    reward : {"face", "speaker"}
    alpha : float, optional
        Default 0 for ``"face"`` and :data:`SPEAKER_ALPHA` for ``"speaker"``.

    Raises
    ------
    ValueError
        For an unknown reward, a negative α, or α ≠ 0 with the face reward.
    """
    check_choice(reward, "reward", REWARDS)
    if alpha is None:
        return 0.0 if reward == "face" else SPEAKER_ALPHA
    return check_real(alpha, "alpha", low=0.0, high=0.0 if reward == "face" else None)


def check_targets(targets, num_envs: int) -> np.ndarray:
    """The head targets of ``step_to`` (Table 3.5's infinite speed) as (num_envs, 2) floats.

    Raises
    ------
    ValueError
        Another shape, or a value that is not finite.
    """
    t = np.asarray(targets, dtype=np.float64)
    if t.shape != (num_envs, 2):
        raise ValueError(f"targets must have shape ({num_envs}, 2), got {t.shape}")
    if not np.isfinite(t).all():
        raise ValueError("targets must be finite")
    return t


def end_of_step(env, obs: dict, reward, truncated, info: dict):
    """The end of a vector ``step``: the contract's same-step reset of the ended episodes.

    ``env`` has ``num_envs``, ``_reset_envs(mask)`` and ``_observe()``; the ended
    environments' last observation and info go to ``info["final_obs"]`` / ``["final_info"]``
    (marked by ``info["_final_obs"]``), and their new episode's first observation replaces it in
    the returned one. Returns gymnasium's ``(obs, reward, terminated, truncated, info)``.
    """
    terminated = np.zeros(env.num_envs, dtype=bool)
    if truncated.any():
        info["final_obs"] = obs
        info["_final_obs"] = truncated.copy()
        info["final_info"] = {k: v.copy() for k, v in info.items() if k[0] != "_"}
        env._reset_envs(truncated)
        fresh, _ = env._observe()
        keep = ~truncated
        # environments that did not end keep this step's observation
        obs = {
            k: np.where(keep.reshape(-1, *([1] * (v.ndim - 1))), v, fresh[k])
            for k, v in obs.items()
        }
    return obs, np.asarray(reward).astype(np.float64), terminated, truncated, info
