"""Trained runs and their lookup by settings (hri_workbench.gaze.runs)."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.gaze.runs import Run, Runs, episode_rewards


def test_episode_rewards_are_per_episode_means_environment_by_environment():
    # 2 environments, 2 episodes of 3 steps
    rewards = np.array([[1, 0], [1, 0], [1, 0], [0, 3], [0, 3], [0, 0]], dtype=float)
    np.testing.assert_allclose(episode_rewards(rewards, 3), [1, 0, 0, 2])
    with pytest.raises(ValueError, match="not whole episodes of 4"):
        episode_rewards(rewards, 4)


def _run(value):
    return Run(None, value, value, np.zeros(1), {"seconds": 0.0})


def test_runs_are_found_by_their_settings_in_any_order():
    runs = Runs()
    runs.add({"net": "LFNet", "reward": "face"}, [_run(1.0), _run(2.0)])
    runs.add({"reward": "speaker", "net": "LFNet", "gamma": 0.5}, [_run(3.0)])
    assert [r.final for r in runs.get(net="LFNet", reward="face")] == [1.0, 2.0]
    assert runs.get(gamma=0.5, net="LFNet", reward="speaker")[0].final == 3.0
    assert runs.get(net="EFNet", reward="face") == []  # none trained
    assert {"reward": "face", "net": "LFNet"} in runs and len(runs) == 2
    with pytest.raises(KeyError, match="no runs with the settings"):
        runs[{"net": "EFNet"}]
    settings = [s for s, _ in runs]
    assert settings == [{"net": "LFNet", "reward": "face"},
                        {"gamma": 0.5, "net": "LFNet", "reward": "speaker"}]  # fmt: skip
    # what get returns is a copy: the runs stay as they were added
    runs.get(net="LFNet", reward="face").append(_run(9.0))
    assert len(runs[{"net": "LFNet", "reward": "face"}]) == 2
