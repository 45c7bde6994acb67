"""The sequence format (hri_workbench.activity.video.sequence): the contract, its checks, A′."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hri_workbench.activity.labels import ACTIVITIES, POSES
from hri_workbench.activity.video.sequence import dominant_sequence, select_frames


@pytest.mark.parametrize("dataset", ["A", "A'", "B"])
def test_shapes_and_dtypes_follow_the_contract(sim, dataset):
    seq = sim(dataset, seed=3, n_points=24)
    assert seq.validate() is seq
    T, P = seq.n_frames, seq.n_people
    assert T == 60 and seq.frames is None
    assert seq.boxes.shape == (T, P, 4) and seq.boxes.dtype == np.float64
    assert seq.activity.shape == (T, P) and np.issubdtype(seq.activity.dtype, np.integer)
    assert seq.pose.shape == (T, P) and np.issubdtype(seq.pose.dtype, np.integer)
    assert seq.position.shape == (T, P, 2) and seq.heading.shape == (T, P)
    assert seq.tracks.shape == (T, P, 24, 2) and seq.track_visible.shape == (T, P, 24)
    assert seq.track_visible.dtype == np.bool_ and seq.annotated.dtype == np.bool_
    assert seq.group.shape == (T, P) and np.issubdtype(seq.group.dtype, np.integer)
    assert seq.camera["K"].shape == (3, 3) and seq.camera["R"].shape == (3, 3)
    assert seq.camera["t"].shape == (3,) and tuple(seq.camera["size"]) == (320, 240)
    assert seq.activity.max() < len(ACTIVITIES[dataset]) and seq.activity.min() >= -1
    assert seq.pose.max() < len(POSES)
    assert seq.labels == ACTIVITIES[dataset]
    # tracks: NaN when absent, visible only inside the image
    assert np.isnan(seq.tracks[~seq.present]).all()
    u, v = seq.tracks[..., 0], seq.tracks[..., 1]
    vis = seq.track_visible
    assert (u[vis] >= 0).all() and (u[vis] < 320).all() and (v[vis] >= 0).all()
    assert (v[vis] < 240).all()
    assert vis.any()


def test_a_broken_sequence_raises_a_clear_error(sim):
    seq = sim("B", seed=1, n_frames=20)
    with pytest.raises(ValueError, match=r"boxes must have shape \(20, \d+, 4\)"):
        dataclasses.replace(seq, boxes=seq.boxes[:, :, :3]).validate()
    with pytest.raises(ValueError, match="activity must be integer"):
        dataclasses.replace(seq, activity=seq.activity.astype(float)).validate()
    with pytest.raises(ValueError, match="track_visible must be bool"):
        dataclasses.replace(seq, track_visible=seq.track_visible.astype(np.uint8)).validate()
    pos = seq.position.copy()
    pos[3, 0] = np.nan
    with pytest.raises(ValueError, match=r"position disagrees .* person 0 .* frame 3"):
        dataclasses.replace(seq, position=pos).validate()
    with pytest.raises(ValueError, match="frames must have shape"):
        dataclasses.replace(seq, frames=np.zeros((20, 10, 10, 3), np.uint8)).validate()
    act = seq.activity.copy()
    act[act >= 0] = 6
    with pytest.raises(ValueError, match="activity must be in"):
        dataclasses.replace(seq, activity=act).validate()
    cam = dict(seq.camera, R=np.eye(3) * 2)
    with pytest.raises(ValueError, match="not a rotation"):
        dataclasses.replace(seq, camera=cam).validate()
    boxes = seq.boxes.copy()
    t, i = np.argwhere(seq.in_view)[0]
    boxes[t, i, 2] = 400.0
    with pytest.raises(ValueError, match="boxes must lie in the 320 × 240 image"):
        dataclasses.replace(seq, boxes=boxes).validate()


def test_annotated_frames_every_10th_in_a_and_every_3rd_in_a_prime_and_b(sim):
    assert np.flatnonzero(sim("A", seed=2).annotated).tolist() == list(range(0, 60, 10))
    assert np.flatnonzero(sim("A'", seed=2).annotated).tolist() == list(range(0, 60, 3))
    assert np.flatnonzero(sim("B", seed=2).annotated).tolist() == list(range(0, 60, 3))


def test_a_prime_shares_a_and_labels_everyone_with_the_largest_group(sim):
    a = sim("A", seed=0, activities=["talking", "queueing"], n_people=(2, 5))
    ap = dominant_sequence(a)
    assert ap.dataset == "A'" and ap.name == "A'-0"
    np.testing.assert_array_equal(ap.boxes, a.boxes)
    np.testing.assert_array_equal(ap.tracks, a.tracks)
    groups = np.unique(a.group[a.present])
    assert len(groups) == 2
    activity_of = {g: int(a.activity[a.group == g][0]) for g in groups}
    assert sorted(activity_of.values()) == [2, 4]  # queueing, talking
    for t in range(a.n_frames):
        view = a.in_view[t]
        counts = {g: int((a.group[t][view] == g).sum()) for g in groups}
        best = max(groups, key=lambda g: (counts[g], -activity_of[g]))
        assert (ap.activity[t][a.present[t]] == activity_of[best]).all(), t
    # A' of the simulator is the same relabelling of the same videos
    np.testing.assert_array_equal(sim("A'", seed=0).activity, dominant_sequence(sim("A")).activity)
    with pytest.raises(ValueError, match="every must be an integer in"):
        dominant_sequence(a, every=0)
    with pytest.raises(ValueError, match="needs a dataset 'A' sequence"):
        dominant_sequence(ap)


def test_select_frames_keeps_the_chosen_frames_of_every_per_frame_field(sim):
    seq = sim("B", seed=4, n_frames=20)
    part = select_frames(seq, [3, 7, 19])
    assert part.n_frames == 3 and part.validate() is part
    for name in ("boxes", "activity", "pose", "tracks", "track_visible", "annotated", "arms"):
        np.testing.assert_array_equal(getattr(part, name), getattr(seq, name)[[3, 7, 19]])
    np.testing.assert_array_equal(part.body, seq.body)  # per-person fields stay whole
    with pytest.raises(ValueError, match=r"frames must be indices in 0\.\.19"):
        select_frames(seq, [5, 20])
