"""Shared pieces of the chapter-3 tests: a toy vector environment that follows the gaze contract
(``DotEnv``), observations built by hand for the handcrafted policies, random windows and
mini-batches for the networks, and one small trained agent for the whole session."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

from hri_workbench.gaze import geometry as g
from hri_workbench.gaze.dqn import DQNConfig, train_dqn

K, L, J = 7, 5, 18
CENTRE = (3, 2)  # the view's centre cell
NOSE, LEFT_EYE, KNEE, WRIST = 0, 15, 9, 4


class DotEnv(gym.vector.VectorEnv):
    """n toy environments: a dot in the visual grid; reward 1 for turning towards it.

    The gaze contract (dict observations of the same keys, shapes and dtypes, ``Discrete(5)``
    actions, fixed-length episodes with same-step autoreset and ``info["final_obs"]``) with an
    easy task. Cell k is the column from the image's left, l the row from its top. "left" (1)
    turns the head left, so the dot moves right in the image (k + 1); "up" (2) moves it down
    (l + 1); "right" (3) k − 1; "down" (4) l − 1. Each step the dot also jumps to a random cell
    with probability ``p_jump``, or when it leaves the grid. The audio grid is noise, so the
    task needs the visual input. Episodes last ``episode_steps`` steps (a number or one per
    env), then the env resets itself in the same step.
    """

    metadata = {"autoreset_mode": "same-step"}  # noqa: RUF012

    def __init__(self, n_envs=4, episode_steps=10, p_jump=0.3):
        self.num_envs = n_envs
        self.single_observation_space = gym.spaces.Dict(
            motor=gym.spaces.Box(-1, 1, (2,), np.float32),
            visual=gym.spaces.MultiBinary((K, L, J)),
            audio=gym.spaces.MultiBinary((K, L)),
        )
        self.single_action_space = gym.spaces.Discrete(5)
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, n_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, n_envs)
        self.episode_steps = np.broadcast_to(np.asarray(episode_steps), (n_envs,)).copy()
        self.p_jump = p_jump
        self.rng = np.random.default_rng()

    def _respawn(self, mask):
        m = int(mask.sum())
        self.dot[mask] = np.stack([self.rng.integers(0, K, m), self.rng.integers(0, L, m)], 1)
        self.theta[mask] = self.rng.uniform(-1, 1, (m, 2)).astype(np.float32)
        self.t[mask] = 0

    def _obs(self):
        n = self.num_envs
        visual = np.zeros((n, K, L, J), dtype=np.int8)
        visual[np.arange(n), self.dot[:, 0], self.dot[:, 1], 0] = 1
        audio = np.zeros((n, K, L), dtype=np.int8)
        lit = self.rng.random(n) < 0.5
        audio[np.flatnonzero(lit), self.rng.integers(0, K, int(lit.sum()))] = 1
        return {"motor": self.theta.copy(), "visual": visual, "audio": audio}

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        n = self.num_envs
        self.dot = np.zeros((n, 2), dtype=np.int64)
        self.theta = np.zeros((n, 2), dtype=np.float32)
        self.t = np.zeros(n, dtype=np.int64)
        self._respawn(np.ones(n, dtype=bool))
        return self._obs(), {}

    @staticmethod
    def good_actions(dot):
        """Bool (n, 5): the actions rewarded for a dot in cells ``dot`` (n, 2)."""
        dk, dl = dot[:, 0] - CENTRE[0], dot[:, 1] - CENTRE[1]
        return np.stack([(dk == 0) & (dl == 0), dk < 0, dl < 0, dk > 0, dl > 0], axis=1)

    def step(self, actions):
        actions = np.asarray(actions, dtype=np.int64)
        n = self.num_envs
        reward = self.good_actions(self.dot)[np.arange(n), actions].astype(np.float64)
        shift = np.array([[0, 0], [1, 0], [0, 1], [-1, 0], [0, -1]])[actions]
        self.dot += shift
        self.theta = np.clip(
            self.theta + 0.1 * np.array([[0, 0], [-1, 0], [0, 1], [1, 0], [0, -1]])[actions], -1, 1
        )
        self.theta = self.theta.astype(np.float32)
        off = (self.dot[:, 0] < 0) | (self.dot[:, 0] >= K) | (self.dot[:, 1] < 0)
        off |= self.dot[:, 1] >= L
        jump = off | (self.rng.random(n) < self.p_jump)
        m = int(jump.sum())
        self.dot[jump] = np.stack([self.rng.integers(0, K, m), self.rng.integers(0, L, m)], 1)
        self.t += 1
        faces = ((self.dot[:, 0] == CENTRE[0]) & (self.dot[:, 1] == CENTRE[1])).astype(np.int64)
        obs = self._obs()
        truncated = self.t >= self.episode_steps
        terminated = np.zeros(n, dtype=bool)
        info = {
            "faces": faces,
            "persons": np.ones(n, dtype=np.int64),
            "speaker_in_view": np.zeros(n, dtype=bool),
        }
        if truncated.any():
            info["final_obs"] = {k: v.copy() for k, v in obs.items()}
            info["_final_obs"] = truncated.copy()
            self._respawn(truncated)
            fresh = self._obs()
            for k in obs:
                obs[k][truncated] = fresh[k][truncated]
        return obs, reward, terminated, truncated, info


@pytest.fixture(scope="session")
def dot_env():
    """The :class:`DotEnv` class: ``dot_env(n_envs=4, episode_steps=10, p_jump=0.3)``."""
    return DotEnv


def _make_obs(thetas, faces=None, limbs=None, audio=None):
    thetas = np.asarray(thetas, dtype=np.float32).reshape(-1, 2)
    n = thetas.shape[0]
    visual = np.zeros((n, K, L, g.J), dtype=np.int8)
    sound = np.zeros((n, K, L), dtype=np.int8)
    for i in range(n):
        for k, l in (faces or [[]] * n)[i]:  # noqa: E741
            visual[i, k, l, NOSE] = 1
            visual[i, k, l, LEFT_EYE] = 1
        for k, l in (limbs or [[]] * n)[i]:  # noqa: E741
            visual[i, k, l, KNEE] = 1
            visual[i, k, l, WRIST] = 1
        for k in (audio or [[]] * n)[i]:
            sound[i, k, :] = 1
    return {"motor": thetas, "visual": visual, "audio": sound}


@pytest.fixture(scope="session")
def make_obs():
    """``make_obs(thetas, faces=None, limbs=None, audio=None)``: observations of n envs built by
    hand; ``faces`` / ``limbs`` per env a list of visual cells (k, l) holding a nose and an eye /
    a knee and a wrist, ``audio`` per env a list of lit audio columns."""
    return _make_obs


@pytest.fixture(scope="session")
def random_batch():
    """``random_batch(b=6, t=5, seed=0)``: a float mini-batch of windows for the networks."""

    def make(b=6, t=5, seed=0):
        gen = torch.Generator().manual_seed(seed)
        return {
            "motor": torch.rand(b, t, 2, generator=gen) * 2 - 1,
            "visual": (torch.rand(b, t, K, L, J, generator=gen) < 0.1).float(),
            "audio": (torch.rand(b, t, K, L, generator=gen) < 0.2).float(),
        }

    return make


@pytest.fixture(scope="session")
def random_windows():
    """``random_windows(n, t, seed=0)``: n windows of t observations, in the contract's dtypes."""

    def make(n, t, seed=0):
        rng = np.random.default_rng(seed)
        return {
            "motor": rng.uniform(-1, 1, (n, t, 2)).astype(np.float32),
            "visual": (rng.random((n, t, K, L, J)) < 0.1).astype(np.int8),
            "audio": (rng.random((n, t, K, L)) < 0.2).astype(np.int8),
        }

    return make


@pytest.fixture(scope="session")
def trained():
    """An LFNet trained on :class:`DotEnv` (8 environments, 4 000 steps), and the history rows
    its callback saw."""
    config = DQNConfig(
        total_steps=4_000,
        n_envs=8,
        learning_starts=400,
        batch_size=64,
        buffer_size=4_000,
        target_update=50,
        log_every=400,
        final_window=800,
        progress=False,
        seed=0,
    )
    rows = []
    agent = train_dqn(DotEnv(n_envs=8), config, callback=lambda row, net: rows.append(row))
    return agent, rows
