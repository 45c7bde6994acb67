"""NaoGazeEnv (hri_workbench.gaze.nao.env): part 1's task on the simulated NAO."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from hri_workbench.gaze import geometry as geo
from hri_workbench.gaze.config import PerceptionConfig
from hri_workbench.gaze.contract import gaze_spaces
from hri_workbench.gaze.env import SimulatedGazeEnv
from hri_workbench.gaze.nao.env import NaoGazeEnv
from hri_workbench.gaze.nao.people import CrowdConfig

FACE_MARK, LIMB_MARK = (255, 0, 0), (0, 200, 255)  # render()'s colours


@pytest.fixture
def env():
    e = NaoGazeEnv(reward="speaker", episode_steps=12)
    yield e
    e.close()


def test_spaces_are_exactly_those_of_the_simulated_environment(env):
    ref = SimulatedGazeEnv(n_envs=1)
    assert (env.observation_space, env.action_space) == gaze_spaces()
    assert env.observation_space == ref.single_observation_space
    assert env.action_space == ref.single_action_space
    vec = env.as_vector()
    assert vec.single_observation_space == ref.single_observation_space
    assert vec.observation_space == ref.observation_space


def test_passes_gymnasiums_checker(env):
    check_env(env, skip_render_check=True)


def test_an_action_turns_the_head_by_nao_steps_within_the_limits(env):
    env.reset(seed=0)
    env._set_theta([0.0, 0.0])
    yaw0, pitch0 = env.robot.head_angles()
    env.step(1)  # left: HeadYaw grows by 0.15 rad
    yaw1, pitch1 = env.robot.head_angles()
    assert yaw1 - yaw0 == pytest.approx(0.15, abs=1e-6) and pitch1 == pytest.approx(pitch0)
    env.step(4)  # down: HeadPitch grows by 0.10 rad
    assert env.robot.head_angles()[1] - pitch1 == pytest.approx(0.10, abs=1e-6)
    for _ in range(30):
        env.step(3)  # right, to the limit of the 180° motor field
    assert env.robot.head_angles()[0] == pytest.approx(-np.pi / 2)
    for _ in range(30):
        env.step(2)  # up, to NAO's pitch limit
    assert env.robot.head_angles()[1] == pytest.approx(-0.6720, abs=1e-4)
    assert env.observation_space["motor"].contains(env.theta.astype(np.float32))


def _episode(seed, steps=10):
    e = NaoGazeEnv(reward="speaker")
    out = [e.reset(seed=seed)[0]]
    rewards = []
    for i in range(steps):
        obs, r, *_ = e.step(i % 5)
        out.append(obs)
        rewards.append(r)
    e.close()
    return out, rewards


def test_the_same_seed_gives_the_same_episode():
    (a, ra), (b, rb), (c, _) = _episode(3), _episode(3), _episode(4)
    assert ra == rb
    for x, y in zip(a, b, strict=True):
        for key in x:
            np.testing.assert_array_equal(x[key], y[key])
    assert any(not np.array_equal(x["motor"], z["motor"]) for x, z in zip(a, c, strict=True))


def test_reward_is_faces_plus_alpha_speaker_and_faces_need_face_landmarks(env):
    env.reset(seed=1)
    rng = np.random.default_rng(0)
    for _ in range(40):
        obs, r, _, trunc, info = env.step(int(rng.integers(0, 5)))
        assert r == info["faces"] + env.alpha * info["speaker_in_view"]
        face_channels = obs["visual"][..., list(geo.FACE)].sum()
        assert info["faces"] == 0 or face_channels > 0
        assert info["persons"] >= info["faces"]
        a = obs["audio"]
        assert (a == a[:, :1]).all()  # no elevation: whole columns
        if trunc:
            env.reset()


def _facing_a_person(**kwargs) -> NaoGazeEnv:
    """A NAO scene of one person 2 m ahead, the head turned to their face, with no misses."""
    perfect = PerceptionConfig(face_miss=0.0, landmark_miss=0.0, **kwargs)
    e = NaoGazeEnv(perception=perfect, crowd=CrowdConfig(n_persons_range=(1, 1)))
    e.reset(seed=2)
    e.crowd.place(azimuths=[0.0], distances=[2.0])
    head = e.crowd.heads()[0]
    yaw = np.arctan2(head[1], head[0])
    cam, _ = e.robot.camera_pose()
    pitch = -np.arctan2(head[2] - cam[2], np.hypot(*head[:2]))
    e.robot.set_head(yaw, pitch)
    return e


def test_looking_at_a_person_detects_their_face():
    e = _facing_a_person()
    obs, info = e._observe()
    assert info["faces"] == 1 and info["persons"] == 1
    assert obs["visual"][..., list(geo.FACE)].any() and obs["visual"][..., list(geo.LIMBS)].any()
    e.close()


def test_the_face_mode_observes_no_limb():
    e = _facing_a_person(landmarks="face")
    obs, info = e._observe()
    assert info["faces"] == 1 and obs["visual"][..., list(geo.LIMBS)].sum() == 0
    e.close()


def test_the_vector_form_resets_in_the_same_step(env):
    vec = env.as_vector()
    obs, info = vec.reset(seed=0)
    assert obs["visual"].shape == (1, *geo.GRID, geo.J)
    for _ in range(12):
        obs, r, term, trunc, info = vec.step(np.array([0]))
        assert r.shape == (1,) and not term[0]
    assert trunc[0] and info["_final_obs"][0] and env.t == 0
    assert info["final_obs"]["motor"].shape == (1, 2)


def _marked(img, colour):
    return (img == np.array(colour, dtype=np.uint8)).all(axis=2)


def test_render_marks_the_detected_landmarks_where_they_project():
    e = _facing_a_person()
    e._observe()
    img = e.render()
    assert img.shape == (480, 640, 3) and img.dtype == np.uint8
    detected = list(zip(*np.nonzero(e._detected), strict=True))
    assert {j for _, j in detected} & set(geo.FACE) and {j for _, j in detected} - set(geo.FACE)
    for q, j in detected:
        x, y = e._pixels[q, j].astype(int)
        colour = FACE_MARK if j in geo.FACE else LIMB_MARK
        assert _marked(img[y - 1 : y + 2, x - 1 : x + 2], colour).any(), (j, x, y)
    # without detections the image is the bare camera's: no mark anywhere
    e._detected[:] = False
    bare = e.render()
    np.testing.assert_array_equal(bare, e.robot.camera_image())
    assert not _marked(bare, FACE_MARK).any() and not _marked(bare, LIMB_MARK).any()
    assert _marked(img, FACE_MARK).sum() > 20 and _marked(img, LIMB_MARK).sum() > 20
    e.close()


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="reward must be one of"):
        NaoGazeEnv(reward="faces")
    with pytest.raises(ValueError, match="render_mode"):
        NaoGazeEnv(render_mode="human")
    with pytest.raises(ValueError, match=r"ssl_miss must be a real number in \[0, 1\]"):
        NaoGazeEnv(perception=PerceptionConfig(ssl_miss=2.0))
    with pytest.raises(TypeError, match="perception must be a PerceptionConfig"):
        NaoGazeEnv(perception={"ssl_miss": 0.5})


def test_step_to_checks_the_shape_of_its_target(env):
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"target must have shape \(2,\), got \(3,\)"):
        env.step_to(np.zeros(3))
    vec = env.as_vector()
    vec.reset(seed=0)
    with pytest.raises(ValueError, match=r"targets must have shape \(1, 2\), got \(2,\)"):
        vec.step_to(np.zeros(2))
    vec.step_to(np.zeros((1, 2)))
