"""The greedy policy of a trained Q-network (hri_workbench.gaze.greedy)."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from hri_workbench.gaze.greedy import GreedyPolicy, torch_threads
from hri_workbench.gaze.windows import ObservationWindows


def test_greedy_policy_keeps_windows_across_steps(trained, dot_env):
    agent, _ = trained
    env = dot_env(n_envs=3, episode_steps=4)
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


def test_acting_before_reset_is_an_error(trained, dot_env):
    agent, _ = trained
    obs, info = dot_env(n_envs=2).reset(seed=0)
    with pytest.raises(RuntimeError, match="reset"):
        agent.policy(2).act(obs, info)


def test_torch_threads_are_restored():
    before = torch.get_num_threads()
    with torch_threads(1):
        assert torch.get_num_threads() == 1
    assert torch.get_num_threads() == before
