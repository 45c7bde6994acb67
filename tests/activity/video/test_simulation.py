"""Staging synthetic sequences (hri_workbench.activity.video.simulation): the choreography."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hri_workbench.activity import labels as lab
from hri_workbench.activity.labels import ACTIVITIES, pose_bin
from hri_workbench.activity.video.camera import camera_centre
from hri_workbench.activity.video.sequence import ActivitySequence


def _speeds(seq):
    """(T-1, P) ground speeds between consecutive frames; NaN where absent in either frame."""
    return np.linalg.norm(np.diff(seq.position, axis=0), axis=-1) * seq.fps


def _columns(seq, activity):
    k = ACTIVITIES[seq.dataset].index(activity)
    return np.flatnonzero((seq.activity == k).any(axis=0))


def _circular_spread(angles):
    """Largest angular distance of angles to their circular mean."""
    mean = np.angle(np.exp(1j * angles).mean())
    return np.abs(lab.wrap_angle(angles - mean)).max(), mean


def test_the_same_seed_gives_the_same_sequence(sim):
    a, b, c = sim("A", seed=5), sim("A", seed=5), sim("A", seed=6)
    for f in dataclasses.fields(ActivitySequence):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            np.testing.assert_array_equal(x, y, err_msg=f.name)
    assert a.name == b.name == "A-5"
    assert a.position.shape != c.position.shape or not np.allclose(
        np.nan_to_num(a.position), np.nan_to_num(c.position)
    )


def test_bad_arguments_are_named(sim):
    with pytest.raises(ValueError, match="dataset must be one of"):
        sim("C")
    with pytest.raises(ValueError, match=r"n_frames must be an integer in \[2, inf\), got 1"):
        sim("A", n_frames=1)
    with pytest.raises(ValueError, match=r"fps must be a real number in \(0, inf\)"):
        sim("A", fps=0.0)
    with pytest.raises(ValueError, match=r"n_people\[1\] must be an integer in \[3, inf\)"):
        sim("B", n_people=(3, 2))
    with pytest.raises(ValueError, match=r"n_groups\[1\] must be an integer in \[1, 5\]"):
        sim("A", n_groups=(1, 6))
    with pytest.raises(ValueError, match="activities must be names of"):
        sim("A", activities=["chasing"])
    with pytest.raises(ValueError, match="cannot follow"):
        sim("B", activities=["dismissal", "talking"])


def test_dataset_a_groups_have_different_activities_and_b_one_group(sim):
    for seed in range(4):
        a = sim("A", seed=seed, n_groups=(2, 3))
        acts = {g: set(a.activity[a.group == g].tolist()) for g in np.unique(a.group[a.present])}
        assert 2 <= len(acts) <= 3 and all(len(v) == 1 for v in acts.values())
        assert len(set().union(*acts.values())) == len(acts)  # drawn without replacement
        b = sim("B", seed=seed)
        assert set(np.unique(b.group[b.present]).tolist()) == {0}
        assert 3 <= b.n_people <= 6


@pytest.mark.parametrize(("dataset", "seed"), [("A", 0), ("A", 1), ("B", 2)])
def test_queueing_people_stand_in_a_line_facing_the_same_way(sim, dataset, seed):
    seq = sim(dataset, seed=seed, activities=["queueing"], n_people=(4, 5))
    cols = _columns(seq, "queueing")
    assert len(cols) >= 4
    all_gaps = []
    for t in range(0, seq.n_frames, 5):
        xy, h = seq.position[t, cols], seq.heading[t, cols]
        spread, mean = _circular_spread(h)
        assert spread < 0.3, (t, h)
        centred = xy - xy.mean(0)
        _, sv, vt = np.linalg.svd(centred, full_matrices=False)
        assert sv[1] / np.sqrt(len(cols)) < 0.1, (t, xy)  # nearly collinear
        axis = vt[0]
        assert abs(axis @ [np.cos(mean), np.sin(mean)]) > 0.95  # facing along the line
        gaps = np.diff(np.sort(centred @ axis))
        # 0.6-1.0 m apart, up to 0.6 m more while a shuffle forward runs down the queue
        assert ((gaps > 0.5) & (gaps < 1.65)).all(), gaps
        all_gaps.append(gaps)
    assert 0.6 <= np.median(all_gaps) <= 1.0


@pytest.mark.parametrize(("dataset", "seed"), [("A", 3), ("B", 4)])
def test_talking_people_face_the_centre_of_their_group(sim, dataset, seed):
    seq = sim(dataset, seed=seed, activities=["talking"], n_people=(3, 5))
    cols = _columns(seq, "talking")
    for t in range(10, seq.n_frames, 5):
        xy, h = seq.position[t, cols], seq.heading[t, cols]
        centre = xy.mean(0)
        to_centre = np.arctan2(centre[1] - xy[:, 1], centre[0] - xy[:, 0])
        assert np.abs(lab.wrap_angle(h - to_centre)).max() < 0.4, t
        assert np.linalg.norm(xy - centre, axis=1).max() < 1.3
    # someone gestures: arm angles vary over time for the speaker(s)
    assert np.nanmax(np.ptp(seq.arms[:, cols], axis=0)) > 0.3


def test_moving_activities_move_and_static_ones_mostly_do_not(sim):
    moving, static = [], []
    for seed in range(3):
        seq = sim("A", seed=seed, activities=["crossing", "walking", "waiting"])
        sp = _speeds(seq)
        for name, out in (("crossing", moving), ("walking", moving), ("waiting", static)):
            out.append(sp[:, _columns(seq, name)].ravel())
        # crossing is along the image's horizontal: headings near ±x
        cross = _columns(seq, "crossing")
        h = seq.heading[:, cross]
        h = h[np.isfinite(h)]
        assert (np.abs(np.cos(h)) > 0.8).mean() > 0.9
    for seed in range(2):
        seq = sim("A", seed=seed, activities=["queueing", "talking"])
        static.append(_speeds(seq).ravel())
    moving, static = np.concatenate(moving), np.concatenate(static)
    moving, static = moving[np.isfinite(moving)], static[np.isfinite(static)]
    assert np.median(moving) > 0.9
    assert np.median(static) < 0.1 and np.quantile(static, 0.9) < 0.5


def test_dataset_b_motions(sim):
    chase = sim("B", seed=0, activities=["chasing"], n_people=(3, 4))
    walk = sim("B", seed=0, activities=["walking together"], n_people=(3, 4))
    gather = sim("B", seed=0, activities=["gathering"], n_people=(4, 5))
    dismiss = sim("B", seed=0, activities=["dismissal"], n_people=(4, 5))
    v_chase = np.nanmedian(_speeds(chase)[10:])
    v_walk = np.nanmedian(_speeds(walk)[10:])
    assert v_chase > 2.0 and 0.8 < v_walk < 1.5
    # walking together: side by side, the same direction
    for t in range(15, walk.n_frames, 5):
        spread, _ = _circular_spread(walk.heading[t])
        assert spread < 0.5
        d = np.linalg.norm(walk.position[t, :, None] - walk.position[t, None], axis=-1)
        assert d[np.triu_indices(walk.n_people, 1)].max() < 3.0

    # gathering converges, dismissal disperses (mean distance to the centroid)
    def spread_of(seq, t):
        xy = seq.position[t][seq.present[t]]
        return np.linalg.norm(xy - xy.mean(0), axis=1).mean()

    assert spread_of(gather, gather.n_frames - 1) < 0.5 * spread_of(gather, 0)
    assert spread_of(dismiss, 50) > 2.0 * spread_of(dismiss, 0)


@pytest.mark.parametrize(
    ("first", "then"),
    [("talking", "dismissal"), ("gathering", "talking"), ("walking together", "chasing")],
)
def test_a_change_of_activity_happens_once_and_people_walk_into_it(sim, first, then):
    seq = sim("B", seed=7, n_frames=80, activities=[first, then])
    per_frame = [np.unique(a[a >= 0]) for a in seq.activity]
    assert all(len(u) <= 1 for u in per_frame)  # one activity per frame
    labels = [int(u[0]) for u in per_frame if len(u)]
    assert [ACTIVITIES["B"][k] for k in dict.fromkeys(labels)] == [first, then]
    assert np.count_nonzero(np.diff(labels)) == 1
    cut = labels.index(ACTIVITIES["B"].index(then))
    assert 0.35 * 80 - 1 <= cut <= 0.65 * 80
    # nobody teleports at the change: the people go on from where they stand
    step = np.linalg.norm(seq.position[cut] - seq.position[cut - 1], axis=-1)
    assert np.nanmax(step) <= 4.0 / seq.fps + 1e-9  # the top speed of any activity


def test_walking_animation_and_poses_follow_the_motion(sim):
    seq = sim("A", seed=1, activities=["crossing", "waiting"])
    sp = _speeds(seq)  # sp[t]: from frame t to t + 1
    # the gait follows the speed of the last two steps
    walking = (sp[1:] > 1.0) & (sp[:-1] > 1.0)
    standing = (sp[1:] < 0.05) & (sp[:-1] < 0.05)
    stride = seq.stride[2:]
    assert walking.sum() > 50 and standing.sum() > 50
    assert (stride[walking] > 0.7).all() and (stride[standing] == 0).all()
    dphase = np.diff(seq.walk_phase, axis=0)[1:]
    assert (dphase[walking] > 0.2).all() and (np.abs(dphase[standing]) < 0.2).all()
    # the pose label is the heading relative to the camera's line of sight
    C = camera_centre(seq.camera)
    yaw = np.arctan2(seq.position[..., 1] - C[1], seq.position[..., 0] - C[0])
    pres = seq.present
    np.testing.assert_array_equal(seq.pose[pres], pose_bin(seq.heading[pres], yaw[pres]))
