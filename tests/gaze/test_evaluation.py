"""One evaluation protocol for agents and handcrafted policies (hri_workbench.gaze.evaluation)."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.gaze.env import SimulatedGazeEnv
from hri_workbench.gaze.evaluation import Evaluation, evaluate
from hri_workbench.gaze.policies import HANDCRAFTED, BanRand, RandomPolicy, evaluate_policy

CENTRE = (3, 2)


class _ToyEnv:
    """A stand-in vector env: a face in the centre cell every other step, episodes of 3
    steps that reset in the same step (the gaze contract's autoreset)."""

    def __init__(self, make_obs, n_envs=2):
        self.make_obs = make_obs
        self.num_envs = n_envs
        self.t = 0
        self.commands = []

    def _obs(self):
        faces = [[CENTRE]] * self.num_envs if self.t % 2 == 0 else None
        return self.make_obs(np.zeros((self.num_envs, 2)), faces=faces)

    def reset(self, seed=None):
        self.t = 0
        return self._obs(), {}

    def _step(self):
        self.t += 1
        faces = np.full(self.num_envs, self.t % 2 == 0, dtype=np.int64)
        speaker = np.zeros(self.num_envs, dtype=bool)
        speaker[0] = True
        reward = faces + 0.5 * speaker
        ended = np.zeros(self.num_envs, dtype=bool)
        ended[0] = self.t % 3 == 0
        info = {"faces": faces, "persons": faces, "speaker_in_view": speaker}
        info["final_obs"], info["_final_obs"] = self._obs(), ended
        return self._obs(), reward, np.zeros_like(ended), ended, info

    def step(self, actions):
        self.commands.append(("step", np.asarray(actions).copy()))
        return self._step()

    def step_to(self, targets):
        self.commands.append(("step_to", np.asarray(targets).copy()))
        return self._step()


class _Spy(BanRand):
    def __init__(self, seed=None):
        super().__init__(seed=seed)
        self.done_masks = []

    def reset_done(self, mask, obs=None):
        self.done_masks.append(np.asarray(mask).copy())
        super().reset_done(mask, obs)


@pytest.mark.parametrize("speed", ["equal", "infinite"])
def test_evaluate_averages_per_step_and_resets_ended_episodes(speed, make_obs):
    env, policy = _ToyEnv(make_obs, n_envs=2), _Spy(seed=0)
    result = evaluate(policy, env, steps=6, seed=0, speed=speed)
    kinds = {kind for kind, _ in env.commands}
    assert kinds == {"step" if speed == "equal" else "step_to"}
    assert len(env.commands) == 6
    assert result.faces == pytest.approx(0.5)  # faces at steps 2, 4, 6
    assert result.speaker_in_view == pytest.approx(0.5)  # env 0 only
    assert result.reward == pytest.approx(0.5 + 0.5 * 0.5)
    np.testing.assert_allclose(result.speaker_per_env, [1.0, 0.0])
    assert result.rewards.shape == result.faces_per_step.shape == (6, 2)
    np.testing.assert_allclose(result.rewards.mean(axis=0), result.reward_per_env)
    assert result.episodes == 2  # env 0 at steps 3 and 6
    assert [m.tolist() for m in policy.done_masks] == [[True, False], [True, False]]
    assert result.as_dict()["policy"] == "Ban+Rand" and result.as_dict()["speed"] == speed
    with pytest.raises(ValueError, match="speed must be one of"):
        evaluate(policy, env, steps=1, speed="warp")
    with pytest.raises(ValueError, match="steps must be an integer"):
        evaluate(policy, env, steps=0)


class _ReplayEnv:
    """Every episode the same: 3 steps, speech on the left at the first, a face at the view's
    left edge at the last. The reward is 1 for staying at the first step (nothing in view yet)
    and for stepping left at the last (where the face is). One environment, same-step
    autoreset."""

    def __init__(self, make_obs):
        self.make_obs = make_obs
        self.num_envs = 1
        self.t = 0

    def _obs(self):
        theta = np.zeros((1, 2))
        if self.t == 0:
            return self.make_obs(theta, audio=[[0]])
        return self.make_obs(theta, faces=[[(0, 2)]] if self.t == 2 else None)

    def reset(self, seed=None):
        self.t = 0
        return self._obs(), {}

    def step(self, actions):
        a = int(actions[0])
        reward = np.array([float((self.t == 0 and a == 0) or (self.t == 2 and a == 1))])
        self.t += 1
        ended = np.array([self.t == 3])
        info = {"_final_obs": ended, "final_obs": self._obs()}
        if ended[0]:
            self.t = 0
        return self._obs(), reward, np.zeros(1, bool), ended, info


class _Hesitant:
    """A policy with memory: it stays until it has heard speech in the episode, then steps
    left (like Ban+Audio's "towards the last speaker", without the randomness)."""

    name = "hesitant"

    def reset(self, obs):
        self.heard = np.zeros(len(obs["motor"]), dtype=bool)

    def reset_done(self, mask):
        self.heard[mask] = False

    def act(self, obs, info):
        actions = np.where(self.heard, 1, 0)
        self.heard |= np.asarray(obs["audio"]).any(axis=(1, 2))
        return actions


def test_a_policy_with_memory_scores_every_episode_alike(make_obs):
    # it stays at the first step and steps left at the next two: 2 of 3 rewarded. Were its
    # memory to carry over, it would step left at the first step of the next episodes too.
    first = evaluate(_Hesitant(), _ReplayEnv(make_obs), steps=3)
    np.testing.assert_array_equal(first.rewards.ravel(), [1.0, 0.0, 1.0])
    third = evaluate(_Hesitant(), _ReplayEnv(make_obs), steps=9)
    assert third.episodes == 3
    np.testing.assert_array_equal(third.rewards.reshape(3, 3)[2], first.rewards.ravel())
    np.testing.assert_array_equal(third.rewards.reshape(3, 3), np.tile([1.0, 0.0, 1.0], (3, 1)))

    class Forgetful(_Hesitant):
        reset_done = None  # nothing for the protocol to call: the memory carries over

    forgetful = evaluate(Forgetful(), _ReplayEnv(make_obs), steps=9)
    np.testing.assert_array_equal(forgetful.rewards.reshape(3, 3)[2], [0.0, 0.0, 1.0])


def test_evaluate_runs_every_policy_on_the_simulated_environment():
    for name, cls in [*HANDCRAFTED.items(), ("Random", RandomPolicy)]:
        for speed in ("equal", "infinite"):
            env = SimulatedGazeEnv(n_envs=2, episode_steps=5, seed=0)
            result = evaluate(cls(seed=0), env, steps=12, seed=0, speed=speed)
            values = [result.reward, result.faces, result.speaker_in_view]
            assert np.isfinite(values).all(), (name, speed, values)
            assert result.faces >= 0 and 0 <= result.speaker_in_view <= 1
            assert result.episodes >= 2


class _RandomActions:
    def __init__(self, n_envs, seed=0):
        self.n_envs, self.rng = n_envs, np.random.default_rng(seed)

    def act(self, obs, info):
        return self.rng.integers(0, 5, self.n_envs)


def test_a_trained_agent_is_evaluated_by_its_greedy_policy(trained, dot_env):
    agent, _ = trained
    env = dot_env(n_envs=8)
    greedy = evaluate(agent, env, steps=100, seed=123)
    random = evaluate(_RandomActions(8), env, steps=100, seed=123)
    assert greedy.policy == "GreedyPolicy" and random.policy == "_RandomActions"
    assert greedy.rewards.shape == greedy.faces_per_step.shape == (100, 8)
    assert 0.2 < random.reward < 0.45  # about 0.3 for this task
    assert greedy.reward > random.reward + 0.3
    # the same policy through evaluate() or a fresh GreedyPolicy: the same run
    again = evaluate(agent.policy(8), env, steps=100, seed=123)
    np.testing.assert_array_equal(again.rewards, greedy.rewards)


def test_the_former_names_are_the_one_protocol():
    assert evaluate_policy is evaluate
    from hri_workbench.gaze.dqn import Evaluation as DQNEvaluation
    from hri_workbench.gaze.dqn import evaluate as dqn_evaluate
    from hri_workbench.gaze.policies import EvaluationResult

    assert dqn_evaluate is evaluate and DQNEvaluation is Evaluation is EvaluationResult
