"""DQN training of chapter 3 (hri_workbench.gaze.dqn; §3.3, §3.6.3) on the toy gaze environment
of the conftest: the settings, the loop, its history and the saved agents."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest
import torch

from hri_workbench.gaze.dqn import Agent, DQNConfig, train_dqn
from hri_workbench.gaze.networks import make_network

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


def test_config_messages_give_the_interval():
    with pytest.raises(ValueError, match=r"lr must be a real number in \(0, inf\), got -1"):
        DQNConfig(lr=-1)


def test_config_cross_checks():
    with pytest.raises(ValueError, match="buffer_size"):
        DQNConfig(buffer_size=64, batch_size=128)
    with pytest.raises(ValueError, match="learning_starts"):
        DQNConfig(total_steps=1000, learning_starts=1000)


def test_replace_validates_again():
    with pytest.raises(ValueError, match="gamma"):
        dataclasses.replace(DQNConfig(), gamma=-0.1)


# --------------------------------------------------------------------------------------------
# training


def test_train_dqn_refuses_an_env_of_another_size(dot_env):
    with pytest.raises(ValueError, match="num_envs"):
        train_dqn(dot_env(n_envs=4), DQNConfig(n_envs=8, progress=False))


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


def test_callback_can_stop_training(dot_env):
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
    agent = train_dqn(dot_env(n_envs=4), config, callback=lambda row, net: row["step"] >= 600)
    assert agent.history["step"].tolist() == [200, 400, 600]


# --------------------------------------------------------------------------------------------
# the agent


def test_save_load_gives_identical_q_values(tmp_path, random_batch, random_windows):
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


def test_the_saved_file_is_a_plain_dict_of_format_1(tmp_path, trained):
    agent, _ = trained
    path = agent.save(tmp_path / "agent.pt")
    state = torch.load(path, weights_only=True)
    assert state["format"] == 1 and state["net"] == "LFNet"
    assert set(state) == {
        "format", "net", "net_kwargs", "state_dict", "config", "history", "final_reward",
        "seconds",
    }  # fmt: skip
    torch.save({**state, "format": 2}, tmp_path / "other.pt")
    with pytest.raises(ValueError, match=r"not an agent saved by Agent\.save"):
        Agent.load(tmp_path / "other.pt")


def test_history_rows_cover_windows_of_one_length(dot_env):
    # 1 000 transitions of 4 environments in rows of about 300: 250 vector steps in 3 rows of
    # 83-84, not 75 + 75 + 75 + a last row of 25 that averaged one phase of the episodes
    config = DQNConfig(
        total_steps=1_000,
        n_envs=4,
        learning_starts=200,
        batch_size=32,
        buffer_size=1_000,
        log_every=300,
        progress=False,
        net="VisNet",
    )
    steps = train_dqn(dot_env(n_envs=4), config).history["step"].to_numpy()
    assert steps[-1] == 1_000
    widths = np.diff(np.concatenate([[0], steps])) // 4
    assert len(steps) == 3 and widths.max() - widths.min() <= 1
