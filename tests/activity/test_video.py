"""Synthetic collective-activity videos (hri_workbench.activity.video, .labels) — thesis §2.7."""

from __future__ import annotations

import dataclasses

import numpy as np
import pybullet as p
import pytest

from hri_workbench.activity import labels as lab
from hri_workbench.activity import video as vid
from hri_workbench.activity.labels import ACTIVITIES, POSES, dominant_labels, pose_bin
from hri_workbench.data.humanoid import Humanoid

T = 60  # frames of the simulated test sequences (6 s at 10 fps)


@pytest.fixture(scope="module")
def client():
    cid = p.connect(p.DIRECT)
    yield cid
    p.disconnect(cid)


def _sim(dataset, seed=0, n_frames=T, **kw):
    return vid.simulate(dataset, n_frames, seed=seed, **kw)


def _speeds(seq):
    """(T-1, P) ground speeds between consecutive frames where the person is present in both."""
    d = np.linalg.norm(np.diff(seq.position, axis=0), axis=-1) * seq.fps
    return d  # NaN where absent in either frame


def _columns(seq, activity):
    k = ACTIVITIES[seq.dataset].index(activity)
    return np.flatnonzero((seq.activity == k).any(axis=0))


def _circular_spread(angles):
    """Largest angular distance of angles to their circular mean."""
    mean = np.angle(np.exp(1j * angles).mean())
    return np.abs(lab.wrap_angle(angles - mean)).max(), mean


# ------------------------------------------------------------------------------------------
# labels


def test_pose_bin_sectors_and_wrapping():
    c = np.pi / 2  # camera looking along +y: image right is +x
    assert pose_bin(-np.pi / 2, c) == POSES.index("front")  # facing the camera
    assert pose_bin(np.pi / 2, c) == POSES.index("back")
    assert pose_bin(0.0, c) == POSES.index("right")  # facing the image's right
    assert pose_bin(np.pi, c) == POSES.index("left")
    assert pose_bin(-np.pi / 4, c) == POSES.index("front-right")
    assert pose_bin(-3 * np.pi / 4, c) == POSES.index("front-left")
    assert pose_bin(3 * np.pi / 4, c) == POSES.index("back-left")
    assert pose_bin(np.pi / 4, c) == POSES.index("back-right")
    # 'front' wraps across ±π when the camera looks along +x
    for h in (np.pi - 0.01, -np.pi + 0.01, np.pi, -np.pi, 3 * np.pi):
        assert pose_bin(h, 0.0) == POSES.index("front"), h
    # sectors are ±22.5° wide about their centres
    centres = lab.pose_heading(np.arange(8), c)
    assert (pose_bin(centres + np.radians(22.0), c) == np.arange(8)).all()
    assert (pose_bin(centres - np.radians(22.0), c) == np.arange(8)).all()
    assert (pose_bin(centres + np.radians(23.0), c) == (np.arange(8) - 1) % 8).all()
    assert (pose_bin(centres - np.radians(23.0), c) == (np.arange(8) + 1) % 8).all()
    # vectorised, with broadcasting and NaN -> -1
    out = pose_bin(np.array([[0.0, np.nan]]), np.array([np.pi / 2, np.pi / 2]))
    assert out.shape == (1, 2) and out.tolist() == [[0, -1]]
    # the convention of the pairwise descriptors: pose_heading inverts pose_bin from the camera
    from hri_workbench.activity import pairwise

    cam = vid.make_camera(yaw_deg=80.0)
    pos = np.array([[1.5, 6.0], [-2.0, 4.0], [0.3, 9.0]])
    q = np.array([1, 4, 6])
    heading = pairwise.pose_heading(q, cam, pos)
    C = vid._camera_centre(cam)
    yaw = np.arctan2(pos[:, 1] - C[1], pos[:, 0] - C[0])
    assert (pose_bin(heading, yaw) == q).all()


def test_dominant_labels_gives_everyone_the_largest_groups_activity():
    # frame 0: group 0 (3 people, walking) and group 1 (2 people, crossing)
    # frame 1: a tie of two groups of 2 (talking 4 and waiting 1): the lower index wins
    # frame 2: person 4 absent; person 3 alone in group 7 against a singleton (group -1)
    activity = np.array(
        [
            [3, 3, 3, 0, 0],
            [4, 4, 1, 1, -1],
            [2, -1, -1, 4, -1],
            [-1, -1, -1, -1, -1],
        ]
    )
    group = np.array(
        [
            [0, 0, 0, 1, 1],
            [0, 0, 1, 1, 5],
            [-1, 0, 0, 7, 0],
            [0, 0, 0, 0, 0],
        ]
    )
    out = dominant_labels(activity, group)
    assert out.tolist() == [
        [3, 3, 3, 3, 3],
        [1, 1, 1, 1, -1],
        [2, -1, -1, 2, -1],
        [-1, -1, -1, -1, -1],
    ]
    with pytest.raises(ValueError, match="group"):
        dominant_labels(activity, group[:, :3])


