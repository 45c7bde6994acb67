"""Algorithm 3's shared pieces (hri_workbench.gaze.motion): A.1's probabilities of moving."""

from __future__ import annotations

import numpy as np

from hri_workbench.gaze.config import PeopleConfig
from hri_workbench.gaze.motion import move_probabilities, signed_uniform


def test_a1_probabilities_of_moving():
    theta = np.array([0.2, 0.1])
    seen = np.array([False, True, True, True, True, True])
    in_view = np.array([False, True, False, False, False, True])
    head = np.array(
        [
            [0.2, 0.1],  # never seen (even where the view is): still
            [0.25, 0.15],  # in view: 95 %
            [0.2, 0.8],  # not in view, within τ = 0.75: 85 %
            [-0.9, 0.1],  # farther than τ: 25 %
            [-1.2, 0.1],  # unreachable (and far): 85 %
            [0.9, 0.1],  # in view wins
        ]
    )
    np.testing.assert_allclose(
        move_probabilities(seen, in_view, head, theta), [0.0, 0.95, 0.85, 0.25, 0.85, 0.95]
    )
    # τ is the simulator's
    assert move_probabilities(seen[3:4], in_view[3:4], head[3:4], theta, tau=1.2)[0] == 0.85
    assert PeopleConfig().tau == 0.75


def test_signed_uniform_avoids_the_middle():
    x = signed_uniform(np.random.default_rng(0), (10_000,))
    assert (np.abs(x) >= 0.5).all() and (np.abs(x) <= 1.0).all()
    assert abs((x > 0).mean() - 0.5) < 0.03
