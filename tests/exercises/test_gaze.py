"""Chapter 3's checks accept the reference solutions and reject typical wrong answers."""

from __future__ import annotations

import numpy as np
import torch

import hri_workbench as hw
from hri_workbench.exercises import gaze, solutions


def test_the_reference_solutions_pass(shown):
    assert shown(hw.exercises.check_gaze_reward, solutions.gaze_reward)[0]
    assert shown(hw.exercises.check_epsilon, solutions.epsilon)[0]
    assert shown(hw.exercises.check_equal_speed_action, solutions.equal_speed_action)[0]
    assert shown(hw.exercises.check_dqn_targets, solutions.dqn_targets)[0]


def test_the_simulated_rewards_have_a_speaker_term():
    steps = gaze.env_rewards("speaker", n_envs=16, steps=10)
    assert any((speaker & (faces == 0)).any() or speaker.any() for faces, speaker, _, _ in steps)
    for faces, speaker, alpha, rewards in steps:
        assert alpha == 1.0
        np.testing.assert_array_equal(rewards, faces + speaker)


def test_the_package_targets_are_the_dqn_gradient_steps():
    # the targets _gradient_step regresses Q on, recovered from its loss with a zero network
    rewards = torch.tensor([1.0, 0.0, 2.0])
    next_q = torch.tensor([[0.1, 0.5, -1, 0, 0], [-2, -3, -1, -4, -5], [1, 2, 3, 4, 5.0]])
    terminated = np.array([False, False, True])
    y = gaze.package_targets(rewards.numpy(), next_q.numpy(), 0.9, terminated)
    np.testing.assert_allclose(y, [1.45, -0.9, 2.0], rtol=1e-6)
    np.testing.assert_allclose(solutions.dqn_targets(rewards, next_q, 0.9, terminated), y)


def test_a_reward_that_forgets_the_speaker_term_is_named(shown):
    ok, out = shown(hw.exercises.check_gaze_reward, lambda faces, speaker_in_view, alpha: faces)
    assert not ok
    assert "case 'no face, a speaker in view, α = 1 (the speaker term alone)' fails" in out
    assert "your reward forgets the speaker term" in out


def test_a_reward_that_counts_one_face_at_most_is_named(shown):
    ok, out = shown(
        hw.exercises.check_gaze_reward,
        lambda faces, speaker_in_view, alpha: (faces > 0) + alpha * speaker_in_view,
    )
    assert not ok and "the *number* of faces" in out


def test_an_epsilon_over_all_steps_is_named(shown):
    ok, out = shown(
        hw.exercises.check_epsilon, lambda step, total_steps: 0.9 - 0.8 * min(step / total_steps, 1)
    )
    assert not ok and "ε reaches 0.1 after 80 % of the steps" in out


def test_an_unclamped_epsilon_is_named(shown):
    ok, out = shown(
        hw.exercises.check_epsilon, lambda step, total_steps: 0.9 - 0.8 * step / (0.8 * total_steps)
    )
    assert not ok and "clamp the progress at 1" in out


def test_targets_with_the_mean_or_without_terminal_states_are_named(shown):
    ok, out = shown(
        hw.exercises.check_dqn_targets,
        lambda r, q, gamma, term: r + gamma * (1 - term) * q.mean(axis=1),
    )
    assert not ok and "not on the mean over actions" in out
    ok, out = shown(
        hw.exercises.check_dqn_targets, lambda r, q, gamma, term: r + gamma * q.max(axis=1)
    )
    assert not ok and "after a terminal state there is no next state" in out


def test_targets_of_shape_batch_by_actions_are_explained(shown):
    ok, out = shown(
        hw.exercises.check_dqn_targets, lambda r, q, gamma, term: r[:, None] + gamma * q
    )
    assert (
        not ok and "the answer is an array of shape (6, 5); expected an array of shape (6,)" in out
    )


def test_the_reference_action_is_the_packages_on_random_offsets():
    rng = np.random.default_rng(3)
    step = np.asarray(hw.gaze.geometry.STEP)
    for _ in range(200):
        theta, target = rng.uniform(-1, 1, size=(2, 2))
        target = theta + (target - theta) * rng.choice([0.05, 0.3, 1.0])
        assert solutions.equal_speed_action(theta, target, step) == int(
            hw.gaze.geometry.action_towards(theta, target, step)
        )


def test_offsets_not_measured_in_steps_are_named(shown):
    def equal_speed_action(theta, target, step):
        dx, dy = np.asarray(target) - np.asarray(theta)
        if max(abs(dx) / step[0], abs(dy) / step[1]) <= 0.5:
            return 0
        if abs(dx) >= abs(dy):  # metres, not steps
            return 3 if dx > 0 else 1
        return 2 if dy > 0 else 4

    ok, out = shown(hw.exercises.check_equal_speed_action, equal_speed_action)
    assert not ok and "up and a little left: the larger offset *in steps* wins" in out


def test_left_and_right_swapped_are_named(shown):
    def equal_speed_action(theta, target, step):
        return {3: 1, 1: 3}.get(solutions.equal_speed_action(theta, target, step), 0)

    ok, out = shown(hw.exercises.check_equal_speed_action, equal_speed_action)
    assert not ok and "a target to the right (larger x) needs action 3" in out


def test_an_action_returned_as_a_name_is_explained(shown):
    ok, out = shown(hw.exercises.check_equal_speed_action, lambda theta, target, step: "right")
    assert not ok and "came back as str, which is not an array of numbers" in out