# ------------------------------------------------------------------------------------------
# the data format


@pytest.mark.parametrize("dataset", ["A", "A'", "B"])
def test_shapes_and_dtypes_follow_the_contract(dataset):
    seq = _sim(dataset, seed=3, n_points=24)
    assert seq.validate() is seq
    P = seq.n_people
    assert seq.frames is None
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
    # tracks: NaN when absent, visible only inside the image
    assert np.isnan(seq.tracks[~seq.present]).all()
    u, v = seq.tracks[..., 0], seq.tracks[..., 1]
    vis = seq.track_visible
    assert (u[vis] >= 0).all() and (u[vis] < 320).all() and (v[vis] >= 0).all()
    assert (v[vis] < 240).all()
    assert vis.any()


def test_a_broken_sequence_raises_a_clear_error():
    seq = _sim("B", seed=1, n_frames=20)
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


def test_the_same_seed_gives_the_same_sequence():
    a, b, c = _sim("A", seed=5), _sim("A", seed=5), _sim("A", seed=6)
    for f in dataclasses.fields(vid.ActivitySequence):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            np.testing.assert_array_equal(x, y, err_msg=f.name)
    assert a.name == b.name
    assert a.position.shape != c.position.shape or not np.allclose(
        np.nan_to_num(a.position), np.nan_to_num(c.position)
    )


def test_annotated_frames_every_10th_in_a_and_every_3rd_in_a_prime_and_b():
    assert np.flatnonzero(_sim("A", seed=2).annotated).tolist() == list(range(0, T, 10))
    assert np.flatnonzero(_sim("A'", seed=2).annotated).tolist() == list(range(0, T, 3))
    assert np.flatnonzero(_sim("B", seed=2).annotated).tolist() == list(range(0, T, 3))


def test_a_prime_shares_a_and_labels_everyone_with_the_largest_group():
    a = _sim("A", seed=0, activities=["talking", "queueing"], n_people=(2, 5))
    ap = vid.dominant_sequence(a)
    assert ap.dataset == "A'"
    np.testing.assert_array_equal(ap.boxes, a.boxes)
    np.testing.assert_array_equal(ap.tracks, a.tracks)
    groups = np.unique(a.group[a.present])
    assert len(groups) == 2
    activity_of = {g: int(a.activity[a.group == g][0]) for g in groups}
    assert sorted(activity_of.values()) == [2, 4]  # queueing, talking
    for t in range(T):
        view = a.in_view[t]
        counts = {g: int((a.group[t][view] == g).sum()) for g in groups}
        best = max(groups, key=lambda g: (counts[g], -activity_of[g]))
        assert (ap.activity[t][a.present[t]] == activity_of[best]).all(), t


# ------------------------------------------------------------------------------------------
# choreography


@pytest.mark.parametrize(("dataset", "seed"), [("A", 0), ("A", 1), ("B", 2)])
def test_queueing_people_stand_in_a_line_facing_the_same_way(dataset, seed):
    seq = _sim(dataset, seed=seed, activities=["queueing"], n_people=(4, 5))
    cols = _columns(seq, "queueing")
    assert len(cols) >= 4
    all_gaps = []
    for t in range(0, T, 5):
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
def test_talking_people_face_the_centre_of_their_group(dataset, seed):
    seq = _sim(dataset, seed=seed, activities=["talking"], n_people=(3, 5))
    cols = _columns(seq, "talking")
    for t in range(10, T, 5):
        xy, h = seq.position[t, cols], seq.heading[t, cols]
        centre = xy.mean(0)
        to_centre = np.arctan2(centre[1] - xy[:, 1], centre[0] - xy[:, 0])
        assert np.abs(lab.wrap_angle(h - to_centre)).max() < 0.4, t
        assert np.linalg.norm(xy - centre, axis=1).max() < 1.3
    # someone gestures: arm angles vary over time for the speaker(s)
    assert np.nanmax(np.ptp(seq.arms[:, cols], axis=0)) > 0.3


