"""Trajectories and their local descriptors (hri_workbench.activity.features.trajectories)."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.activity.features import trajectories as F

DT = 7
D = F.descriptor_dim(DT)
LAYOUT = F.descriptor_layout(DT)


def zero_motion_fraction(desc):
    # the histogram is square-rooted after L1 normalisation: squares are fractions of the mass
    return (desc[:, LAYOUT["zero_motion"]] ** 2).sum(axis=1)


def hof(desc):
    return (desc[:, LAYOUT["hof"]] ** 2).reshape(-1, *LAYOUT["hof_shape"])


def test_descriptor_layout():
    assert D == 2 * 2 * DT + 4 * 3 * 9 == 136
    assert LAYOUT["shape"] == slice(0, 28)
    assert LAYOUT["hof"] == slice(28, 136)
    assert len(LAYOUT["zero_motion"]) == 12
    assert F.descriptor_dim(5) == 20 + 108


def test_moving_and_static_persons_get_different_descriptors(make_sequence):
    seq = make_sequence(
        velocities=((0, 0), (3, 0), (0, -2)), starts=((20, 30), (100, 25), (230, 40))
    )
    t = 20
    static, right, up = F.trajectory_features(seq.tracks, seq.track_visible, t, seq.boxes[t])
    assert len(static) == len(right) == len(up) == 30  # the boxes do not overlap
    assert static.shape[1] == D
    # static points: all the motion mass is in the zero-motion bin and there is no shape
    np.testing.assert_allclose(zero_motion_fraction(static), 1.0, atol=1e-6)
    np.testing.assert_array_equal(static[:, LAYOUT["shape"]], 0.0)
    # a person moving right at 3 px/frame (0.03 box heights): direction bin 0, constant shape
    np.testing.assert_allclose(zero_motion_fraction(right), 0.0, atol=1e-6)
    np.testing.assert_allclose(hof(right)[..., 0].sum(axis=(1, 2)), 1.0, atol=1e-5)
    shape = right[:, LAYOUT["shape"]].reshape(-1, 2 * DT, 2)
    np.testing.assert_allclose(shape[..., 0], 1 / (2 * DT), atol=1e-6)
    np.testing.assert_allclose(shape[..., 1], 0.0, atol=1e-6)
    # moving up (image y decreasing): bin 6
    np.testing.assert_allclose(hof(up)[..., 6].sum(axis=(1, 2)), 1.0, atol=1e-5)
    assert np.abs(static.mean(0) - right.mean(0)).max() > 0.1


def test_spatial_cell_is_the_quadrant_crossed_at_t(make_sequence):
    seq = make_sequence(velocities=((3, 0),), starts=((50, 30),))
    t = 20
    (desc,) = F.trajectory_features(seq.tracks, seq.track_visible, t, seq.boxes[t])
    box = seq.boxes[t, 0]
    pts = seq.tracks[t, 0]
    col = (pts[:, 0] >= (box[0] + box[2]) / 2).astype(int)
    row = (pts[:, 1] >= (box[1] + box[3]) / 2).astype(int)
    mass_per_cell = hof(desc).sum(axis=(2, 3))  # (n, 4)
    np.testing.assert_array_equal(mass_per_cell.argmax(1), 2 * row + col)
    np.testing.assert_allclose(mass_per_cell.max(1), 1.0, atol=1e-5)
    # the three temporal cells share the mass equally (constant speed)
    np.testing.assert_allclose(hof(desc).sum(axis=(1, 3)), 1 / 3, atol=1e-5)


def test_descriptors_do_not_depend_on_the_image_scale(make_sequence):
    seq = make_sequence(velocities=((3, 1),), starts=((50, 30),))
    t = 20
    (a,) = F.trajectory_features(seq.tracks, seq.track_visible, t, seq.boxes[t])
    (b,) = F.trajectory_features(2 * seq.tracks, seq.track_visible, t, 2 * seq.boxes[t])
    np.testing.assert_allclose(a, b, atol=1e-6)


def test_trajectories_are_kept_only_when_they_cross_the_box_at_t():
    t, n_frames = 10, 25
    box = np.array([[100.0, 100.0, 140.0, 180.0]])
    k = np.arange(n_frames)[:, None]
    tracks = np.zeros((n_frames, 2, 3, 2))
    tracks[:, 0, 0] = np.hstack([120 + 0 * k, 140 + 0 * k])  # static inside the box: kept
    tracks[:, 0, 1] = np.hstack([120 + 10 * (k - 3), 140 + 0 * k])  # in at t-Δt, out at t
    tracks[:, 0, 2] = np.hstack([40 + 10 * (k - 3), 140 + 0 * k])  # out at t-Δt, in at t: kept
    tracks[:, 1, 0] = np.hstack([110 + 0 * k, 110 + 0 * k])  # another person's point, inside
    tracks[:, 1, 1] = np.hstack([115 + 0 * k, 150 + 0 * k])  # inside but lost at t + 3
    tracks[:, 1, 2] = np.hstack([300 + 0 * k, 150 + 0 * k])  # elsewhere
    visible = np.ones((n_frames, 2, 3), bool)
    visible[t + 3, 1, 1] = False
    visible[t + DT + 1 :, 1, 2] = False  # lost after the window: irrelevant
    tr = F.select_trajectories(tracks, visible, t, box, DT)
    assert tr.points.shape[1:] == (2 * DT + 1, 2)
    np.testing.assert_array_equal(tr.index, [0, 1, 2, 3, 5])  # (person, sample) -> p*S + s
    assert set(tr.index[tr.keep[0]]) == {0, 2, 3}
    (desc,) = F.trajectory_features(tracks, visible, t, box, DT)
    assert len(desc) == 3
    # the kept trajectory that entered the box moves right; the two others are static
    assert sorted(np.round(zero_motion_fraction(desc), 6)) == [0.0, 1.0, 1.0]


def test_windows_leaving_the_sequence(make_sequence):
    seq = make_sequence(n_frames=20)
    for t in (DT - 1, 20 - DT):
        sets = F.trajectory_features(seq.tracks, seq.track_visible, t, seq.boxes[t])
        assert [len(s) for s in sets] == [0, 0, 0]
        held = F.trajectory_features(seq.tracks, seq.track_visible, t, seq.boxes[t], edge="hold")
        assert all(len(s) > 0 for s in held)
    assert all(
        len(s) > 0 for s in F.trajectory_features(seq.tracks, seq.track_visible, DT, seq.boxes[DT])
    )
    with pytest.raises(ValueError, match="edge"):
        F.select_trajectories(seq.tracks, seq.track_visible, 10, seq.boxes[10], edge="wrap")
    with pytest.raises(ValueError, match=r"delta_t must be an integer in \[2, inf\), got 1"):
        F.select_trajectories(seq.tracks, seq.track_visible, 10, seq.boxes[10], delta_t=1)
    with pytest.raises(ValueError, match=r"t must be an integer in \[0, 19\], got 20"):
        F.select_trajectories(seq.tracks, seq.track_visible, 20, seq.boxes[10])
    with pytest.raises(ValueError, match="track_visible"):
        F.select_trajectories(seq.tracks, seq.track_visible[:, :2], 10, seq.boxes[10])


def test_pairwise_sets_are_symmetric_and_depend_on_both_boxes(make_sequence):
    seq = make_sequence(
        velocities=((0, 0), (3, 0), (-3, 0)),
        starts=((20, 30), (100, 25), (260, 40)),
        size=((36, 100), (30, 80), (40, 110)),
    )
    t = 20
    boxes = seq.boxes[t]
    singles = F.trajectory_features(seq.tracks, seq.track_visible, t, boxes)
    sets = F.pairwise_trajectory_features(seq.tracks, seq.track_visible, t, boxes)
    assert sets[0][0] is None and sets[0][1] is sets[1][0]
    # the boxes do not overlap: the pair holds the trajectories of both boxes
    assert [len(sets[0][1]), len(sets[1][2])] == [len(singles[0]) + len(singles[1]), 60]
    # swapping the two boxes gives the same set (union box and mean height are symmetric)
    swapped = F.pairwise_trajectory_features(seq.tracks, seq.track_visible, t, boxes[[1, 0]])
    np.testing.assert_array_equal(swapped[0][1], sets[0][1])
    # also for persons of different heights moving near the zero-motion threshold (a slow
    # step of 0.45 px/frame is 0.0056 heights of the short one, 0.0038 of the tall one)
    slow = make_sequence(
        velocities=((0.45, 0), (0, 0)), starts=((40, 60), (150, 20)), size=((30, 80), (40, 120))
    )
    pair = F.pairwise_trajectory_features(slow.tracks, slow.track_visible, t, slow.boxes[t])
    pair_swapped = F.pairwise_trajectory_features(
        slow.tracks, slow.track_visible, t, slow.boxes[t][[1, 0]]
    )
    np.testing.assert_array_equal(pair[0][1], pair_swapped[1][0])
    # (0, 1) and (0, 2) differ: the second box matters (a static person with a right-moving
    # one, or with a left-moving one)
    h01 = hof(sets[0][1]).sum(axis=(0, 1, 2))
    h02 = hof(sets[0][2]).sum(axis=(0, 1, 2))
    assert h01[0] > 25 and h01[4] < 1e-6 and h02[4] > 25 and h02[0] < 1e-6
    # the grid of the union box: the static person on the left, the moving one on the right
    cells = hof(sets[0][1]).sum(axis=(2,))  # (n, 4, 9)
    left = cells[:, [0, 2]].sum(axis=1)
    right = cells[:, [1, 3]].sum(axis=1)
    assert left[:, 8].sum() > 25 and right[:, 0].sum() > 25
    assert left[:, 0].sum() < 1e-6 and right[:, 8].sum() < 1e-6
