"""Trained runs of notebook 03 and their lookup by settings (:mod:`.experiments`).

A *run* is one DQN training and its scores (:class:`Run`); the experiments train every row of
a table (a dict of settings such as ``{"net": "LFNet", "reward": "face"}``) a few times, and
return the runs in a :class:`Runs`::

    table, runs = c3.run_table_3_4(sizes)
    lfnet = runs.get(net="LFNet", reward="speaker")[0].agent
    for settings, trained in runs:            # in the order the rows were trained
        ...

A row lists only the settings that differ from the defaults (Table 3.1's window 5 is Table 3.4's
LFNet/face row, ``{"net": "LFNet", "reward": "face"}``), so that a study can reuse the runs of
another table with the same settings.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Run", "Runs", "episode_rewards"]


def episode_rewards(rewards: np.ndarray, episode_steps: int) -> np.ndarray:
    """Mean reward per step of each evaluation episode, from per-step rewards (steps, n_envs).

    The run started every environment at step 0; the episodes come environment by
    environment, in order: environment 0's first, second, …, then environment 1's.
    """
    r = np.asarray(rewards, dtype=np.float64)
    steps, n = r.shape
    if steps % episode_steps:
        raise ValueError(f"{steps} steps are not whole episodes of {episode_steps}")
    return r.reshape(steps // episode_steps, episode_steps, n).mean(axis=1).T.ravel()


@dataclass
class Run:
    """One trained agent and its scores.

    Attributes
    ----------
    agent : Agent
    final : float
        Mean reward over the last 10 000 training steps (the thesis's score, §3.6.4).
    greedy : float
        Mean reward per step of the greedy policy on the evaluation episodes.
    episodes : ndarray
        The greedy policy's mean reward per evaluation episode (:func:`episode_rewards`).
    info : dict
        The row's labels (net, reward, run, the changed setting) and ``seconds`` of training.
    """

    agent: object
    final: float
    greedy: float
    episodes: np.ndarray
    info: dict = field(default_factory=dict)


def _key(settings: Mapping) -> tuple:
    return tuple(sorted(settings.items()))


class Runs:
    """Runs by their settings: ``runs.get(net="LFNet", reward="face")`` → list of :class:`Run`.

    Iterating gives ``(settings, runs)`` pairs (settings a dict) in the order they were added;
    ``len`` counts the settings.
    """

    def __init__(self) -> None:
        self._runs: dict[tuple, list[Run]] = {}

    def add(self, settings: Mapping, runs: list[Run]) -> None:
        """Keep ``runs`` (a list, one per seed) under ``settings`` (replacing any)."""
        self._runs[_key(settings)] = list(runs)

    def get(self, **settings) -> list[Run]:
        """The runs trained with exactly these settings (an empty list when there are none)."""
        return list(self._runs.get(_key(settings), []))

    def __getitem__(self, settings: Mapping) -> list[Run]:
        key = _key(settings)
        if key not in self._runs:
            known = [dict(k) for k in self._runs]
            raise KeyError(f"no runs with the settings {dict(key)}; there are {known}")
        return list(self._runs[key])

    def __contains__(self, settings: Mapping) -> bool:
        return _key(settings) in self._runs

    def __iter__(self) -> Iterator[tuple[dict, list[Run]]]:
        return ((dict(key), list(runs)) for key, runs in self._runs.items())

    def __len__(self) -> int:
        return len(self._runs)

    def __or__(self, other: Runs) -> Runs:
        """The settings of both; where both hold one, ``other``'s runs (as ``dict | dict``)."""
        if not isinstance(other, Runs):
            return NotImplemented
        out = Runs()
        for source in (self, other):
            for settings, runs in source:
                out.add(settings, runs)
        return out

    def __repr__(self) -> str:
        return f"Runs({[dict(k) for k in self._runs]})"
