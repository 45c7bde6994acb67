"""Fields, view, grids and head steps derived from NAO (hri_workbench.gaze.geometry)."""

from __future__ import annotations

import numpy as np

from hri_workbench.gaze import geometry as geo


def test_nao_geometry_is_what_the_module_says():
    # 180° of yaw are [-1, 1]; the camera's 60.9° × 47.6°; head steps of 0.15 and 0.10 rad
    np.testing.assert_allclose(geo.VIEW_HALF * 2 * 90, [60.9, 47.6])
    np.testing.assert_allclose(np.radians(geo.STEP * 90), [0.15, 0.10])
    centres = geo.cell_centres(np.array([0.2, -0.1]))
    k, l = geo.view_cells(centres, np.array([0.2, -0.1]))  # noqa: E741
    np.testing.assert_array_equal(k, np.arange(7)[:, None].repeat(5, 1))
    np.testing.assert_array_equal(l, np.arange(5)[None, :].repeat(7, 0))
    assert centres[0, 0, 0] < centres[6, 0, 0] and centres[0, 0, 1] > centres[0, 4, 1]


def test_action_towards_takes_the_larger_offset_and_stays_within_half_a_step():
    theta = np.zeros((4, 2))
    target = np.array([[0.5, 0.1], [0.0, -0.5], [0.4 * geo.STEP[0], 0.0], [-0.3, 0.15]])
    assert geo.action_towards(theta, target).tolist() == [3, 4, 0, 1]


def test_audio_columns_cover_the_reach_and_have_their_centres():
    centres = geo.audio_column_centres(7)
    k, inside = geo.audio_columns(centres, 7)
    assert k.tolist() == list(range(7)) and inside.all()
    assert geo.audio_columns(np.array([-1.3, 1.3]), 7)[1].tolist() == [False, False]
