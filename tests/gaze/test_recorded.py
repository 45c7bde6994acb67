"""The recorded gaze environment of §3.6.1 / §3.6.3 (hri_workbench.gaze.recorded)."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from hri_workbench.data import avdiar
from hri_workbench.data.avdiar_synth import make_synthetic
from hri_workbench.gaze import geometry as geo
from hri_workbench.gaze.contract import gaze_spaces
from hri_workbench.gaze.env import SimulatedGazeEnv
from hri_workbench.gaze.evaluation import evaluate
from hri_workbench.gaze.policies import BanCenter
from hri_workbench.gaze.recorded import (
    FRAME_STEP,
    MOVE_PX,
    WINDOW_PX,
    RecordedGazeEnv,
    SingleRecordedGazeEnv,
)


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    return make_synthetic(
        tmp_path_factory.mktemp("avdiar"), n_train=3, n_test=2, seconds=8.2, seed=1
    )


def _one_person_sequence(x=512.0, y=320.0, T=41, speaking=True):
    """One person whose face landmarks sit at (x, y) in every frame, heard there."""
    lm = np.full((T, 1, 18, 2), np.nan, np.float32)
    det = np.zeros((T, 1, 18), bool)
    for j in geo.FACE:
        lm[:, 0, j] = (x, y)
        det[:, 0, j] = True
    return avdiar.Sequence(
        name="Seq01-1P-S0M0", width=1024, height=640, fps=25.0, landmarks=lm, detected=det,
        faces=np.full((T, 1, 4), np.nan, np.float32), speaking=np.full((T, 1), speaking),
        sources=np.broadcast_to(np.array([x, y], np.float32), (T, 1, 2)).copy(),
        persons=np.array([1]),
    )  # fmt: skip


def test_single_environment_passes_gymnasiums_checker(root):
    check_env(SingleRecordedGazeEnv(root=root, seed=0), skip_render_check=True)


def test_spaces_are_the_simulators(root):
    env = RecordedGazeEnv(4, root=root, seed=0)
    obs_space, act_space = gaze_spaces()
    assert env.single_observation_space == obs_space
    assert env.single_action_space == act_space
    assert env.single_observation_space == SimulatedGazeEnv(1).single_observation_space
    obs, _ = env.reset(seed=0)
    assert all(
        env.single_observation_space.contains({k: v[i] for k, v in obs.items()}) for i in range(4)
    )


def test_window_and_step_sizes_are_the_protocols_in_pixels(root):
    env = RecordedGazeEnv(1, root=root, seed=0)
    np.testing.assert_allclose(2 * env.view_half * env._reach_px, WINDOW_PX)
    np.testing.assert_allclose(env.step_size * env._reach_px, [MOVE_PX, MOVE_PX])
    np.testing.assert_allclose(
        env.to_pixels(np.array([[-1, 1], [1, -1]])), [[150, 100], [874, 540]]
    )


def test_episodes_start_with_no_face_in_view(root):
    env = RecordedGazeEnv(32, root=root, seed=0)
    for _ in range(3):
        _, info = env.reset()
        assert (info["faces"] == 0).mean() > 0.9


def test_reward_counts_faces_in_the_window_and_a_heard_speaker():
    seq = _one_person_sequence()
    env = RecordedGazeEnv(2, "speaker", sequences=[seq], seed=0)
    env.reset(seed=0)
    env.theta[:] = [[0.0, 0.0], [0.9, 0.9]]  # the face in view, and far from it
    obs, r, _, _, info = env.step(np.zeros(2, dtype=np.int64))
    np.testing.assert_array_equal(info["faces"], [1, 0])
    np.testing.assert_array_equal(info["speaker_in_view"], [True, False])
    np.testing.assert_allclose(r, [2.0, 0.0])
    # the face's five landmarks in the window's centre cell; the speech in the frame's centre
    assert obs["visual"][0, 3, 2, list(geo.FACE)].all() and obs["visual"][0].sum() == 5
    assert obs["visual"][1].sum() == 0
    assert obs["audio"][0, 3, 2] == 1 and obs["audio"][0].sum() == 1  # a 2-D map


def test_actions_move_the_window_36_px_and_the_frames_5_at_a_time(root):
    env = RecordedGazeEnv(5, root=root, seed=0)
    env.reset(seed=0)
    env.theta[:] = 0.0
    frame = env.frame.copy()
    env.step(np.arange(5))
    np.testing.assert_allclose(
        env.to_pixels(env.theta) - [512, 320], [[0, 0], [-36, 0], [0, -36], [36, 0], [0, 36]]
    )
    np.testing.assert_array_equal(env.frame - frame, FRAME_STEP)


def test_test_split_plays_every_episode_once_the_same_way_for_every_policy(root):
    env = RecordedGazeEnv(4, split="test", root=root, seed=0)
    assert env.n_streams == 4 and env.n_test_episodes == 12  # 2 sequences, flipped, 3 passes
    starts = []
    for _ in range(2):
        obs, _ = env.reset(seed=0)
        seen = [obs["motor"].copy()]
        for _ in range(env.test_steps()):
            obs, _, _, trunc, _ = env.step(np.zeros(4, dtype=np.int64))
            if trunc.any():
                seen.append(obs["motor"].copy())
        starts.append(np.array(seen))
    np.testing.assert_array_equal(starts[0], starts[1])
    assert len(starts[0]) == 4  # the first episode's start, then one per pass
    ev = evaluate(
        BanCenter(seed=0), RecordedGazeEnv(4, split="test", root=root, seed=0), env.test_steps()
    )
    assert ev.episodes == env.n_test_episodes


def test_face_mode_observes_no_limbs(root):
    from hri_workbench.gaze.config import PerceptionConfig

    env = RecordedGazeEnv(16, root=root, seed=0, perception=PerceptionConfig(landmarks="face"))
    env.reset(seed=0)
    for _ in range(20):
        obs, *_ = env.step(np.full(16, 2))
        assert obs["visual"][..., list(geo.LIMBS)].sum() == 0


def test_bad_actions_are_refused(root):
    env = RecordedGazeEnv(2, root=root, seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3, dtype=np.int64))
    with pytest.raises(ValueError, match="integers"):
        env.step(np.array([0, 7]))