def test_moving_activities_move_and_static_ones_mostly_do_not():
    moving, static = [], []
    for seed in range(3):
        seq = _sim("A", seed=seed, activities=["crossing", "walking", "waiting"])
        sp = _speeds(seq)
        for name, out in (("crossing", moving), ("walking", moving), ("waiting", static)):
            out.append(sp[:, _columns(seq, name)].ravel())
        # crossing is along the image's horizontal: headings near ±x
        cross = _columns(seq, "crossing")
        h = seq.heading[:, cross]
        h = h[np.isfinite(h)]
        assert (np.abs(np.cos(h)) > 0.8).mean() > 0.9
    for seed in range(2):
        seq = _sim("A", seed=seed, activities=["queueing", "talking"])
        static.append(_speeds(seq).ravel())
    moving, static = np.concatenate(moving), np.concatenate(static)
    moving, static = moving[np.isfinite(moving)], static[np.isfinite(static)]
    assert np.median(moving) > 0.9
    assert np.median(static) < 0.1 and np.quantile(static, 0.9) < 0.5


def test_dataset_b_motions():
    chase = _sim("B", seed=0, activities=["chasing"], n_people=(3, 4))
    walk = _sim("B", seed=0, activities=["walking together"], n_people=(3, 4))
    gather = _sim("B", seed=0, activities=["gathering"], n_people=(4, 5))
    dismiss = _sim("B", seed=0, activities=["dismissal"], n_people=(4, 5))
    v_chase = np.nanmedian(_speeds(chase)[10:])
    v_walk = np.nanmedian(_speeds(walk)[10:])
    assert v_chase > 2.0 and 0.8 < v_walk < 1.5
    # walking together: side by side, the same direction
    for t in range(15, T, 5):
        spread, _ = _circular_spread(walk.heading[t])
        assert spread < 0.5
        d = np.linalg.norm(walk.position[t, :, None] - walk.position[t, None], axis=-1)
        assert d[np.triu_indices(walk.n_people, 1)].max() < 3.0

    # gathering converges, dismissal disperses (mean distance to the centroid)
    def spread_of(seq, t):
        xy = seq.position[t][seq.present[t]]
        return np.linalg.norm(xy - xy.mean(0), axis=1).mean()

    assert spread_of(gather, T - 1) < 0.5 * spread_of(gather, 0)
    assert spread_of(dismiss, 50) > 2.0 * spread_of(dismiss, 0)
    # one activity per frame; a change of activity happens once at most
    seq = _sim("B", seed=7, activities=["talking", "dismissal"])
    per_frame = [np.unique(a[a >= 0]) for a in seq.activity]
    assert all(len(u) <= 1 for u in per_frame)
    labels = [int(u[0]) for u in per_frame if len(u)]
    assert len(set(labels)) == 2 and np.count_nonzero(np.diff(labels)) == 1
    with pytest.raises(ValueError, match="cannot follow"):
        _sim("B", activities=["dismissal", "talking"])


def test_walking_animation_and_poses_follow_the_motion():
    seq = _sim("A", seed=1, activities=["crossing", "waiting"])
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
    C = vid._camera_centre(seq.camera)
    yaw = np.arctan2(seq.position[..., 1] - C[1], seq.position[..., 0] - C[0])
    pres = seq.present
    np.testing.assert_array_equal(seq.pose[pres], pose_bin(seq.heading[pres], yaw[pres]))


# ------------------------------------------------------------------------------------------
# projection: kinematics, boxes, tracks


def test_numpy_kinematics_match_pybullet(client):
    rng = np.random.default_rng(0)
    h = Humanoid(client, height=1.63, build=1.1, seed=1)
    for _ in range(4):
        x, y, hd, ph, hy, st = rng.uniform([-3, 2, -4, 0, -1.6, 0], [3, 8, 4, 7, 1.6, 1.4])
        arms = rng.uniform(-1.0, 3.0, 6)
        h.set_pose(x, y, hd, walk_phase=ph, arms=arms, head_yaw=hy, stride=st)
        pos, rot = vid.body_frames(1.63, 1.1, x, y, hd, ph, st, arms, hy)
        states = p.getLinkStates(h.body_id, list(range(17)), computeForwardKinematics=True,
                                 physicsClientId=client)  # fmt: skip
        np.testing.assert_allclose(pos[1:], [s[4] for s in states], atol=1e-5)
        R = np.array([p.getMatrixFromQuaternion(s[5]) for s in states]).reshape(-1, 3, 3)
        np.testing.assert_allclose(rot[1:], R, atol=1e-5)
        base = p.getBasePositionAndOrientation(h.body_id, physicsClientId=client)[0]
        np.testing.assert_allclose(pos[0], base, atol=1e-6)
    h.remove()


