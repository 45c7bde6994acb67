"""DQN networks and training loop of chapter 3 (§3.3–§3.4, §3.6.3) on a toy gaze environment.

The toy environment follows the gaze contract (dict observations of the same keys, shapes and
dtypes, ``Discrete(5)`` actions, fixed-length episodes with same-step autoreset and
``info["final_obs"]``) but its task is easy: one landmark dot sits in the 7 × 5 visual grid; the
reward is 1 when the action turns the head towards it (or stays when it is in the centre cell).
The audio grid is noise, so the task needs the visual input.
"""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest
import torch

from hri_workbench.gaze.dqn import (
    Agent,
    DQNConfig,
    GreedyPolicy,
    ObservationWindows,
    ReplayBuffer,
    evaluate,
    train_dqn,
)
from hri_workbench.gaze.networks import NETWORKS, make_network

K, L, J = 7, 5, 18
CENTRE = (3, 2)


class DotEnv(gym.vector.VectorEnv):
    """n toy environments: a dot in the visual grid; reward 1 for turning towards it.

    Cell k is the column from the image's left, l the row from its top. "left" (1) turns the
    head left, so the dot moves right in the image (k + 1); "up" (2) moves it down (l + 1);
    "right" (3) k − 1; "down" (4) l − 1. Each step the dot also jumps to a random cell with
    probability ``p_jump``, or when it leaves the grid. Episodes last ``episode_steps`` steps
    (a number or one per env), then the env resets itself in the same step.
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


class RandomPolicy:
    def __init__(self, n_envs, seed=0):
        self.n_envs, self.rng = n_envs, np.random.default_rng(seed)

    def reset(self, obs):
        pass

    def act(self, obs, info):
        return self.rng.integers(0, 5, self.n_envs)


def random_batch(b=6, t=5, seed=0):
    g = torch.Generator().manual_seed(seed)
    return {
        "motor": torch.rand(b, t, 2, generator=g) * 2 - 1,
        "visual": (torch.rand(b, t, K, L, J, generator=g) < 0.1).float(),
        "audio": (torch.rand(b, t, K, L, generator=g) < 0.2).float(),
    }


def random_windows(n, t, seed=0):
    rng = np.random.default_rng(seed)
    return {
        "motor": rng.uniform(-1, 1, (n, t, 2)).astype(np.float32),
        "visual": (rng.random((n, t, K, L, J)) < 0.1).astype(np.int8),
        "audio": (rng.random((n, t, K, L)) < 0.2).astype(np.int8),
    }


# --------------------------------------------------------------------------------------------
# networks

USES = {
    "AudNet": {"audio"},
    "VisNet": {"visual"},
    "EFNet": {"audio", "visual"},
    "LFNet": {"audio", "visual"},
}


@pytest.mark.parametrize("name", NETWORKS)
def test_network_output_shape_and_inputs(name):
    torch.manual_seed(0)
    net = make_network(name).eval()
    batch = random_batch()
    q = net(batch)
    assert q.shape == (6, 5)
    for key in ("visual", "audio"):
        changed = dict(batch, **{key: 1.0 - batch[key]})
        differs = not torch.allclose(net(changed), q)
        assert differs == (key in USES[name]), (name, key)


@pytest.mark.parametrize("name", NETWORKS)
def test_motor_enters_at_the_last_step_only(name):
    torch.manual_seed(1)
    net = make_network(name).eval()
    batch = random_batch(seed=1)
    q = net(batch)
    earlier = batch["motor"].clone()
    earlier[:, :-1] = -earlier[:, :-1] + 0.5
    assert torch.equal(net(dict(batch, motor=earlier)), q)
    last = batch["motor"].clone()
    last[:, -1] = -last[:, -1] + 0.5
    assert not torch.allclose(net(dict(batch, motor=last)), q)


def test_network_sizes_follow_arguments():
    net = make_network("LFNet", lstm_size=8, grid=(3, 2), n_landmarks=4, n_actions=3).eval()
    b = {
        "motor": torch.zeros(2, 4, 2),
        "visual": torch.zeros(2, 4, 3, 2, 4),
        "audio": torch.zeros(2, 4, 3, 2),
    }
    assert net(b).shape == (2, 3)
    assert net.visual_stream.lstm.hidden_size == 8
    with pytest.raises(ValueError, match="network must be one of"):
        make_network("CNNNet")


# --------------------------------------------------------------------------------------------
# configuration


def test_epsilon_schedule_is_the_thesis_one():
    c = DQNConfig()
    assert c.epsilon(0) == pytest.approx(0.9)
    assert c.epsilon(0.4 * c.total_steps) == pytest.approx(0.5)
    assert c.epsilon(0.8 * c.total_steps) == pytest.approx(0.1)  # 120 000 steps, §3.6.3
    assert c.epsilon(c.total_steps) == pytest.approx(0.1)
    c2 = DQNConfig(
        total_steps=1000, learning_starts=0, eps_start=1.0, eps_end=0.0, eps_fraction=0.5
    )
    assert c2.epsilon(250) == pytest.approx(0.5)
    assert c2.epsilon(900) == 0.0


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("total_steps", 0),
        ("window", 0),
        ("gamma", 1.0),
        ("lr", -1e-3),
        ("batch_size", 2.5),
        ("eps_start", 1.5),
        ("eps_fraction", 0.0),
        ("net", "ResNet"),
        ("n_envs", True),
        ("target_update", 0),
        ("learning_starts", -1),
        ("threads", 0),
        ("seed", -3),
        ("progress", "yes"),
    ],
)
def test_config_validation_names_the_bad_field(field, value):
    with pytest.raises(ValueError, match=field):
        DQNConfig(**{field: value})


def test_config_cross_checks():
    with pytest.raises(ValueError, match="buffer_size"):
        DQNConfig(buffer_size=64, batch_size=128)
    with pytest.raises(ValueError, match="learning_starts"):
        DQNConfig(total_steps=1000, learning_starts=1000)


# --------------------------------------------------------------------------------------------
# replay memory and windows


def test_replay_buffer_round_trips_windows_exactly():
    w = 5
    buf = ReplayBuffer(capacity=20, window=w)
    seqs = [random_windows(8, w + 1, seed=s) for s in range(3)]  # 24 transitions: wraps
    for s, seq in enumerate(seqs):
        buf.add(seq, np.arange(8) % 5, np.arange(8) + 10.0 * s, np.arange(8) % 3 == 0)
    assert len(buf) == 20
    # the newest 20 of the 24: transitions 4..23, stored at slots (4..23) % 20
    for s, seq in enumerate(seqs):
        for i in range(8):
            g = s * 8 + i
            if g < 4:
                continue
            got = buf.get(np.array([g % 20]))
            for k in ("motor", "visual", "audio"):
                np.testing.assert_array_equal(got[k][0], seq[k][i])
            assert got["actions"][0] == i % 5
            assert got["rewards"][0] == i + 10.0 * s
            assert got["terminated"][0] == (i % 3 == 0)
    batch = buf.sample(16, np.random.default_rng(0))
    assert batch["visual"].shape == (16, w + 1, K, L, J)
    assert batch["visual"].dtype == torch.float32
    assert batch["audio"].shape == (16, w + 1, K, L)
    assert set(torch.unique(batch["visual"]).tolist()) <= {0.0, 1.0}


def test_windows_restart_at_episode_boundaries_from_final_obs():
    env = DotEnv(n_envs=4, episode_steps=[2, 3, 3, 5])
    obs, _ = env.reset(seed=3)
    win = ObservationWindows(window=3)
    win.reset(obs)
    for k in obs:  # an episode starts with copies of its first observation
        np.testing.assert_array_equal(win.arrays[k], np.repeat(obs[k][:, None], 3, axis=1))
    seen_end = set()
    for _ in range(5):
        before = {k: v.copy() for k, v in win.arrays.items()}
        next_obs, _, term, trunc, info = env.step(np.zeros(4, dtype=np.int64))
        seq = win.step(next_obs, info, ended=term | trunc)
        for i in range(4):
            ended = bool(trunc[i])
            o_next = info["final_obs"] if ended else next_obs
            for k in obs:
                np.testing.assert_array_equal(seq[k][i, :-1], before[k][i])
                np.testing.assert_array_equal(seq[k][i, -1], o_next[k][i])
                if ended:
                    np.testing.assert_array_equal(
                        win.arrays[k][i], np.repeat(next_obs[k][i][None], 3, axis=0)
                    )
                else:
                    np.testing.assert_array_equal(win.arrays[k][i, :-1], before[k][i, 1:])
                    np.testing.assert_array_equal(win.arrays[k][i, -1], next_obs[k][i])
            if ended:
                seen_end.add(i)
                # the final observation differs from the new episode's first one
                assert not np.array_equal(info["final_obs"]["motor"][i], next_obs["motor"][i])
    assert seen_end == {0, 1, 2, 3}


# --------------------------------------------------------------------------------------------
# the agent


def test_save_load_gives_identical_q_values(tmp_path):
    torch.manual_seed(0)
    net = make_network("LFNet")
    net.train()
    for s in range(3):  # move the batch-norm running statistics away from their initial values
        net(random_batch(b=32, seed=s))
    net.eval()
    history = pd.DataFrame(
        {"step": [1000, 2000], "epsilon": [0.9, 0.8], "reward": [0.2, 0.3], "loss": [np.nan, 0.5]}
    )
    agent = Agent(
        net=net,
        config=DQNConfig(net="LFNet", seed=7),
        history=history,
        final_reward=0.3,
        seconds=1.5,
    )
    path = agent.save(tmp_path / "sub" / "agent.pt")
    assert path.exists()
    assert list(path.parent.iterdir()) == [path]  # no temporary file left behind
    loaded = Agent.load(path)
    windows = random_windows(10, 5, seed=4)
    np.testing.assert_array_equal(loaded.q_values(windows), agent.q_values(windows))
    np.testing.assert_array_equal(loaded.act(windows), agent.act(windows))
    assert loaded.config == agent.config
    assert loaded.final_reward == 0.3
    pd.testing.assert_frame_equal(loaded.history, history)
    # a freshly initialised network does not give the same values (the test can fail)
    other = Agent(make_network("LFNet").eval(), agent.config, history, 0.0, 0.0)
    assert not np.allclose(other.q_values(windows), agent.q_values(windows))


def test_train_dqn_refuses_an_env_of_another_size():
    with pytest.raises(ValueError, match="num_envs"):
        train_dqn(DotEnv(n_envs=4), DQNConfig(n_envs=8, progress=False))


@pytest.fixture(scope="module")
def trained():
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
    env = DotEnv(n_envs=8)
    rows = []
    agent = train_dqn(env, config, callback=lambda row, net: rows.append(row))
    return agent, rows


def test_trained_dqn_beats_a_random_policy(trained):
    agent, _ = trained
    env = DotEnv(n_envs=8)
    greedy = evaluate(agent, env, steps=100, seed=123)
    random = evaluate(RandomPolicy(8), env, steps=100, seed=123)
    assert greedy.rewards.shape == (100, 8)
    assert greedy.faces.shape == (100, 8)
    assert 0.2 < random.reward < 0.45  # about 0.3 for this task
    assert greedy.reward > random.reward + 0.3


def test_training_history_and_final_reward(trained):
    agent, rows = trained
    h = agent.history
    assert list(h.columns) == ["step", "epsilon", "reward", "loss"]
    assert h["step"].tolist() == list(range(400, 4001, 400))
    assert rows == h.to_dict("records")  # the callback saw every row
    assert h["epsilon"].is_monotonic_decreasing
    assert h["loss"].iloc[1:].notna().all()
    assert 0.0 <= agent.final_reward <= 1.0
    assert not agent.net.training


def test_callback_can_stop_training():
    config = DQNConfig(
        total_steps=2_000,
        n_envs=4,
        learning_starts=200,
        batch_size=32,
        buffer_size=2_000,
        log_every=200,
        progress=False,
        net="VisNet",
    )
    agent = train_dqn(DotEnv(n_envs=4), config, callback=lambda row, net: row["step"] >= 600)
    assert agent.history["step"].tolist() == [200, 400, 600]


def test_greedy_policy_keeps_windows_across_steps(trained):
    agent, _ = trained
    env = DotEnv(n_envs=3, episode_steps=4)
    policy = agent.policy(3)
    assert isinstance(policy, GreedyPolicy)
    obs, info = env.reset(seed=0)
    policy.reset(obs)
    manual = ObservationWindows(agent.config.window)
    manual.reset(obs)
    for _ in range(9):  # crosses two episode boundaries
        actions = policy.act(obs, info)
        np.testing.assert_array_equal(actions, agent.act(manual.arrays))
        obs, _, term, trunc, info = env.step(actions)
        manual.step(obs, info, ended=term | trunc)
    with pytest.raises(ValueError, match="3 environments"):
        policy.reset({k: v[:2] for k, v in obs.items()})


def test_replace_validates_again():
    with pytest.raises(ValueError, match="gamma"):
        dataclasses.replace(DQNConfig(), gamma=-0.1)
