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
  (:class:`~.windows.ObservationWindows`); at an episode start the window is filled with copies
  of the first observation. Episodes end by truncation only (fixed length, the contract of
  :mod:`.contract`): the environment resets itself in the same step and hands the episode's last
  observation in ``info["final_obs"]``, from which S_{t+1} of an ended environment is built.
  Truncation being no terminal state of the task (people go on moving), its target *still
  bootstraps* on max_a Q(S_{t+1}, a). Only ``terminated`` stops the bootstrap (never raised by
  the gaze environment).
* **Compact replay.** Each transition is stored as one sequence of ``window + 1`` observations,
  the binary grids packed to bits (:class:`~.replay.ReplayBuffer`).
* **Batch norm.** The online network acts in eval mode (running statistics) and learns in
  train mode (batch statistics); the target network is always in eval mode, as Keras's
  ``predict`` would do.

The module reads top to bottom: :class:`DQNConfig` (the settings, defaults from the thesis),
:func:`train_dqn` (the loop) and :class:`Agent` (what it returns: the trained network, its
``history`` for Fig. 3.4, ``policy``, ``save`` and ``load``). Evaluation is
:func:`~.evaluation.evaluate`, for agents and handcrafted policies alike.
"""

from __future__ import annotations

import copy
import dataclasses
import io
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import torch
import torch.nn.functional as F
from torch import nn
from tqdm.auto import tqdm

from ..validation import check_choice, check_int, check_real
from .contract import OBS_KEYS
from .evaluation import Evaluation, evaluate
from .greedy import GreedyPolicy, greedy_actions, torch_threads
from .networks import NETWORKS, make_network
from .replay import ReplayBuffer
from .windows import ObservationWindows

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

_SAVE_FORMAT = 1  # Agent.save's file format
_POSITIVE_INTS = (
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
)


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
        *Ours.* Transitions per row of :attr:`Agent.history`, about: the training is cut into
        rows of one length (to a vector step) nearest to it, 1 000.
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
        for name in _POSITIVE_INTS:
            check_int(getattr(self, name), name, low=1)
        check_int(self.learning_starts, "learning_starts", low=0)
        if self.learning_starts >= self.total_steps:
            raise ValueError(
                f"learning_starts ({self.learning_starts}) must be smaller than total_steps "
                f"({self.total_steps}), or no gradient step is ever taken"
            )
        for other in ("batch_size", "n_envs"):
            if self.buffer_size < getattr(self, other):
                raise ValueError(
                    f"buffer_size ({self.buffer_size}) must be at least {other} "
                    f"({getattr(self, other)})"
                )
        check_real(self.gamma, "gamma", low=0.0, high=1.0, high_open=True)
        check_real(self.lr, "lr", low=0.0, low_open=True)
        check_real(self.eps_start, "eps_start", low=0.0, high=1.0)
        check_real(self.eps_end, "eps_end", low=0.0, high=1.0)
        check_real(self.eps_fraction, "eps_fraction", low=0.0, high=1.0, low_open=True)
        check_choice(self.net, "net", NETWORKS)
        check_int(self.seed, "seed", low=0, high=2**32 - 1)
        if not isinstance(self.progress, bool):
            raise ValueError(f"progress must be True or False, got {self.progress!r}")
        if self.threads is not None:
            check_int(self.threads, "threads (or None)", low=1)

    def epsilon(self, step: int | float) -> float:
        """ε after ``step`` environment transitions (§3.6.3).

        Linear from ``eps_start`` at 0 to ``eps_end`` at ``eps_fraction · total_steps``, constant
        afterwards.
        """
        frac = min(max(step, 0) / (self.eps_fraction * self.total_steps), 1.0)
        return float(self.eps_start + frac * (self.eps_end - self.eps_start))


# --------------------------------------------------------------------------------------------
# training


def _frozen_copy(net: nn.Module) -> nn.Module:
    """The target network ω_{i−1}: a copy in eval mode, outside the optimiser."""
    target = copy.deepcopy(net).eval()
    for p in target.parameters():
        p.requires_grad_(False)
    return target


def _epsilon_greedy(net, windows, epsilon: float, n_actions: int, rng) -> np.ndarray:
    """Eq. 3.6's action in every environment, replaced by a uniform one with probability ε."""
    net.eval()  # the policy acts with the running statistics of batch norm
    actions = greedy_actions(net, windows.tensors())
    explore = rng.random(len(actions)) < epsilon
    actions[explore] = rng.integers(0, n_actions, size=int(explore.sum()))
    return actions


def _gradient_step(net, target_net, optimizer, batch: dict, gamma: float) -> float:
    """One Adam step on eq. 3.5's loss (Y − Q(S_t, A_t))², Y = R_t + γ max_a Q⁻(S_{t+1}, a)."""
    s = {key: batch[key][:, :-1] for key in OBS_KEYS}
    s_next = {key: batch[key][:, 1:] for key in OBS_KEYS}
    with torch.no_grad():
        q_next = target_net(s_next).max(dim=1).values
        y = batch["rewards"] + gamma * (~batch["terminated"]) * q_next
    net.train()
    q = net(s).gather(1, batch["actions"][:, None]).squeeze(1)
    loss = F.mse_loss(q, y)
    optimizer.zero_grad(set_to_none=True)
    loss.backward()
    optimizer.step()
    return loss.item()