def test_boxes_contain_the_landmarks_of_visible_people_and_are_nan_out_of_view(client):
    seq = _sim("A", seed=2, activities=["crossing", "talking"])
    lm = vid.body_landmarks(seq)
    uv, _ = vid.project(seq.camera, lm)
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
    # and the landmarks are pybullet's humanoid's
    t, i = np.argwhere(view)[[0, -1]].T
    for tt, ii in zip(t, i, strict=True):
        hu = Humanoid(client, height=seq.body[ii, 0], build=seq.body[ii, 1], seed=0)
        hu.set_pose(*seq.position[tt, ii], seq.heading[tt, ii], walk_phase=seq.walk_phase[tt, ii],
                    arms=seq.arms[tt, ii], head_yaw=seq.head_yaw[tt, ii],
                    stride=seq.stride[tt, ii])  # fmt: skip
        np.testing.assert_allclose(hu.landmarks(), lm[tt, ii], atol=1e-5)
        hu.remove()


def test_reprojecting_to_another_size_scales_boxes_and_tracks():
    seq = _sim("B", seed=3, n_frames=20)
    small = vid.reproject(seq, size=(160, 120))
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


def test_people_enter_leave_and_hide_each_others_tracks():
    hidden = []
    entries = exits = 0
    for seed in range(3):
        seq = _sim("A", seed=seed, n_frames=150, activities=["talking", "waiting", "crossing"])
        change = np.diff(seq.present.astype(int), axis=0)
        entries += (change == 1).sum()
        exits += (change == -1).sum()
        C = vid._camera_centre(seq.camera)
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


def test_tracks_move_with_the_bodies():
    seq = _sim("B", seed=5, activities=["walking together"], n_people=(2, 3))
    # a track point's world position is fixed in its link: track displacement follows the body
    lm = vid.body_landmarks(seq)
    uv, _ = vid.project(seq.camera, lm)
    for t0 in (20, 40):
        t1 = t0 + 1
        for i in np.flatnonzero(seq.in_view[t0] & seq.in_view[t1]):
            shift = np.nanmean(seq.tracks[t1, i] - seq.tracks[t0, i], axis=0)
            body = uv[t1, i].mean(0) - uv[t0, i].mean(0)
            assert np.linalg.norm(body) > 1.0  # they walk
            np.testing.assert_allclose(shift, body, atol=1.5)
    # most points of a person lie within the person's (unclipped) box
    un = vid._annotate(seq, seq.camera)["unclipped"]
    tr = seq.tracks
    b = un[:, :, None, :]
    within = (tr[..., 0] >= b[..., 0]) & (tr[..., 0] <= b[..., 2]) & (tr[..., 1] >= b[..., 1])
    within &= tr[..., 1] <= b[..., 3]
    assert within[seq.in_view].all()
    # about half of the surface faces the camera
    frac = seq.track_visible[seq.in_view].mean()
    assert 0.25 < frac < 0.65


# ------------------------------------------------------------------------------------------
# rendering and data sets


def test_rendered_frames_show_the_people_inside_their_boxes():
    seq = _sim("A", seed=2, n_frames=20, activities=["talking", "crossing"])
    size = (160, 120)
    r = vid.render(seq, size=size, frames=[4, 12])
    bg = vid.render(seq, size=size, frames=[4], people=False).frames[0].astype(int)
    assert r.frames.shape == (2, 120, 160, 3) and r.frames.dtype == np.uint8
    assert r.validate() is r
    assert r.frames.reshape(2, -1, 3).std(axis=1).min() > 10  # not blank
    assert bg.reshape(-1, 3).std(0).min() > 5  # a textured background
    unclipped = vid._annotate(r, r.camera)["unclipped"]
    n_checked = 0
    for k in range(2):
        diff = (r.frames[k].astype(int) != bg).any(-1)
        cover = np.zeros_like(diff)
        for i in np.flatnonzero(r.present[k]):
            x0, y0, x1, y1 = unclipped[k, i]
            cover[max(0, int(y0) - 1) : int(np.ceil(y1)) + 1,
                  max(0, int(x0) - 1) : int(np.ceil(x1)) + 1] = True  # fmt: skip
        assert not (diff & ~cover).any()  # nothing drawn outside the people's boxes
        boxes = r.boxes[k]
        for i in np.flatnonzero(r.in_view[k]):
            x0, y0, x1, y1 = boxes[i]
            if (x1 - x0) * (y1 - y0) < 30:
                continue
            sub = diff[int(y0) : int(np.ceil(y1)), int(x0) : int(np.ceil(x1))]
            assert sub.mean() > 0.2  # the person differs from the background
            n_checked += 1
        # visible tracked points fall on the people's pixels (within a pixel: limbs are thin)
        near = np.pad(diff, 1)
        near = np.stack([near[1 + dy : 121 + dy, 1 + dx : 161 + dx] for dy in (-1, 0, 1)
                         for dx in (-1, 0, 1)]).any(0)  # fmt: skip
        pts = r.tracks[k][r.track_visible[k]]
        on = near[pts[:, 1].astype(int), pts[:, 0].astype(int)]
        assert len(pts) > 50 and on.mean() > 0.97
    assert n_checked >= 3


