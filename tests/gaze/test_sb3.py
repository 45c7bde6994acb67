"""Stable-Baselines3 drives every gaze environment (hri_workbench.gaze.sb3)."""

from __future__ import annotations

import numpy as np
import pytest
from stable_baselines3 import DQN
from stable_baselines3.common.vec_env import VecFrameStack

from hri_workbench.data.avdiar_synth import make_synthetic
from hri_workbench.gaze.env import SimulatedGazeEnv
from hri_workbench.gaze.recorded import RecordedGazeEnv
from hri_workbench.gaze.sb3 import SB3GazeVecEnv, flatten_observation

FLAT = 2 + 7 * 5 * 18 + 7 * 5


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    return make_synthetic(
        tmp_path_factory.mktemp("avdiar"), n_train=2, n_test=1, seconds=4.2, seed=2
    )


def _envs(root):
    return {
        "simulated": lambda: SimulatedGazeEnv(4, episode_steps=30, seed=0),
        "recorded": lambda: RecordedGazeEnv(4, root=root, episode_steps=30, seed=0),
    }


@pytest.mark.parametrize("kind", ["simulated", "recorded"])
def test_flat_observations_and_sb3s_episode_ends(root, kind):
    env = _envs(root)[kind]()
    venv = SB3GazeVecEnv(env)
    assert venv.observation_space.shape == (FLAT,) and venv.num_envs == 4
    venv.seed(3)
    obs = venv.reset()
    assert obs.shape == (4, FLAT) and obs.dtype == np.float32
    assert venv.observation_space.contains(obs[0])
    ends = 0
    for _ in range(31):
        obs, rewards, dones, infos = venv.step(np.zeros(4, dtype=np.int64))
        assert rewards.shape == (4,) and all("faces" in i for i in infos)
        for i in np.flatnonzero(dones):
            ends += 1
            assert infos[i]["terminal_observation"].shape == (FLAT,)
            assert infos[i]["TimeLimit.truncated"]
    assert ends == 4 if kind == "simulated" else ends >= 4


def test_flat_form_is_motor_then_visual_then_audio():
    env = SimulatedGazeEnv(2, seed=0)
    obs, _ = env.reset(seed=0)
    flat = flatten_observation(obs)
    np.testing.assert_array_equal(flat[:, :2], obs["motor"])
    np.testing.assert_array_equal(flat[:, 2 : 2 + 630], obs["visual"].reshape(2, -1))
    np.testing.assert_array_equal(flat[:, 632:], obs["audio"].reshape(2, -1))


def test_dict_form_is_boxes_that_frame_stack_accepts():
    venv = VecFrameStack(SB3GazeVecEnv(SimulatedGazeEnv(2, seed=0), obs="dict"), n_stack=3)
    obs = venv.reset()
    assert obs["visual"].shape == (2, 7, 5, 18 * 3) and obs["motor"].shape == (2, 6)


@pytest.mark.parametrize("kind", ["simulated", "recorded"])
def test_sb3_dqn_trains_on_the_gaze_environment_with_a_frame_stack(root, kind):
    venv = VecFrameStack(SB3GazeVecEnv(_envs(root)[kind]()), n_stack=5)
    model = DQN("MlpPolicy", venv, learning_starts=100, train_freq=4, buffer_size=2_000,
                batch_size=32, policy_kwargs={"net_arch": [32]}, seed=0, device="cpu")  # fmt: skip
    model.learn(total_timesteps=400)
    assert model.num_timesteps >= 400
    actions, _ = model.predict(venv.reset(), deterministic=True)
    assert actions.shape == (4,) and ((actions >= 0) & (actions < 5)).all()


def test_sb3_dqn_trains_in_the_nao_scene():
    from hri_workbench.gaze.nao.env import NaoGazeEnv

    env = NaoGazeEnv(episode_steps=25)
    try:
        venv = VecFrameStack(SB3GazeVecEnv(env.as_vector()), n_stack=5)
        model = DQN("MlpPolicy", venv, learning_starts=50, train_freq=4, buffer_size=1_000,
                    batch_size=16, policy_kwargs={"net_arch": [16]}, seed=0,
                    device="cpu")  # fmt: skip
        model.learn(total_timesteps=200)
        assert model.num_timesteps >= 200
    finally:
        env.close()


def test_an_sb3_agent_meets_our_evaluation_episodes_with_vecframestacks_stack():
    from hri_workbench.gaze.evaluation import evaluate
    from hri_workbench.gaze.sb3 import train_dqn_sb3

    policy = train_dqn_sb3(SimulatedGazeEnv(1, episode_steps=20, seed=0), 200, learning_starts=50,
                           buffer_size=500, policy_kwargs={"net_arch": [16]})  # fmt: skip
    # the policy's stack is VecFrameStack's: evaluate it on the wrapped env and compare
    venv = VecFrameStack(SB3GazeVecEnv(SimulatedGazeEnv(3, episode_steps=20, seed=5)), n_stack=5)
    stacked = venv.reset()
    env = SimulatedGazeEnv(3, episode_steps=20, seed=5)
    obs, _ = env.reset()
    policy.reset(obs)
    for _ in range(45):
        a = policy.act(obs)
        np.testing.assert_array_equal(policy.stack, stacked)
        obs, _, _, trunc, _ = env.step(a)
        stacked, _, dones, _ = venv.step(a)
        np.testing.assert_array_equal(dones, trunc)
        policy.reset_done(trunc)
    ev = evaluate(policy, SimulatedGazeEnv(2, episode_steps=20, seed=1), 40, seed=1)
    assert ev.episodes == 4