def _nanmean(x: np.ndarray) -> float:
    x = x[~np.isnan(x)]
    return float(x.mean()) if x.size else math.nan


def _check_env(env, config: DQNConfig) -> None:
    if getattr(env, "num_envs", None) != config.n_envs:
        raise ValueError(
            f"env.num_envs ({getattr(env, 'num_envs', None)}) differs from config.n_envs "
            f"({config.n_envs}): build the environment with n_envs={config.n_envs} or pass "
            f"dataclasses.replace(config, n_envs=env.num_envs)"
        )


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
        A vector environment following the gaze contract (:mod:`.contract`): dict observations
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
    _check_env(env, config)
    start = time.perf_counter()
    torch.manual_seed(config.seed)  # the initial weights: nothing else in torch is random here
    rng = np.random.default_rng(config.seed)  # exploration and replay sampling
    n = config.n_envs
    n_iters = math.ceil(config.total_steps / n)
    # history rows: windows of about log_every transitions, all of one length (to one vector
    # step); a short last window would average a few steps of one phase of the episodes, and the
    # curves of Figs. 3.4 and 3.5 dropped there
    n_rows = max(1, round(n_iters / max(1, round(config.log_every / n))))
    row_ends = {round(n_iters * (r + 1) / n_rows) for r in range(n_rows)}

    with torch_threads(config.threads):
        obs, _ = env.reset(seed=config.seed)
        k, l, j = np.asarray(obs["visual"]).shape[1:]  # noqa: E741
        n_actions = int(getattr(getattr(env, "single_action_space", None), "n", 5))
        if net is None:
            net = make_network(
                config.net, config.lstm_size, grid=(k, l), n_landmarks=j, n_actions=n_actions
            )
        target_net = _frozen_copy(net)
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
            epsilon = config.epsilon(step)  # §3.6.3
            actions = _epsilon_greedy(net, windows, epsilon, n_actions, rng)
            next_obs, reward, terminated, truncated, info = env.step(actions)
            terminated = np.asarray(terminated, dtype=bool)
            seq = windows.step(next_obs, info, ended=terminated | np.asarray(truncated, dtype=bool))
            # truncation bootstraps (not a terminal state); only `terminated` stops it
            buffer.add(seq, actions, reward, terminated)
            rewards[it] = float(np.mean(reward))

            if (
                step + n >= config.learning_starts
                and len(buffer) >= config.batch_size
                and it % config.train_every == 0
            ):
                batch = buffer.sample(config.batch_size, rng)
                losses[it] = _gradient_step(net, target_net, optimizer, batch, config.gamma)
                updates += 1
                if updates % config.target_update == 0:
                    target_net.load_state_dict(net.state_dict())

            if it + 1 in row_ends:
                lo = rows[-1]["step"] // n if rows else 0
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


# --------------------------------------------------------------------------------------------
# the trained agent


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
        with torch.no_grad(), torch_threads(self.config.threads):
            return self.net(batch).numpy()

    def act(self, window_obs: dict[str, np.ndarray]) -> np.ndarray:
        """Greedy actions (B,) int64 for a batch of windows (dict of arrays (B, W, ...))."""
        return self.q_values(window_obs).argmax(axis=1)

    def policy(self, n_envs: int) -> GreedyPolicy:
        """A fresh greedy policy for ``n_envs`` environments (:class:`~.greedy.GreedyPolicy`)."""
        return GreedyPolicy(self.net, n_envs, self.config.window, self.config.threads)

    def _state(self) -> dict:
        """The plain dict that :meth:`save` and :meth:`to_bytes` write."""
        name = getattr(self.net, "name", None)
        if name not in NETWORKS:
            raise ValueError(f"only the networks {', '.join(NETWORKS)} can be saved, got {name!r}")
        kwargs = dict(self.net.kwargs)
        kwargs["grid"] = list(kwargs["grid"])
        return {
            "format": _SAVE_FORMAT,
            "net": name,
            "net_kwargs": kwargs,
            "state_dict": self.net.state_dict(),
            "config": dataclasses.asdict(self.config),
            "history": {c: [float(x) for x in self.history[c]] for c in self.history.columns},
            "final_reward": float(self.final_reward),
            "seconds": float(self.seconds),
        }

    @classmethod
    def _from_state(cls, state: dict, source: str) -> Agent:
        if not isinstance(state, dict) or state.get("format") != _SAVE_FORMAT:
            raise ValueError(
                f"{source} is not an agent saved by Agent.save (format {_SAVE_FORMAT})"
            )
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

    def save(self, path: str | os.PathLike) -> Path:
        """Write the agent to ``path`` (a plain dict through ``torch.save``; atomic)."""
        state = self._state()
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
        return cls._from_state(state, str(path))

    def to_bytes(self) -> np.ndarray:
        """What :meth:`save` writes, as a ``uint8`` array (a study run's ``agent`` array)."""
        buffer = io.BytesIO()
        torch.save(self._state(), buffer)
        return np.frombuffer(buffer.getvalue(), dtype=np.uint8).copy()

    @classmethod
    def from_bytes(cls, data) -> Agent:
        """An agent from :meth:`to_bytes`'s array or bytes (read as :meth:`load` reads)."""
        raw = data.tobytes() if isinstance(data, np.ndarray) else bytes(data)
        state = torch.load(io.BytesIO(raw), map_location="cpu", weights_only=True)
        return cls._from_state(state, "these bytes")
