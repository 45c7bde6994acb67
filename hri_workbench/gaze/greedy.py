"""The greedy policy of a Q-network (eq. 3.6 with ε = 0), acting in many environments at once.

:class:`GreedyPolicy` keeps each environment's observation window (:mod:`.windows`) and acts by
one batched forward pass; :func:`greedy_actions` is that pass, which the training loop of
:mod:`.dqn` also uses for its ε-greedy actions.
"""

from __future__ import annotations

import contextlib

import numpy as np
import torch
from torch import nn

from .windows import ObservationWindows

__all__ = ["GreedyPolicy", "greedy_actions", "torch_threads"]


@contextlib.contextmanager
def torch_threads(threads: int | None):
    """``torch.set_num_threads(threads)`` for the block, restored afterwards (None: as it is).

    The networks are so small that one thread is best on a busy machine (:class:`~.dqn.DQNConfig`
    ``threads``).
    """
    previous = torch.get_num_threads()
    if threads is not None:
        torch.set_num_threads(threads)
    try:
        yield
    finally:
        torch.set_num_threads(previous)


class GreedyPolicy:
    """The greedy (ε = 0, eq. 3.6) policy of a Q-network, for ``n_envs`` environments at once.

    It follows the policy protocol of :func:`~.evaluation.evaluate` (``reset(obs)``,
    ``act(obs, info)``, as the handcrafted policies do). ``act`` must see every observation the
    environment returns, in order, starting with the one passed to ``reset``; it keeps the
    window of the last W observations per environment and starts a window afresh where
    ``info["_final_obs"]`` says an episode ended (so it needs no ``reset_done``).

    Parameters
    ----------
    net : torch.nn.Module
        The Q-network (put in eval mode).
    n_envs : int
        Environments acted in at once.
    window : int
        W, the observations per decision.
    threads : int or None
        ``torch.set_num_threads`` during each forward pass (see :attr:`DQNConfig.threads`).
    """

    def __init__(self, net: nn.Module, n_envs: int, window: int, threads: int | None = 1) -> None:
        self.net = net.eval()
        self.n_envs = int(n_envs)
        self.windows = ObservationWindows(window)
        self.threads = threads
        self._fresh = False

    def reset(self, obs: dict[str, np.ndarray]) -> None:
        """Start new episodes in every environment from ``obs``."""
        self._check(obs)
        self.windows.reset(obs)
        self._fresh = True

    def act(self, obs: dict[str, np.ndarray], info: dict | None = None) -> np.ndarray:
        """Greedy actions (n_envs,) int64 after observing ``obs``."""
        if not self.windows.arrays:
            raise RuntimeError("call reset(obs) before act(obs, info)")
        if self._fresh:  # the observation given to reset
            self._fresh = False
        else:
            self._check(obs)
            self.windows.step(obs, info)
        with torch_threads(self.threads):
            return greedy_actions(self.net, self.windows.tensors())

    def _check(self, obs: dict[str, np.ndarray]) -> None:
        n = len(obs["motor"])
        if n != self.n_envs:
            raise ValueError(f"this policy acts in {self.n_envs} environments, got {n}")


def greedy_actions(net: nn.Module, batch: dict[str, torch.Tensor]) -> np.ndarray:
    """argmax_a Q(S_t, a) (eq. 3.6 with ε = 0) of a batch of windows: int64 (B,)."""
    with torch.no_grad():
        return net(batch).argmax(dim=1).numpy()
