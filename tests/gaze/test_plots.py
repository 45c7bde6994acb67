"""The figures of notebook 03 (hri_workbench.gaze.plots)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from hri_workbench.gaze import plots
from hri_workbench.gaze.env import SimulatedGazeEnv
from hri_workbench.gaze.runs import Run, Runs


class _Agent:
    def __init__(self, rewards):
        self.history = pd.DataFrame({"step": [100, 200], "reward": rewards})


def _runs(rows):
    runs = Runs()
    for settings in rows:
        runs.add(
            settings, [Run(_Agent([0.1, 0.3]), 0, 0, None), Run(_Agent([0.3, 0.5]), 0, 0, None)]
        )
    return runs


def test_training_curves_draw_the_mean_of_the_runs_per_network_and_reward():
    nets = ("AudNet", "LFNet")
    fig = plots.training_curves(
        _runs([{"net": n, "reward": r} for r in ("face", "speaker") for n in nets])
    )
    for ax in fig.axes:
        assert [line.get_label() for line in ax.lines] == list(nets)
        np.testing.assert_allclose(ax.lines[0].get_ydata(), [0.2, 0.4])
    plt.close(fig)


def test_landmark_curves_dash_the_faces_only_runs():
    fig = plots.landmark_curves(
        _runs(
            [
                {"net": "LFNet", "reward": "face"},
                {"net": "LFNet", "reward": "face", "landmarks": "face"},
            ]
        )
    )
    assert [line.get_linestyle() for line in fig.axes[0].lines] == ["-", "--"]
    plt.close(fig)


def test_speaker_weight_bars_stack_alpha_times_sigma_on_the_faces():
    fig = plots.speaker_weight_bars({"a": (0.3, 0.5), "b": (0.1, 0.0)}, alpha=2.0)
    heights = [p.get_height() for p in fig.axes[0].patches]
    np.testing.assert_allclose(heights, [0.3, 0.1, 1.0, 0.0])
    plt.close(fig)


def test_record_keeps_the_snapshots_of_an_episode():
    env = SimulatedGazeEnv(n_envs=1, reward="speaker", episode_steps=50, seed=0)
    frames = plots.record(env, None, steps=10, seed=3)
    assert len(frames) == 11 and [f["t"] for f in frames] == list(range(11))
    fig = plots.frame_strip(frames, every=5)
    assert len(fig.axes) == 3
    plt.close(fig)


def test_the_animation_player_needs_no_network():
    env = SimulatedGazeEnv(1, "speaker", seed=0)
    html = plots.animation_html(plots.animate(plots.record(env, None, steps=3, seed=0)))
    assert "font-awesome" not in html and "https://" not in html
    assert 'class="fa' not in html and "▶" in html and "⏸" in html