def test_boxes_fit_the_rendered_silhouettes_to_a_pixel():
    """One person alone: the box holds the silhouette with its half-pixel margin on every side
    (a principal point off by half a pixel would make the margins lopsided by a pixel)."""
    gaps = []
    for act, seed in (("walking together", 1), ("chasing", 3)):
        seq = _sim("B", seed=seed, n_frames=30, n_people=(1, 1), activities=[act])
        r = vid.render(seq, size=(160, 120), frames=list(range(0, 30, 3)))
        bg = vid.render(seq, size=(160, 120), frames=[0], people=False).frames[0].astype(int)
        for k in range(r.n_frames):
            x0, y0, x1, y1 = r.boxes[k, 0]
            if not (x0 > 1 and y0 > 1 and x1 < 159 and y1 < 119):
                continue  # clipped
            ys, xs = np.nonzero((r.frames[k].astype(int) != bg).any(-1))
            gaps.append([xs.min() - x0, ys.min() - y0, x1 - xs.max() - 1, y1 - ys.max() - 1])
    gaps = np.array(gaps)  # left, top, right, bottom: pixels between silhouette and box
    assert len(gaps) >= 10
    assert gaps.min() > -0.1 and gaps.max() < 1.7
    left, top, right, bottom = gaps.mean(0)
    assert abs(left - right) < 0.3 and abs(top - bottom) < 0.3


def test_people_drawn_over_the_scenery_equal_the_whole_scene_drawn_at_once():
    seq = _sim("B", seed=0, n_frames=10)
    seq = vid.reproject(seq, size=(64, 48))
    t = 5
    composite = vid.render(seq, frames=[t]).frames[0]
    import tempfile
    from pathlib import Path

    W, H = seq.camera["size"]
    view, proj = vid._gl_matrices(seq.camera)
    cid = p.connect(p.DIRECT)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            vid._build_scene(p, cid, np.random.default_rng([seq.seed, 5]), Path(tmp))
        for j in np.flatnonzero(seq.present[t]):
            hu = Humanoid(cid, height=seq.body[j, 0], build=seq.body[j, 1],
                          colour=tuple(seq.colour[j]), seed=int(seq.person_seed[j]))  # fmt: skip
            hu.set_pose(*seq.position[t, j], seq.heading[t, j], walk_phase=seq.walk_phase[t, j],
                        arms=seq.arms[t, j], head_yaw=seq.head_yaw[t, j],
                        stride=seq.stride[t, j])  # fmt: skip
        whole, _ = vid._snapshot(p, cid, W, H, view, proj)
    finally:
        p.disconnect(cid)
    assert seq.in_view[t].any()
    np.testing.assert_array_equal(composite, whole)


def test_make_dataset_caches_the_sequences(tmp_path, monkeypatch):
    monkeypatch.setenv("HRI_CACHE_DIR", str(tmp_path))
    seqs = vid.make_dataset("B", 2, 12, seed=4, render=True, size=(48, 36))
    files = list((tmp_path / "activity").glob("activity-*.npz"))
    assert len(files) == 1
    assert [s.name for s in seqs] == ["B000", "B001"]
    assert seqs[0].frames.shape == (12, 36, 48, 3)
    again = vid.make_dataset("B", 2, 12, seed=4, render=True, size=(48, 36))
    for a, b in zip(seqs, again, strict=True):
        np.testing.assert_array_equal(a.frames, b.frames)
        np.testing.assert_array_equal(a.boxes, b.boxes)
    files[0].unlink()  # the second call read the file: without it the result is the same
    fresh = vid.make_dataset("B", 2, 12, seed=4, render=False, size=(48, 36), use_cache=False)
    np.testing.assert_array_equal(fresh[1].tracks, seqs[1].tracks)
    assert fresh[1].frames is None
