"""The procedural pose set and eq. (A.1)'s distance (hri_workbench.gaze.poses)."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.gaze.poses import distance_matrix, make_pose_set, pose_distance


def test_pose_distance_is_eq_a1():
    a = np.zeros((3, 2))
    b = np.array([[3.0, 4.0], [0.0, 1.0], [100.0, 0.0]])
    # the third landmark is hidden in b: the mean of 5 and 1 over the two shared ones
    assert pose_distance(a, [1, 1, 1], b, [1, 1, 0]) == pytest.approx(3.0)
    assert pose_distance(a, [1, 0, 0], b, [0, 1, 1]) == np.inf
    _, d = distance_matrix(50, 1)
    assert d.shape == (50, 50) and np.allclose(np.diag(d), 0) and np.allclose(d, d.T)
    assert len(make_pose_set(10, 0)) == 10


def test_the_pose_set_is_seeded_and_standardised():
    a, b, c = make_pose_set(200, 3), make_pose_set(200, 3), make_pose_set(200, 4)
    np.testing.assert_array_equal(a.coords, b.coords)
    assert not np.array_equal(a.coords, c.coords)
    nose = a.coords[:, 0][a.visible[:, 0]]
    np.testing.assert_array_equal(nose, 0.0)  # the nose at the origin
    assert (a.coords[~a.visible] == 0).all()  # absent landmarks at (0, 0)
