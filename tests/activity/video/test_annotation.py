"""Boxes, poses and tracks seen by the camera (hri_workbench.activity.video.annotation)."""

from __future__ import annotations

import numpy as np

from hri_workbench.activity.video.annotation import annotate, reproject, sphere_extents
from hri_workbench.activity.video.camera import camera_centre, make_camera, project
from hri_workbench.activity.video.kinematics import body_landmarks


def test_a_spheres_extent_is_that_of_its_outline():
    cam = make_camera()
    C = camera_centre(cam)
    centre, r = np.array([0.7, 5.0, 1.0]), 0.3
    ext, ahead = sphere_extents(cam, centre, r)
    assert ahead
    # points of the sphere's surface project inside the extent, and touch each of its sides
    rng = np.random.default_rng(0)
    d = rng.normal(size=(200_000, 3))
    surface = centre + r * d / np.linalg.norm(d, axis=1, keepdims=True)
    uv, _ = project(cam, surface)
    np.testing.assert_array_less(ext[:2] - 1e-6, uv.min(0))
    np.testing.assert_array_less(uv.max(0), ext[2:] + 1e-6)
    np.testing.assert_allclose(np.r_[uv.min(0), uv.max(0)], ext, atol=0.05)
    # a sphere around the camera is not in front of it
    assert not sphere_extents(cam, C + np.array([0.0, 0.05, 0.0]), 0.1)[1]


def test_boxes_contain_the_landmarks_of_visible_people_and_are_nan_out_of_view(sim):
    seq = sim("A", seed=2, activities=["crossing", "talking"])
    uv, _ = project(seq.camera, body_landmarks(seq))
    W, H = seq.camera["size"]
    inside = (uv[..., 0] >= 0) & (uv[..., 0] <= W) & (uv[..., 1] >= 0) & (uv[..., 1] <= H)
    box = seq.boxes[:, :, None, :]
    contained = (
        (uv[..., 0] >= box[..., 0] - 1e-6) & (uv[..., 0] <= box[..., 2] + 1e-6)
        & (uv[..., 1] >= box[..., 1] - 1e-6) & (uv[..., 1] <= box[..., 3] + 1e-6)
    )  # fmt: skip
    view = seq.in_view
    assert view.sum() > 50
    assert contained[view][inside[view]].all()
    # the landmarks of a person wholly out of the image: no box
    out = seq.present & ~inside.any(-1)
    assert out.sum() > 5  # the crossing group walks in from beyond the image's sides
    assert np.isnan(seq.boxes[out]).all()
    assert np.isnan(seq.boxes[~seq.present]).all()


def test_reprojecting_to_another_size_scales_boxes_and_tracks(sim):
    seq = sim("B", seed=3, n_frames=20)
    small = reproject(seq, size=(160, 120))
    assert tuple(small.camera["size"]) == (160, 120)
    both = seq.in_view & small.in_view
    assert both.any()
    # inside both images (unclipped) the boxes halve, but for their half-pixel margin
    inside = both & (seq.boxes[..., :2] > 1).all(-1) & (seq.boxes[..., 2] < 319)
    inside &= seq.boxes[..., 3] < 239
    assert inside.any()
    want = seq.boxes[inside] / 2 + np.array([-0.25, -0.25, 0.25, 0.25])
    np.testing.assert_allclose(small.boxes[inside], want, atol=1e-6)
    np.testing.assert_allclose(small.tracks, seq.tracks / 2, atol=1e-6)
    np.testing.assert_array_equal(small.pose, seq.pose)
    # the same camera changes nothing
    same = reproject(seq)
    np.testing.assert_array_equal(same.boxes, seq.boxes)
    np.testing.assert_array_equal(same.track_visible, seq.track_visible)


def test_people_enter_leave_and_hide_each_others_tracks(sim):
    hidden = []
    entries = exits = 0
    for seed in range(3):
        seq = sim("A", seed=seed, n_frames=150, activities=["talking", "waiting", "crossing"])
        change = np.diff(seq.present.astype(int), axis=0)
        entries += (change == 1).sum()
        exits += (change == -1).sum()
        C = camera_centre(seq.camera)
        dist = np.linalg.norm(seq.position - C[:2], axis=-1)
        for t in range(0, 150, 2):
            view = np.flatnonzero(seq.in_view[t])
            for i in view:
                for j in view[dist[t, view] < dist[t, i] - 0.5]:  # j stands nearer than i
                    x0, y0, x1, y1 = seq.boxes[t, j]
                    w, h = x1 - x0, y1 - y0
                    u, v = seq.tracks[t, i].T
                    # i's points behind j's torso and head (the middle half of j's box)
                    behind = (u > x0 + w / 4) & (u < x1 - w / 4) & (v > y0) & (v < y0 + 0.8 * h)
                    if behind.sum() >= 3:
                        hidden.append(seq.track_visible[t, i][behind].mean())
    assert entries >= 3 and exits >= 3  # the crossing groups walk in and out of the scene
    # about half of a body's points face the camera; those behind someone nearer are hidden
    assert len(hidden) >= 50 and np.mean(hidden) < 0.2


def test_tracks_move_with_the_bodies(sim):
    seq = sim("B", seed=5, activities=["walking together"], n_people=(2, 3))
    # a track point's world position is fixed in its link: track displacement follows the body
    uv, _ = project(seq.camera, body_landmarks(seq))
    for t0 in (20, 40):
        t1 = t0 + 1
        for i in np.flatnonzero(seq.in_view[t0] & seq.in_view[t1]):
            shift = np.nanmean(seq.tracks[t1, i] - seq.tracks[t0, i], axis=0)
            body = uv[t1, i].mean(0) - uv[t0, i].mean(0)
            assert np.linalg.norm(body) > 1.0  # they walk
            np.testing.assert_allclose(shift, body, atol=1.5)
    # most points of a person lie within the person's (unclipped) box
    un = annotate(seq, seq.camera)["unclipped"]
    tr = seq.tracks
    b = un[:, :, None, :]
    within = (tr[..., 0] >= b[..., 0]) & (tr[..., 0] <= b[..., 2]) & (tr[..., 1] >= b[..., 1])
    within &= tr[..., 1] <= b[..., 3]
    assert within[seq.in_view].all()
    # about half of the surface faces the camera
    frac = seq.track_visible[seq.in_view].mean()
    assert 0.25 < frac < 0.65
