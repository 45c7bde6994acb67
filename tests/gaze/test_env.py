"""The simulated gaze environment of Appendix A.1 (hri_workbench.gaze.env)."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from hri_workbench.gaze import geometry as geo
from hri_workbench.gaze.config import PeopleConfig, PerceptionConfig
from hri_workbench.gaze.env import P_MOVE_IN_VIEW, SimulatedGazeEnv, SingleGazeEnv


def test_single_environment_passes_gymnasiums_checker():
    check_env(SingleGazeEnv(seed=0), skip_render_check=True)


@pytest.mark.parametrize("reward", ["face", "speaker"])
def test_reward_is_faces_plus_alpha_speaker_in_view(reward):
    env = SimulatedGazeEnv(n_envs=64, reward=reward, seed=3)
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    total_faces = total_speaker = 0
    for _ in range(150):
        _, r, _, _, info = env.step(rng.integers(0, 5, 64))
        np.testing.assert_allclose(r, info["faces"] + env.alpha * info["speaker_in_view"])
        total_faces += info["faces"].sum()
        total_speaker += info["speaker_in_view"].sum()
    assert total_faces > 0 and total_speaker > 0  # both terms do occur
    assert env.alpha == (0.0 if reward == "face" else 1.0)


def test_each_action_moves_the_view_one_step_and_stops_at_the_limits():
    env = SimulatedGazeEnv(n_envs=5, seed=0)
    env.reset(seed=0)
    start = np.array([[0.0, 0.0]] * 5)
    env.theta = start.copy()
    env.step(np.arange(5))
    np.testing.assert_allclose(env.theta - start, geo.action_deltas())
    for _ in range(40):
        env.step(np.arange(5))
    # stay stays; left, up, right, down end at the limits of [-1, 1]^2
    np.testing.assert_allclose(env.theta, [[0, 0], [-1, 0], [0, 1], [1, 0], [0, -1]])


def test_step_to_jumps_and_clips():
    env = SimulatedGazeEnv(n_envs=2, seed=0)
    env.reset(seed=0)
    env.step_to(np.array([[0.5, -0.25], [3.0, -7.0]]))
    np.testing.assert_allclose(env.theta, [[0.5, -0.25], [1.0, -1.0]])
    with pytest.raises(ValueError, match=r"targets must have shape \(2, 2\)"):
        env.step_to(np.zeros(2))


def _run(seed, steps=30):
    env = SimulatedGazeEnv(n_envs=4, reward="speaker", seed=None)
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for i in range(steps):
        obs, *_ = env.step(np.full(4, i % 5))
        out.append(obs)
    return out


def test_the_same_seed_gives_the_same_episode():
    a, b, c = _run(7), _run(7), _run(8)
    for x, y in zip(a, b, strict=True):
        for key in x:
            np.testing.assert_array_equal(x[key], y[key])
    assert any(not np.array_equal(x["motor"], z["motor"]) for x, z in zip(a, c, strict=True))


def test_episodes_start_with_no_face_in_view_and_reset_in_the_same_step():
    env = SimulatedGazeEnv(n_envs=128, episode_steps=6, seed=1)
    obs, info = env.reset(seed=1)
    assert (info["faces"] == 0).all()
    for step in range(1, 7):
        obs, _, term, trunc, info = env.step(np.zeros(128, dtype=int))
        assert not term.any()
        assert trunc.all() == (step == 6)
    assert info["_final_obs"].all() and (env.t == 0).all()
    # the returned observation is the new episode's first: the head is elsewhere
    assert not np.array_equal(obs["motor"], info["final_obs"]["motor"])


def test_people_never_seen_stay_still_and_people_in_view_move_95_percent():
    env = SimulatedGazeEnv(n_envs=4000, people=PeopleConfig(max_persons=1), seed=2)
    env.reset(seed=2)
    before = env.head.copy()
    env.theta = np.full((4000, 2), -1.0)
    env.head[:] = 0.9  # far from the view, never seen
    before = env.head.copy()
    env._move_people()
    np.testing.assert_array_equal(env.head, before)
    # the head in the middle of the view: it moves with probability 0.95
    env.head[:] = 0.0
    env.theta[:] = 0.0
    before = env.head.copy()
    env._move_people()
    moved = (env.head != before).any(axis=2).mean()
    assert abs(moved - P_MOVE_IN_VIEW) < 0.015, moved


def test_leaving_sideways_wraps_or_turns_back_with_equal_chance_and_vertically_turns_back():
    env = SimulatedGazeEnv(
        n_envs=4000, people=PeopleConfig(max_persons=1, velocity_std=0.0), seed=4
    )
    env.reset(seed=4)
    env.seen[:] = True
    env.head[:] = [env.people.xi - 0.01, 0.0]
    env.velocity[:] = [1.0, 0.0]
    env.theta[:] = [1.0, 0.0]
    env._move_people()
    u = env.head[:, 0, 0]
    wrapped = np.isclose(u, -env.people.xi)
    back = np.isclose(u, env.people.xi - 0.01) & np.isclose(env.velocity[:, 0, 0], -1.0)
    moved = wrapped | back  # the others stayed (15 %: "near or unreachable" moves 85 %)
    assert (u <= env.people.xi).all() and abs(moved.mean() - 0.85) < 0.02
    assert abs(wrapped[moved].mean() - 0.5) < 0.04
    env.head[:] = [0.0, env.people.xi - 0.01]
    env.velocity[:] = [0.0, 1.0]
    env._move_people()
    assert (env.head[..., 1] <= env.people.xi).all()  # nobody appears from the top


def test_audio_has_no_elevation_and_face_mode_observes_no_limb():
    env = SimulatedGazeEnv(
        n_envs=64, reward="speaker", perception=PerceptionConfig(landmarks="face"), seed=5
    )
    env.reset(seed=5)
    rng = np.random.default_rng(1)
    lit = 0
    for _ in range(100):
        obs, *_ = env.step(rng.integers(0, 5, 64))
        a = obs["audio"]
        assert (a == a[:, :, :1]).all()  # a column is all on or all off
        assert obs["visual"][..., list(geo.LIMBS)].sum() == 0
        lit += obs["visual"].sum()
    assert lit > 0


def test_a_nose_at_the_view_centre_lights_the_centre_cell():
    perfect = PerceptionConfig(landmark_miss=0.0, face_miss=0.0, false_speech=0.0)
    env = SimulatedGazeEnv(n_envs=1, people=PeopleConfig(max_persons=1), perception=perfect, seed=0)
    env.reset(seed=0)
    env.pose[:] = np.flatnonzero(env.poses.visible[:, 0])[0]  # a pose whose nose is visible
    env.head[:] = [[0.3, -0.2]]
    env.theta[:] = [0.3, -0.2]
    obs, info = env._observe()
    assert obs["visual"][0, 3, 2, 0] == 1 and info["faces"][0] == 1


def test_speech_situations_are_nobody_one_or_two_speakers():
    env = SimulatedGazeEnv(n_envs=6000, people=PeopleConfig(max_persons=3), seed=6)
    env.reset(seed=6)
    many = env.active.sum(axis=1) >= 2
    counts = np.bincount(env.speaker[many].sum(axis=1), minlength=3)
    assert counts.size == 3  # never three speakers
    np.testing.assert_allclose(counts / counts.sum(), 1 / 3, atol=0.03)
    assert not (env.speaker & ~env.active).any()


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="reward must be one of"):
        SimulatedGazeEnv(reward="faces")
    with pytest.raises(ValueError, match=r"alpha must be a real number in \[0, 0\]"):
        SimulatedGazeEnv(reward="face", alpha=1.0)
    with pytest.raises(ValueError, match=r"n_envs must be an integer in \[1, inf\)"):
        SimulatedGazeEnv(n_envs=0)
    with pytest.raises(TypeError, match="people must be a PeopleConfig"):
        SimulatedGazeEnv(people={"max_persons": 2})
    env = SimulatedGazeEnv(n_envs=3, seed=0)
    with pytest.raises(ValueError, match=r"actions must have shape \(3,\)"):
        env.step(np.zeros(2, dtype=int))
    with pytest.raises(ValueError, match="actions must be integers in 0 … 4"):
        env.step(np.array([0, 1, 7]))
    with pytest.raises(TypeError, match="n_envs"):
        SingleGazeEnv(n_envs=2)


def test_the_single_form_step_to_checks_its_target():
    env = SingleGazeEnv(seed=0)
    env.reset(seed=0)
    env.step_to(np.array([0.5, 2.0]))
    np.testing.assert_allclose(env.unwrapped._vec.theta, [[0.5, 1.0]])
    with pytest.raises(ValueError, match="target must be finite"):
        env.step_to(np.array([np.nan, 0.0]))
    with pytest.raises(ValueError, match=r"target must have shape \(2,\), got \(1, 2\)"):
        env.step_to(np.zeros((1, 2)))
