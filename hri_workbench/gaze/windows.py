"""The observation windows S_t^{Δt} = {O_{t−Δt}, …, O_t} of §3.4, kept per environment.

A Q-network decides on the last W = Δ_T + 1 observations (§3.4; W = 5, §3.6.3).
:class:`ObservationWindows` keeps them for every environment of a vector environment, in the
order the environment hands the observations, and gives the replay memory each transition as
one sequence of W + 1 observations: S_t is its first W, S_{t+1} its last W.

Episode ends (the gaze contract, :mod:`.contract`): an environment whose episode ended has
already reset itself in the same step; the observation it returns is the new episode's first,
and the ended episode's last one is in ``info["final_obs"]``. S_{t+1} of an ended environment is
built from that last observation; its window then restarts as W copies of the new first
observation (an episode's first window is W copies of its first observation).
"""

from __future__ import annotations

import numpy as np
import torch

from .contract import OBS_KEYS

__all__ = ["ObservationWindows"]


class ObservationWindows:
    """The last ``window`` observations of each of ``n_envs`` environments.

    Arrays ``motor`` (n, W, 2) float32, ``visual`` (n, W, K, L, J) and ``audio`` (n, W, K, L)
    in the environment's dtype; the last entry along axis 1 is the newest observation.

    Parameters
    ----------
    window : int
        W = Δ_T + 1.
    """

    def __init__(self, window: int) -> None:
        self.window = int(window)
        self.arrays: dict[str, np.ndarray] = {}

    def reset(self, obs: dict[str, np.ndarray]) -> None:
        """Start every window afresh: W copies of ``obs`` (an episode's first observation)."""
        self.arrays = {
            k: np.repeat(np.asarray(obs[k])[:, None], self.window, axis=1) for k in OBS_KEYS
        }
        self.arrays["motor"] = self.arrays["motor"].astype(np.float32, copy=False)

    def step(
        self,
        next_obs: dict[str, np.ndarray],
        info: dict | None = None,
        ended: np.ndarray | None = None,
    ) -> dict[str, np.ndarray]:
        """Advance by one vector step; return the transition sequences for the replay memory.

        Parameters
        ----------
        next_obs : dict of arrays (n, ...)
            What ``env.step`` returned: for the envs that ended, the *new* episode's first
            observation (same-step autoreset).
        info : dict, optional
            ``env.step``'s info: ``info["final_obs"]`` holds the last observation of the ended
            episodes, ``info["_final_obs"]`` marks them.
        ended : bool array (n,), optional
            The envs whose episode ended, used when ``info`` has no ``"_final_obs"`` mask (pass
            ``terminated | truncated``); no env ended when both are missing.

        Returns
        -------
        dict of arrays (n, W + 1, ...)
            The old window followed by O_{t+1}, the ended episode's last observation where an
            episode ended and ``next_obs`` elsewhere: S_t is ``[:, :-1]``, S_{t+1} ``[:, 1:]``.
            The windows then hold ``[:, 1:]`` of it, except those of the ended episodes, which
            restart as W copies of the new first observation.
        """
        info = {} if info is None else info
        n = len(next_obs["motor"])
        ended = _ended_mask(info, np.zeros(n, dtype=bool) if ended is None else ended)
        o_next = _final_observation(next_obs, info, ended)
        seq = {k: np.concatenate([self.arrays[k], o_next[k][:, None]], axis=1) for k in OBS_KEYS}
        seq["motor"] = seq["motor"].astype(np.float32, copy=False)
        new = {k: seq[k][:, 1:].copy() for k in OBS_KEYS}
        if ended.any():
            for k in OBS_KEYS:
                new[k][ended] = np.asarray(next_obs[k])[ended][:, None]
        self.arrays = new
        return seq

    def tensors(self) -> dict[str, torch.Tensor]:
        """The windows as a float mini-batch for the networks."""
        return {k: torch.from_numpy(self.arrays[k]).float() for k in OBS_KEYS}


def _final_observation(
    next_obs: dict[str, np.ndarray], info: dict, ended: np.ndarray
) -> dict[str, np.ndarray]:
    """O_{t+1} of every env: ``info["final_obs"]`` where ``ended``, else ``next_obs``.

    Accepts the contract's form (a dict of arrays (n, ...)) and gymnasium's (an object array of
    per-env dicts).
    """
    if not ended.any():
        return next_obs
    final = info.get("final_obs")
    if final is None:
        raise ValueError(
            "an episode ended but info has no 'final_obs': the vector environment must reset "
            "itself in the same step and hand the last observation in info['final_obs']"
        )
    out = {k: np.array(next_obs[k]) for k in OBS_KEYS}
    if isinstance(final, dict):
        for k in OBS_KEYS:
            out[k][ended] = np.asarray(final[k])[ended]
    else:
        for i in np.flatnonzero(ended):
            for k in OBS_KEYS:
                out[k][i] = final[i][k]
    return out


def _ended_mask(info: dict, fallback: np.ndarray) -> np.ndarray:
    mask = info.get("_final_obs")
    return fallback if mask is None else np.asarray(mask, dtype=bool)
