"""The observation windows S_t^{Δt} of §3.4 (hri_workbench.gaze.windows) across episode ends."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.gaze.windows import ObservationWindows


def test_windows_restart_at_episode_boundaries_from_final_obs(dot_env):
    env = dot_env(n_envs=4, episode_steps=[2, 3, 3, 5])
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


def test_an_ended_episode_without_final_obs_is_an_error(dot_env):
    env = dot_env(n_envs=2)
    obs, _ = env.reset(seed=0)
    win = ObservationWindows(window=2)
    win.reset(obs)
    with pytest.raises(ValueError, match="final_obs"):
        win.step(obs, {}, ended=np.array([True, False]))
