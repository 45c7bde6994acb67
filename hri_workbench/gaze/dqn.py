"""Deep Q-learning of the gaze policy (thesis §3.3, eq. 3.5–3.6; settings of §3.5–§3.6.4).

The Q-function Q(s, a, ω) is one of the networks of :mod:`.networks` over windows of the last
Δ_T + 1 = 5 observations (§3.4, §3.6.3). It is learned by minimising eq. 3.5,

    L(ω_i) = E[(Y_{i−1} − Q(S_t, A_t, ω_i))²],   Y_{i−1} = R_t + γ max_a Q(S_{t+1}, a, ω_{i−1}),

on quadruplets (S_t, A_t, R_t, S_{t+1}) gathered with an ε-greedy version of eq. 3.6, ε going
linearly from 0.9 to 0.1 over the first 120 000 of the 150 000 steps (§3.5, §3.6.3), with Adam and
mini-batches of 128 (§3.6.3). As in the DQN the thesis refers to (ref. [118]), the quadruplets
come from a replay memory, and ω_{i−1} is a *target network*, a copy of the weights refreshed
every :attr:`DQNConfig.target_update` gradient steps.

The loop, :func:`train_dqn`, reads top to bottom (CleanRL style): seed; build the network, its
target copy and Adam; then at every *vector step* act ε-greedily in all ``n_envs`` environments at
once (one batched forward pass), store the transitions, and take one gradient step. What the
thesis leaves open, and we chose:

* **Several environments at once.** The vector environment steps ``n_envs`` = 16 environments per
  call and we take one gradient step of 128 samples per call: each transition is replayed
  128 / 16 = 8 times on average, the ratio of the original DQN (one update of 32 every 4 steps).
  ε, the replay memory and the 150 000 steps count environment transitions, as the thesis's
  "iterations" do.
* **Windows and episode ends.** Each environment keeps its last ``window`` observations
  (:class:`ObservationWindows`); at an episode start the window is filled with copies of the
  first observation. Episodes end by truncation only (fixed length, the contract of
  :mod:`.env`): the environment resets itself in the same step and hands the episode's last
  observation in ``info["final_obs"]``. S_{t+1} of an ended environment is built from that last
  observation, and — truncation being no terminal state of the task (people go on moving) — its
  target *still bootstraps* on max_a Q(S_{t+1}, a). Only ``terminated`` stops the bootstrap
  (never raised by the gaze environment). The next window then starts afresh from the new first
  observation.
* **Compact replay.** S_{t+1} is S_t shifted by one observation, the new one appended (the last
  observation of the episode when it ended, above). The memory therefore stores each transition
  as one sequence of ``window + 1`` observations, the binary visual and audio grids packed to
  bits (``np.packbits``): 561 bytes per transition with the default sizes, 56 MB for 10⁵.
* **Batch norm.** The online network acts in eval mode (running statistics) and learns in
  train mode (batch statistics); the target network is always in eval mode, as Keras's
  ``predict`` would do.

Public API
----------
- :class:`DQNConfig` — the settings, defaults from the thesis;
- :func:`train_dqn` — the loop; returns an :class:`Agent`;
- :class:`Agent` — the trained network with ``act``, ``policy``, ``save`` and ``load``;
- :class:`GreedyPolicy` — the stateful ε = 0 policy of an evaluation loop;
- :func:`evaluate` — mean reward of a policy over a fixed seeded run;
- :class:`ReplayBuffer`, :class:`ObservationWindows` — the pieces of the loop.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import torch
import torch.nn.functional as F
from torch import nn

from .networks import NETWORKS, make_network

__all__ = [
    "OBS_KEYS",
    "Agent",
    "DQNConfig",
    "Evaluation",
    "GreedyPolicy",
    "ObservationWindows",
    "ReplayBuffer",
    "evaluate",
    "train_dqn",
]

#: Keys of an observation dict (the environment contract).
OBS_KEYS: tuple[str, ...] = ("motor", "visual", "audio")

_SAVE_FORMAT = 1


# --------------------------------------------------------------------------------------------
# settings


@dataclass(frozen=True)
class DQNConfig:
    """Settings of :func:`train_dqn`; the defaults are the thesis's where it gives one.

    Frozen: derive variants with ``dataclasses.replace(config, net="EFNet")``, which validates
    again.

    Attributes
    ----------
    total_steps : int
        Environment transitions of a training run, 150 000 (§3.5: convergence "of the order of
        150000 time steps"), run as ``ceil(total_steps / n_envs)`` vector steps.
    window : int
        Observations per decision, Δ_T + 1 = 5 (§3.6.3: Δ_T = 4).
    gamma : float
        Discount factor γ = 0.9 (§3.6.3).
    lstm_size : int
        Output size of the LSTM(s), 30 (§3.6.3).
    batch_size : int
        Mini-batch size, 128 (§3.6.3).
    lr : float
        Adam's learning rate (§3.6.3 uses Adam but gives no rate): 10⁻³, the default of Keras
        (and torch), which the thesis used.
    eps_start, eps_end : float
        ε of the ε-greedy exploration: from 0.9 down to 0.1 (§3.6.3).
    eps_fraction : float
        Fraction of ``total_steps`` over which ε decreases linearly, 0.8 (§3.6.3: "after 120000
        iterations", of 150 000); ε stays at ``eps_end`` afterwards.
    net : {"AudNet", "VisNet", "EFNet", "LFNet"}
        The Q-network (§3.4), LFNet by default.
    n_envs : int
        *Ours.* Environments stepped at once; must equal the vector environment's ``num_envs``.
        16: with one gradient step of ``batch_size`` per vector step, each transition is
        replayed 128 / 16 = 8 times on average, DQN's usual ratio.
    buffer_size : int
        *Ours.* Capacity of the replay memory in transitions, 100 000 (two thirds of a run).
    learning_starts : int
        *Ours.* Transitions collected (with ε ≈ 0.9) before the first gradient step, 2 000.
    target_update : int
        *Ours.* Gradient steps between two hard copies of the online weights into the target
        network, 100 (1 600 transitions with the defaults; γ = 0.9 gives a horizon of about
        10 steps, so the targets need no long freeze).
    train_every : int
        *Ours.* Vector steps between two gradient steps, 1.
    log_every : int
        *Ours.* Transitions per row of :attr:`Agent.history` (rounded to whole vector steps),
        1 000.
    final_window : int
        Transitions at the end of training whose mean reward is :attr:`Agent.final_reward`,
        10 000 (§3.6.4: "the mean reward over the last 10000 time steps is reported as test
        score").
    seed : int
        Seeds torch (the initial weights), the exploration and the replay sampling
        (``np.random.default_rng``), and the environment (``env.reset(seed=seed)``).
    progress : bool
        Show a ``tqdm.auto`` progress bar.
    threads : int or None
        *Ours.* ``torch.set_num_threads`` during training (restored afterwards); None leaves
        torch's setting. 1: the networks are so small (LSTMs of 30 over 5 steps) that a second
        thread saves little, and when the other core is busy (the environment, a notebook
        kernel) two OpenMP threads contend for it: on a 2-core machine with the other core busy,
        2 threads ran the loop about 10 times slower than 1.
    """

    total_steps: int = 150_000  # §3.5
    window: int = 5  # §3.6.3: Δ_T = 4
    gamma: float = 0.9  # §3.6.3
    lstm_size: int = 30  # §3.6.3
    batch_size: int = 128  # §3.6.3
    lr: float = 1e-3  # Adam (§3.6.3); rate not given: Keras's default
    eps_start: float = 0.9  # §3.6.3
    eps_end: float = 0.1  # §3.6.3
    eps_fraction: float = 0.8  # §3.6.3: 120 000 of 150 000 iterations
    net: str = "LFNet"  # §3.4
    n_envs: int = 16
    buffer_size: int = 100_000
    learning_starts: int = 2_000
    target_update: int = 100
    train_every: int = 1
    log_every: int = 1_000
    final_window: int = 10_000  # §3.6.4
    seed: int = 0
    progress: bool = True
    threads: int | None = 1

    def __post_init__(self) -> None:
        for name in (
            "total_steps",
            "window",
            "lstm_size",
            "batch_size",
            "n_envs",
            "buffer_size",
            "target_update",
            "train_every",
            "log_every",
            "final_window",
        ):
            value = getattr(self, name)
            if not _is_int(value) or value < 1:
                raise ValueError(f"{name} must be a positive integer, got {value!r}")
        if not _is_int(self.learning_starts) or self.learning_starts < 0:
            raise ValueError(
                f"learning_starts must be a non-negative integer, got {self.learning_starts!r}"
            )
        if self.learning_starts >= self.total_steps:
            raise ValueError(
                f"learning_starts ({self.learning_starts}) must be smaller than total_steps "
                f"({self.total_steps}), or no gradient step is ever taken"
            )
        if self.buffer_size < self.batch_size:
            raise ValueError(
                f"buffer_size ({self.buffer_size}) must be at least batch_size ({self.batch_size})"
            )
        if self.buffer_size < self.n_envs:
            raise ValueError(
                f"buffer_size ({self.buffer_size}) must be at least n_envs ({self.n_envs})"
            )
        if not _is_real(self.gamma) or not 0 <= self.gamma < 1:
            raise ValueError(f"gamma must be in [0, 1), got {self.gamma!r}")
        if not _is_real(self.lr) or not 0 < self.lr < math.inf:
            raise ValueError(f"lr must be a positive finite number, got {self.lr!r}")
        for name in ("eps_start", "eps_end"):
            value = getattr(self, name)
            if not _is_real(value) or not 0 <= value <= 1:
                raise ValueError(f"{name} must be in [0, 1], got {value!r}")
        if not _is_real(self.eps_fraction) or not 0 < self.eps_fraction <= 1:
            raise ValueError(f"eps_fraction must be in (0, 1], got {self.eps_fraction!r}")
        if self.net not in NETWORKS:
            raise ValueError(f"net must be one of {', '.join(NETWORKS)}; got {self.net!r}")
        if not _is_int(self.seed) or not 0 <= self.seed < 2**32:
            raise ValueError(f"seed must be an integer in [0, 2**32), got {self.seed!r}")
        if not isinstance(self.progress, bool):
            raise ValueError(f"progress must be True or False, got {self.progress!r}")
        if self.threads is not None and (not _is_int(self.threads) or self.threads < 1):
            raise ValueError(f"threads must be None or a positive integer, got {self.threads!r}")

    def epsilon(self, step: int | float) -> float:
        """ε after ``step`` environment transitions: linear from ``eps_start`` at 0 to
        ``eps_end`` at ``eps_fraction · total_steps``, constant afterwards (§3.6.3)."""
        frac = min(max(step, 0) / (self.eps_fraction * self.total_steps), 1.0)
        return float(self.eps_start + frac * (self.eps_end - self.eps_start))


def _is_int(x: Any) -> bool:
    return not isinstance(x, bool) and isinstance(x, int | np.integer)


def _is_real(x: Any) -> bool:
    return not isinstance(x, bool) and isinstance(x, int | float | np.integer | np.floating)


# --------------------------------------------------------------------------------------------
# observation windows S_t^{Δt}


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


# --------------------------------------------------------------------------------------------
# replay memory


class ReplayBuffer:
    """Uniform replay memory of transitions stored as packed observation sequences.

    A transition is the sequence of W + 1 observations (S_t = ``[:-1]``, S_{t+1} = ``[1:]``),
    the action, the reward and the ``terminated`` flag. The binary visual and audio grids are
    packed to bits (one ``np.packbits`` per add, one ``np.unpackbits`` per sample; any non-zero
    value is stored as 1), the motor observations kept as float32. When full, the oldest
    transitions are overwritten.

    Parameters
    ----------
    capacity : int
        Maximum number of transitions.
    window : int
        W; the sequences have W + 1 observations.
    grid : (int, int)
        K × L.
    n_landmarks : int
        J.
    """

    def __init__(
        self, capacity: int, window: int, grid: tuple[int, int] = (7, 5), n_landmarks: int = 18
    ) -> None:
        self.capacity = int(capacity)
        self.seq_len = int(window) + 1
        self.grid = tuple(grid)
        self.n_landmarks = int(n_landmarks)
        k, l = self.grid  # noqa: E741
        self._shapes = {
            "visual": (self.seq_len, k, l, self.n_landmarks),
            "audio": (self.seq_len, k, l),
        }
        self._bits = {key: math.prod(shape) for key, shape in self._shapes.items()}
        self.packed = {
            key: np.zeros((self.capacity, (bits + 7) // 8), dtype=np.uint8)
            for key, bits in self._bits.items()
        }
        self.motor = np.zeros((self.capacity, self.seq_len, 2), dtype=np.float32)
        self.actions = np.zeros(self.capacity, dtype=np.int64)
        self.rewards = np.zeros(self.capacity, dtype=np.float32)
        self.terminated = np.zeros(self.capacity, dtype=bool)
        self.pos = 0
        self.size = 0

    def __len__(self) -> int:
        return self.size

    @property
    def nbytes(self) -> int:
        """Memory held, in bytes."""
        arrays = [*self.packed.values(), self.motor, self.actions, self.rewards, self.terminated]
        return sum(a.nbytes for a in arrays)

    def add(
        self,
        seq: dict[str, np.ndarray],
        actions: np.ndarray,
        rewards: np.ndarray,
        terminated: np.ndarray,
    ) -> None:
        """Store n transitions: ``seq`` as returned by :meth:`ObservationWindows.step`."""
        n = len(actions)
        if n > self.capacity:
            raise ValueError(f"cannot add {n} transitions to a memory of {self.capacity}")
        idx = (self.pos + np.arange(n)) % self.capacity
        for key in self.packed:
            self.packed[key][idx] = np.packbits(np.asarray(seq[key]).reshape(n, -1), axis=1)
        self.motor[idx] = seq["motor"]
        self.actions[idx] = actions
        self.rewards[idx] = rewards
        self.terminated[idx] = terminated
        self.pos = (self.pos + n) % self.capacity
        self.size = min(self.size + n, self.capacity)

    def get(self, idx: np.ndarray) -> dict[str, np.ndarray]:
        """Transitions ``idx``: dict with ``motor`` (B, W+1, 2) float32, ``visual`` and
        ``audio`` (B, W+1, ...) uint8, ``actions``, ``rewards``, ``terminated`` (B,)."""
        idx = np.asarray(idx)
        out = {
            key: np.unpackbits(self.packed[key][idx], axis=1, count=self._bits[key]).reshape(
                len(idx), *self._shapes[key]
            )
            for key in self.packed
        }
        out["motor"] = self.motor[idx]
        out["actions"] = self.actions[idx]
        out["rewards"] = self.rewards[idx]
        out["terminated"] = self.terminated[idx]
        return out

    def sample(self, batch_size: int, rng: np.random.Generator) -> dict[str, torch.Tensor]:
        """A uniform mini-batch (with replacement) as torch tensors: the sequences as float."""
        if self.size == 0:
            raise ValueError("cannot sample from an empty replay memory")
        b = self.get(rng.integers(0, self.size, size=batch_size))
        out = {k: torch.from_numpy(b[k]).float() for k in OBS_KEYS}
        out["actions"] = torch.from_numpy(b["actions"])
        out["rewards"] = torch.from_numpy(b["rewards"])
        out["terminated"] = torch.from_numpy(b["terminated"])
        return out


# --------------------------------------------------------------------------------------------
# the trained agent and its policy


class GreedyPolicy:
    """The greedy (ε = 0, eq. 3.6) policy of a Q-network, for ``n_envs`` environments at once.

    The interface of an evaluation loop (also that of the handcrafted policies)::

        obs, info = env.reset(seed=seed)
        policy.reset(obs)
        for t in range(steps):
            actions = policy.act(obs, info)  # int array (n_envs,)
            obs, reward, terminated, truncated, info = env.step(actions)

    ``act`` must see every observation the environment returns, in order, starting with the
    one passed to ``reset``; it keeps the window of the last W observations per environment
    and starts a window afresh where ``info["_final_obs"]`` says an episode ended.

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
        with _torch_threads(self.threads):
            return _greedy(self.net, self.windows.tensors())

    def _check(self, obs: dict[str, np.ndarray]) -> None:
        n = len(obs["motor"])
        if n != self.n_envs:
            raise ValueError(f"this policy acts in {self.n_envs} environments, got {n}")


def _greedy(net: nn.Module, batch: dict[str, torch.Tensor]) -> np.ndarray:
    with torch.no_grad():
        return net(batch).argmax(dim=1).numpy()


@dataclass
class Agent:
    """A trained Q-network and how it was trained (returned by :func:`train_dqn`).

    Attributes
    ----------
    net : GazeQNet
        The trained Q-network, in eval mode.
    config : DQNConfig
    history : pandas.DataFrame
        One row per ``config.log_every`` transitions: ``step`` (transitions so far),
        ``epsilon`` (at the row's last step), ``reward`` (mean per-step reward over the row's
        transitions, ε-greedy), ``loss`` (mean of eq. 3.5 over the row's gradient steps, NaN
        before learning starts).
    final_reward : float
        Mean per-step reward over the last ``config.final_window`` training transitions (§3.6.4's
        test score on the simulated environment).
    seconds : float
        Wall-clock time of the training.
    """

    net: nn.Module
    config: DQNConfig
    history: pd.DataFrame
    final_reward: float
    seconds: float

    def q_values(self, window_obs: dict[str, np.ndarray]) -> np.ndarray:
        """Q-values (B, n_actions) of a batch of windows (dict of arrays (B, W, ...))."""
        self.net.eval()
        batch = {k: torch.as_tensor(np.asarray(window_obs[k])).float() for k in OBS_KEYS}
        with torch.no_grad(), _torch_threads(self.config.threads):
            return self.net(batch).numpy()

    def act(self, window_obs: dict[str, np.ndarray]) -> np.ndarray:
        """Greedy actions (B,) int64 for a batch of windows (dict of arrays (B, W, ...))."""
        return self.q_values(window_obs).argmax(axis=1)

    def policy(self, n_envs: int) -> GreedyPolicy:
        """A fresh stateful greedy policy for ``n_envs`` environments (see
        :class:`GreedyPolicy`)."""
        return GreedyPolicy(self.net, n_envs, self.config.window, self.config.threads)

    def save(self, path: str | os.PathLike) -> Path:
        """Write the agent to ``path`` (a plain dict through ``torch.save``; atomic)."""
        name = getattr(self.net, "name", None)
        if name not in NETWORKS:
            raise ValueError(f"only the networks {', '.join(NETWORKS)} can be saved, got {name!r}")
        kwargs = dict(self.net.kwargs)
        kwargs["grid"] = list(kwargs["grid"])
        state = {
            "format": _SAVE_FORMAT,
            "net": name,
            "net_kwargs": kwargs,
            "state_dict": self.net.state_dict(),
            "config": dataclasses.asdict(self.config),
            "history": {c: [float(x) for x in self.history[c]] for c in self.history.columns},
            "final_reward": float(self.final_reward),
            "seconds": float(self.seconds),
        }
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        try:
            torch.save(state, tmp)
            os.replace(tmp, path)
        finally:
            tmp.unlink(missing_ok=True)
        return path

    @classmethod
    def load(cls, path: str | os.PathLike) -> Agent:
        """Read an agent written by :meth:`save` (``torch.load(weights_only=True)``)."""
        state = torch.load(path, map_location="cpu", weights_only=True)
        if state.get("format") != _SAVE_FORMAT:
            raise ValueError(f"{path} is not an agent saved by Agent.save (format {_SAVE_FORMAT})")
        kwargs = dict(state["net_kwargs"])
        kwargs["grid"] = tuple(kwargs["grid"])
        net = make_network(state["net"], **kwargs)
        net.load_state_dict(state["state_dict"])
        net.eval()
        history = pd.DataFrame(state["history"])
        if "step" in history:
            history["step"] = history["step"].astype(np.int64)
        return cls(
            net=net,
            config=DQNConfig(**state["config"]),
            history=history,
            final_reward=state["final_reward"],
            seconds=state["seconds"],
        )


# --------------------------------------------------------------------------------------------
# training


@contextlib.contextmanager
def _torch_threads(threads: int | None):
    previous = torch.get_num_threads()
    if threads is not None:
        torch.set_num_threads(threads)
    try:
        yield
    finally:
        torch.set_num_threads(previous)


def train_dqn(
    env,
    config: DQNConfig = DQNConfig(),
    net: nn.Module | None = None,
    callback: Callable[[dict, nn.Module], bool | None] | None = None,
) -> Agent:
    """Learn a Q-network for gaze control with DQN (§3.3, eq. 3.5–3.6; §3.6.3).

    Parameters
    ----------
    env : gymnasium.vector.VectorEnv
        A vector environment following the gaze contract (:mod:`.env`): dict observations
        ``motor``, ``visual``, ``audio``; ``Discrete`` actions; same-step autoreset with
        ``info["final_obs"]``. ``env.num_envs`` must equal ``config.n_envs``.
    config : DQNConfig
    net : torch.nn.Module, optional
        The Q-network to train (e.g. pre-trained weights); by default
        ``make_network(config.net, config.lstm_size, ...)`` sized from the observations.
    callback : callable, optional
        Called as ``callback(row, net)`` after every history row (``row`` a dict with the
        columns of :attr:`Agent.history`); returning True stops the training there.

    Returns
    -------
    Agent
    """
    if getattr(env, "num_envs", None) != config.n_envs:
        raise ValueError(
            f"env.num_envs ({getattr(env, 'num_envs', None)}) differs from config.n_envs "
            f"({config.n_envs}): build the environment with n_envs={config.n_envs} or pass "
            f"dataclasses.replace(config, n_envs=env.num_envs)"
        )
    from tqdm.auto import tqdm

    start = time.perf_counter()
    torch.manual_seed(config.seed)  # the initial weights: nothing else in torch is random here
    rng = np.random.default_rng(config.seed)  # exploration and replay sampling
    n = config.n_envs
    n_iters = math.ceil(config.total_steps / n)
    chunk = max(1, round(config.log_every / n))  # vector steps per history row

    with _torch_threads(config.threads):
        obs, _ = env.reset(seed=config.seed)
        k, l, j = np.asarray(obs["visual"]).shape[1:]  # noqa: E741
        n_actions = int(getattr(getattr(env, "single_action_space", None), "n", 5))
        if net is None:
            net = make_network(
                config.net, config.lstm_size, grid=(k, l), n_landmarks=j, n_actions=n_actions
            )
        target_net = copy.deepcopy(net).eval()
        for p in target_net.parameters():
            p.requires_grad_(False)
        optimizer = torch.optim.Adam(net.parameters(), lr=config.lr)
        buffer = ReplayBuffer(config.buffer_size, config.window, grid=(k, l), n_landmarks=j)
        windows = ObservationWindows(config.window)
        windows.reset(obs)

        rewards = np.zeros(n_iters)  # mean reward over the envs, per vector step
        losses = np.full(n_iters, np.nan)
        rows: list[dict] = []
        updates = 0
        done_iters = n_iters
        bar = tqdm(
            total=n_iters * n,
            desc=f"DQN {getattr(net, 'name', '')}",
            unit="step",
            disable=not config.progress,
        )
        for it in range(n_iters):
            step = it * n  # transitions so far
            # ε-greedy action in every environment (eq. 3.6 with ε of §3.6.3)
            epsilon = config.epsilon(step)
            net.eval()
            actions = _greedy(net, windows.tensors())
            explore = rng.random(n) < epsilon
            actions[explore] = rng.integers(0, n_actions, size=int(explore.sum()))

            next_obs, reward, terminated, truncated, info = env.step(actions)
            terminated = np.asarray(terminated, dtype=bool)
            seq = windows.step(next_obs, info, ended=terminated | np.asarray(truncated, dtype=bool))
            # truncation bootstraps (not a terminal state); only `terminated` stops it
            buffer.add(seq, actions, reward, terminated)
            rewards[it] = float(np.mean(reward))

            # one gradient step on eq. 3.5
            if (
                step + n >= config.learning_starts
                and len(buffer) >= config.batch_size
                and it % config.train_every == 0
            ):
                batch = buffer.sample(config.batch_size, rng)
                s = {key: batch[key][:, :-1] for key in OBS_KEYS}
                s_next = {key: batch[key][:, 1:] for key in OBS_KEYS}
                with torch.no_grad():
                    q_next = target_net(s_next).max(dim=1).values
                    y = batch["rewards"] + config.gamma * (~batch["terminated"]) * q_next
                net.train()
                q = net(s).gather(1, batch["actions"][:, None]).squeeze(1)
                loss = F.mse_loss(q, y)
                optimizer.zero_grad(set_to_none=True)
                loss.backward()
                optimizer.step()
                losses[it] = loss.item()
                updates += 1
                if updates % config.target_update == 0:
                    target_net.load_state_dict(net.state_dict())

            if (it + 1) % chunk == 0 or it + 1 == n_iters:
                lo = len(rows) * chunk
                row = {
                    "step": (it + 1) * n,
                    "epsilon": epsilon,
                    "reward": float(rewards[lo : it + 1].mean()),
                    "loss": _nanmean(losses[lo : it + 1]),
                }
                rows.append(row)
                bar.update((it + 1 - lo) * n)
                bar.set_postfix(reward=f"{row['reward']:.3f}", eps=f"{epsilon:.2f}")
                net.eval()  # a callback that evaluates the net sees it as the policy acts
                if callback is not None and callback(row, net):
                    done_iters = it + 1
                    break
        bar.close()

    net.eval()
    last = max(1, math.ceil(config.final_window / n))
    return Agent(
        net=net,
        config=config,
        history=pd.DataFrame(rows, columns=["step", "epsilon", "reward", "loss"]),
        final_reward=float(rewards[max(0, done_iters - last) : done_iters].mean()),
        seconds=time.perf_counter() - start,
    )


def _nanmean(x: np.ndarray) -> float:
    x = x[~np.isnan(x)]
    return float(x.mean()) if x.size else math.nan


# --------------------------------------------------------------------------------------------
# evaluation


@dataclass(frozen=True)
class Evaluation:
    """What :func:`evaluate` measured.

    Attributes
    ----------
    reward : float
        Mean per-step reward over all environments and steps.
    rewards, faces, speaker_in_view : arrays (steps, n_envs)
        Per step and environment: R_t, F_{t+1} and Σ_{t+1} (eq. 3.1, from ``info``; NaN /
        False where the environment does not report them).
    """

    reward: float
    rewards: np.ndarray
    faces: np.ndarray
    speaker_in_view: np.ndarray


def evaluate(policy_or_agent, env, steps: int, seed: int) -> Evaluation:
    """Run a policy for ``steps`` vector steps from ``env.reset(seed=seed)``.

    Parameters
    ----------
    policy_or_agent : Agent or policy
        An :class:`Agent` (its greedy policy is used) or any object with ``reset(obs)`` and
        ``act(obs, info) -> int array (n_envs,)`` (see :class:`GreedyPolicy` for the loop).
    env : gymnasium.vector.VectorEnv
        Following the gaze contract.
    steps : int
        Vector steps: ``steps · env.num_envs`` transitions.
    seed : int
        Passed to ``env.reset`` once: the same seed gives the same people for every policy.

    Returns
    -------
    Evaluation
    """
    if not _is_int(steps) or steps < 1:
        raise ValueError(f"steps must be a positive integer, got {steps!r}")
    policy = policy_or_agent
    if isinstance(policy_or_agent, Agent):
        policy = policy_or_agent.policy(env.num_envs)
    n = env.num_envs
    rewards = np.zeros((steps, n))
    faces = np.full((steps, n), np.nan)
    speaker = np.zeros((steps, n), dtype=bool)
    obs, info = env.reset(seed=seed)
    policy.reset(obs)
    for t in range(steps):
        actions = policy.act(obs, info)
        obs, reward, _, _, info = env.step(actions)
        rewards[t] = reward
        if "faces" in info:
            faces[t] = info["faces"]
        if "speaker_in_view" in info:
            speaker[t] = info["speaker_in_view"]
    return Evaluation(
        reward=float(rewards.mean()), rewards=rewards, faces=faces, speaker_in_view=speaker
    )
