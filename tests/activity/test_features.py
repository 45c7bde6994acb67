"""First-level features of thesis §2.6 (hri_workbench.activity.features).

The sequences here are small ActivitySequence-shaped fixtures built with numpy (boxes moving at
constant velocities, tracked points fixed on each box), so that every expected descriptor can be
worked out by hand.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from sklearn.exceptions import NotFittedError

from hri_workbench.activity import features as F

DT = 7
D = F.descriptor_dim(DT)
LAYOUT = F.descriptor_layout(DT)


def make_sequence(
    n_frames=40,
    n_samples=30,
    velocities=((0, 0), (3, 0), (-2, 1)),
    starts=((30, 30), (120, 25), (240, 40)),
    size=(36, 100),
    image=(160, 320),
    seed=0,
    name="s0",
):
    """Persons = boxes of ``size`` (one (w, h) or one per person) moving at ``velocities``
    px/frame, with tracked points fixed on them."""
    rng = np.random.default_rng(seed)
    n_persons = len(velocities)
    sizes = np.broadcast_to(np.asarray(size, dtype=float), (n_persons, 2))
    t = np.arange(n_frames)
    boxes = np.empty((n_frames, n_persons, 4))
    tracks = np.empty((n_frames, n_persons, n_samples, 2))
    offsets = rng.uniform([0.1, 0.05], [0.9, 0.95], size=(n_persons, n_samples, 2))
    offsets *= sizes[:, None, :]
    for p, ((vx, vy), (x0, y0)) in enumerate(zip(velocities, starts, strict=True)):
        corner = np.stack([x0 + vx * t, y0 + vy * t], axis=1).astype(float)
        boxes[:, p] = np.concatenate([corner, corner + sizes[p]], axis=1)
        tracks[:, p] = corner[:, None, :] + offsets[p][None]
    h, w = image
    frames = rng.integers(0, 40, size=(n_frames, h, w, 3), dtype=np.uint8)
    for k in range(n_frames):
        for p in range(n_persons):
            x0, y0, x1, y1 = boxes[k, p].astype(int)
            frames[k, y0:y1, x0:x1] = 60 + 60 * p % 180
            frames[k, y0 + 10 : y0 + 30, x0 + 8 : x1 - 8] = 250
    annotated = np.zeros(n_frames, bool)
    annotated[::10] = True
    return SimpleNamespace(
        name=name,
        dataset="A",
        frames=frames,
        camera={"K": np.eye(3), "R": np.eye(3), "t": np.zeros(3), "size": (w, h)},
        boxes=boxes,
        activity=np.tile(np.arange(n_persons) % 5, (n_frames, 1)),
        pose=np.tile(np.arange(n_persons) % 8, (n_frames, 1)),
        position=np.zeros((n_frames, n_persons, 2)),
        heading=np.zeros((n_frames, n_persons)),
        tracks=tracks,
        track_visible=np.ones((n_frames, n_persons, n_samples), bool),
        annotated=annotated,
        group=np.tile(np.arange(n_persons), (n_frames, 1)),
    )


def zero_motion_fraction(desc):
    # the histogram is square-rooted after L1 normalisation: squares are fractions of the mass
    return (desc[:, LAYOUT["zero_motion"]] ** 2).sum(axis=1)


def hof(desc):
    return (desc[:, LAYOUT["hof"]] ** 2).reshape(-1, *LAYOUT["hof_shape"])


# ------------------------------------------------------------------------------------ HOG


def test_hog_dimension_and_determinism():
    seq = make_sequence()
    frames, boxes = [seq.frames[10]] * 3, seq.boxes[10]
    x = F.hog_features(frames, boxes)
    # 64 x 32 crop, 8 x 8 cells -> 8 x 4 cells, 7 x 3 blocks of 2 x 2 cells, 9 orientations
    assert x.shape == (3, 7 * 3 * 2 * 2 * 9)
    np.testing.assert_array_equal(x, F.hog_features(frames, boxes))
    assert not np.allclose(x[0], x[1])  # different boxes, different crops
    assert F.hog_features(frames[:1], boxes[:1], size=(128, 64)).shape == (1, 15 * 7 * 36)
    assert F.hog_features(frames[:1], boxes[:1], orientations=6).shape == (1, 7 * 3 * 4 * 6)
    assert F.hog_features([], np.zeros((0, 4))).shape == (0, 756)


def test_hog_rejects_absent_or_outside_boxes():
    seq = make_sequence()
    boxes = seq.boxes[10].copy()
    boxes[1] = np.nan
    with pytest.raises(ValueError, match=r"boxes\[1\] is not finite"):
        F.hog_features([seq.frames[10]] * 3, boxes)
    with pytest.raises(ValueError, match=r"boxes\[0\].*outside"):
        F.hog_features([seq.frames[10]], [[400, 10, 450, 60]])
    with pytest.raises(ValueError, match="same length"):
        F.hog_features([seq.frames[10]], seq.boxes[10])


# ------------------------------------------------------------------------------------ trajectories


def test_descriptor_layout():
    assert D == 2 * 2 * DT + 4 * 3 * 9 == 136
    assert LAYOUT["shape"] == slice(0, 28)
    assert LAYOUT["hof"] == slice(28, 136)
    assert len(LAYOUT["zero_motion"]) == 12
    assert F.descriptor_dim(5) == 20 + 108


def test_moving_and_static_persons_get_different_descriptors():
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


def test_spatial_cell_is_the_quadrant_crossed_at_t():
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


def test_descriptors_do_not_depend_on_the_image_scale():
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


def test_windows_leaving_the_sequence():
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
    with pytest.raises(ValueError, match="track_visible"):
        F.select_trajectories(seq.tracks, seq.track_visible[:, :2], 10, seq.boxes[10])


# ------------------------------------------------------------------------------ Fisher vectors


def _sets(rng, n_sets, mean, d=12):
    return [rng.normal(mean, 1.0, size=(rng.integers(20, 60), d)) for _ in range(n_sets)]


def test_fisher_vector_dimension_and_normalisation():
    rng = np.random.default_rng(0)
    sets = _sets(rng, 30, 0.0) + _sets(rng, 30, 1.5)
    enc = F.FisherVectorEncoder(n_components=5, random_state=0).fit(sets)
    assert enc.pca_.n_components_ == 6  # half of d = 12
    fv = enc.transform([*sets[:4], np.zeros((0, 12))])
    assert fv.shape == (5, 2 * 5 * 6) and enc.n_features_out_ == 60
    np.testing.assert_allclose(np.linalg.norm(fv[:4], axis=1), 1.0)
    np.testing.assert_array_equal(fv[4], 0.0)  # the empty set
    assert (
        F.FisherVectorEncoder(3, pca_fraction=0.25, random_state=0).fit(sets).n_features_out_ == 18
    )
    with pytest.raises(ValueError, match=r"sets\[1\] has 11 features, expected 12"):
        enc.transform([sets[0], sets[1][:, :11]])
    with pytest.raises(NotFittedError):
        F.FisherVectorEncoder(3).transform(sets)


@pytest.mark.parametrize("kind", ["shifted mean", "same mean, bimodal"])
def test_fisher_vectors_separate_two_descriptor_distributions(kind):
    rng = np.random.default_rng(1)
    a = _sets(rng, 20, 0.0, d=8)
    if kind == "shifted mean":
        b = _sets(rng, 20, 1.0, d=8)
    else:  # the same mean and nearly the same variance: two modes in the first dimensions
        b = _sets(rng, 20, 0.0, d=8)
        for s in b:
            s[: len(s) // 2, :2] += 3.0
            s[len(s) // 2 :, :2] -= 3.0
    enc = F.FisherVectorEncoder(n_components=4, random_state=0).fit(a[:10] + b[:10])
    fa, fb = enc.transform(a[10:]), enc.transform(b[10:])
    within = min((fa @ fa.T).mean(), (fb @ fb.T).mean())
    between = (fa @ fb.T).mean()
    assert within > between + 0.2
    # the nearest class mean of the training vectors classifies every held-out set
    ma, mb = enc.transform(a[:10]).mean(0), enc.transform(b[:10]).mean(0)
    assert np.all(fa @ ma > fa @ mb) and np.all(fb @ mb > fb @ ma)


def test_raw_fisher_vector_matches_the_textbook_formula():
    rng = np.random.default_rng(2)
    sets = _sets(rng, 8, 0.0, d=6)
    enc = F.FisherVectorEncoder(n_components=3, normalize=False, random_state=0).fit(sets)
    got = enc.transform(sets[:2])
    w, mu, var = enc.gmm_.weights_, enc.gmm_.means_, enc.gmm_.covariances_
    for s, fv in zip(sets[:2], got, strict=True):
        x = enc.pca_.transform(s)
        g_mu, g_sig = [], []
        for k in range(3):
            gk = np.array(
                [w[k] * np.exp(-0.5 * (((xn - mu[k]) ** 2) / var[k]).sum())
                 / np.sqrt(np.prod(2 * np.pi * var[k])) for xn in x]
            )  # fmt: skip
            norm = sum(
                w[j]
                * np.exp(-0.5 * (((x - mu[j]) ** 2) / var[j]).sum(1))
                / np.sqrt(np.prod(2 * np.pi * var[j]))
                for j in range(3)
            )
            gk = gk / norm
            g_mu.append(
                (gk[:, None] * (x - mu[k]) / np.sqrt(var[k])).sum(0) / (len(x) * np.sqrt(w[k]))
            )
            g_sig.append(
                (gk[:, None] * ((x - mu[k]) ** 2 / var[k] - 1)).sum(0)
                / (len(x) * np.sqrt(2 * w[k]))
            )
        np.testing.assert_allclose(fv, np.concatenate(g_mu + g_sig), rtol=1e-6, atol=1e-9)
    # and the improved vector is its power- and L2-normalised version
    enc.set_params(normalize=True)
    z = np.sign(got) * np.sqrt(np.abs(got))
    np.testing.assert_allclose(
        enc.transform(sets[:2]), z / np.linalg.norm(z, axis=1, keepdims=True)
    )


# ------------------------------------------------------------------------------------ pairs


def test_pairwise_sets_are_symmetric_and_depend_on_both_boxes():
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


def test_encoded_pairwise_features_are_symmetric():
    seq = make_sequence(n_frames=50)
    seq.annotated[:] = False
    seq.annotated[[10, 15, 20, 25, 30, 35]] = True
    scenes = F.extract(seq, hog=False)
    enc = F.SceneEncoder(n_components=3, random_state=0).fit(scenes)
    scene = enc.transform(scenes)[2]
    y = scene["y"]
    assert y.shape == (3, 3, 2 * 3 * (D // 2))
    np.testing.assert_array_equal(y, y.transpose(1, 0, 2))
    np.testing.assert_array_equal(y[[0, 1, 2], [0, 1, 2]], 0.0)
    assert np.abs(y[0, 1] - y[0, 2]).max() > 1e-3


# ------------------------------------------------------------------------------------ scenes


def test_extract_and_encode_scenes():
    train = [make_sequence(seed=s, name=f"train{s}") for s in range(2)]
    test = make_sequence(seed=5, name="test")
    test.boxes[20, 1] = np.nan  # person 1 absent at frame 20
    raw = F.extract(train)
    # annotated frames 0, 10, 20, 30 of 40: the window of frame 0 leaves the sequence (Δt = 7)
    assert [(s["sequence"], s["frame"]) for s in raw] == [
        ("train0", 10), ("train0", 20), ("train0", 30),
        ("train1", 10), ("train1", 20), ("train1", 30),
    ]  # fmt: skip
    s = raw[0]
    assert s["x_hog"].shape == (3, 756) and s["boxes"].shape == (3, 4)
    assert s["x_traj"] is None and s["y"] is None
    assert [x.shape[1] for x in s["x_traj_sets"]] == [D] * 3
    np.testing.assert_array_equal(s["activity"], [0, 1, 2])
    np.testing.assert_array_equal(s["pose"], [0, 1, 2])
    np.testing.assert_array_equal(s["person"], [0, 1, 2])
    assert s["camera"] is train[0].camera and s["dataset"] == "A"

    enc = F.SceneEncoder(n_components=4, random_state=0)
    with pytest.raises(NotFittedError):
        enc.transform(raw)
    enc.fit(raw)  # training sequences only
    dt = 2 * 4 * (D // 2)
    encoded = enc.transform(raw)
    assert encoded[0]["x_traj"].shape == (3, dt) and encoded[0]["y"].shape == (3, 3, dt)
    assert encoded[0]["x_traj_sets"] is None and raw[0]["x_traj_sets"] is not None
    # the static person's box and the moving ones' are encoded differently
    x = encoded[1]["x_traj"]
    np.testing.assert_allclose(np.linalg.norm(x, axis=1), 1.0)
    assert x[0] @ x[1] < 0.9 and x[0] @ x[2] < 0.9

    scenes = F.extract(test, encoder=enc)
    assert [s["frame"] for s in scenes] == [10, 20, 30]
    np.testing.assert_array_equal(scenes[1]["person"], [0, 2])
    assert scenes[1]["x_traj"].shape == (2, dt) and scenes[1]["y"].shape == (2, 2, dt)
    again = enc.transform(F.extract(test))
    np.testing.assert_allclose(again[1]["x_traj"], scenes[1]["x_traj"], atol=1e-8)
    np.testing.assert_allclose(again[1]["y"], scenes[1]["y"], atol=1e-8)
    with pytest.raises(ValueError, match="already encoded"):
        enc.transform(encoded)


def test_extract_frame_selection_and_missing_frames():
    seq = make_sequence()
    assert [s["frame"] for s in F.extract(seq, "all", hog=False)] == list(range(7, 33))
    mask = np.zeros(40, bool)
    mask[[3, 12]] = True
    assert [s["frame"] for s in F.extract([seq], [mask], hog=False)] == [12]
    assert [s["frame"] for s in F.extract([seq], [mask], hog=False, edge="hold")] == [3, 12]
    seq.frames = None
    with pytest.raises(ValueError, match="'s0' has no rendered frames"):
        F.extract(seq)
    with pytest.raises(ValueError, match="frames_mask"):
        F.extract([seq], "odd", hog=False)
