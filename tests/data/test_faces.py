"""Synthetic heads (thesis §4.5): label conventions, mirroring, splits, samplers and the cache."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import torch

import hri_workbench as hw
from hri_workbench.data import cache
from hri_workbench.data.faces import dataset as faces_dataset

faces = hw.data.faces
NOSE, LEFT_EYE, RIGHT_EYE, LEFT_MOUTH, RIGHT_MOUTH = 2, 0, 1, 3, 4


@pytest.fixture(scope="module")
def small(render_tiny_heads):
    return render_tiny_heads(120, image_size=64, seed=1, clutter=True)


def test_increasing_yaw_moves_the_nose_to_the_image_right():
    d = faces.render_poses([[0, y, 0] for y in (-40, -20, 0, 20, 40)])
    assert np.all(np.diff(d.landmarks[:, NOSE, 0]) > 1.0)
    assert np.allclose(d.landmarks[2, NOSE], [32, 31], atol=1.5)  # frontal: nose near the centre


def test_increasing_pitch_moves_the_nose_up():
    d = faces.render_poses([[p, 0, 0] for p in (-30, 0, 30)])
    assert np.all(np.diff(d.landmarks[:, NOSE, 1]) < -1.0)


def test_positive_roll_is_clockwise_in_the_image():
    d = faces.render_poses([[0, 0, r] for r in (-15, 0, 15)])
    drop = d.landmarks[:, LEFT_EYE, 1] - d.landmarks[:, RIGHT_EYE, 1]
    assert drop[0] < -1 and abs(drop[1]) < 0.5 and drop[2] > 1
    # the subject's left eye is on the image's right
    assert d.landmarks[1, LEFT_EYE, 0] > d.landmarks[1, RIGHT_EYE, 0]


def test_large_yaw_hides_the_far_side():
    d = faces.render_poses([[0, 80, 0], [0, -80, 0], [0, 0, 0]])
    assert not d.visible[0, LEFT_EYE] and d.visible[0, RIGHT_EYE]
    assert not d.visible[1, RIGHT_EYE] and d.visible[1, LEFT_EYE]
    assert d.visible[2].all()


def test_mirrored_labels_equal_the_labels_of_the_mirrored_pose():
    # poses whose landmarks are clearly visible or clearly hidden (at the boundary, the depth test
    # on pixels need not be symmetric)
    d = faces.render_poses([[10, 30, 5], [-20, -40, 12], [0, 85, 0]])
    m = faces.render_poses([[10, -30, -5], [-20, 40, -12], [0, -85, 0]])
    mirrored = d.mirrored()
    np.testing.assert_allclose(mirrored.landmarks, m.landmarks, atol=1e-3)
    np.testing.assert_array_equal(mirrored.visible, m.visible)
    np.testing.assert_allclose(mirrored.pose, m.pose)
    np.testing.assert_allclose(mirrored.bbox, m.bbox, atol=1e-3)


def test_mirroring_twice_is_the_identity(small):
    twice = small.mirrored().mirrored()
    for name, value in small.to_arrays().items():
        if value.dtype.kind == "f":  # x → 64 − (64 − x) is exact only up to rounding
            np.testing.assert_allclose(getattr(twice, name), value, atol=1e-5, err_msg=name)
        else:
            np.testing.assert_array_equal(getattr(twice, name), value, err_msg=name)
    flat = small.landmark_targets
    np.testing.assert_allclose(
        faces.mirror_landmarks(faces.mirror_landmarks(flat, 64), 64), flat, atol=1e-5
    )


def test_mirroring_works_on_torch_targets_as_on_numpy():
    pose = np.array([[10.0, 20.0, 5.0]], dtype=np.float32)
    assert np.array_equal(
        faces.pose_mirror_targets(torch.from_numpy(pose)).numpy(), faces.mirror_pose(pose)
    )
    lm = np.random.default_rng(0).uniform(0, 64, (3, 10)).astype(np.float32)
    mirror = faces.landmark_mirror_targets(64)
    np.testing.assert_allclose(mirror(torch.from_numpy(lm)).numpy(), mirror(lm))


def test_labels_are_consistent(small):
    assert small.images.shape == (120, 64, 64, 3) and small.images.dtype == np.uint8
    assert np.all(np.abs(small.pose) <= faces.RANGES + 1e-4)
    assert np.all(small.face_width > 10)
    inside = small.visible[..., None] & (small.landmarks >= 0) & (small.landmarks < 64)
    assert inside.any(-1).sum() == small.visible.sum()
    lm, box, vis = small.landmarks, small.bbox[:, None], small.visible
    assert np.all((lm >= box[..., :2])[vis]) and np.all((lm <= box[..., 2:])[vis])


def test_identity_split_is_disjoint_and_complete(small):
    parts = faces.identity_split(small, (0.5, 0.25, 0.25), seed=3)
    ids = [set(np.unique(p.identity)) for p in parts]
    assert all(ids) and not (ids[0] & ids[1] or ids[0] & ids[2] or ids[1] & ids[2])
    assert sum(len(p) for p in parts) == len(small)
    with pytest.raises(ValueError, match="sum to 1"):
        faces.identity_split(small, (0.5, 0.2))
    with pytest.raises(ValueError, match="cannot fill"):
        faces.identity_split(small[small.identity == 0], (0.5, 0.5))


def test_identity_folds_are_disjoint_and_cover_everyone(small):
    people = np.unique(small.identity)
    for n_folds in (2, len(people), 4):
        folds = faces.identity_folds(small, n_folds, seed=3)
        assert len(folds) == n_folds and all(len(f) for f in folds)
        dealt = np.concatenate(folds)
        assert sorted(dealt) == sorted(people) and len(set(dealt)) == len(dealt)
        sizes = [len(f) for f in folds]
        assert max(sizes) - min(sizes) <= 1
    again = faces.identity_folds(small, 4, seed=3)
    assert all(np.array_equal(a, b) for a, b in zip(folds, again, strict=True))
    with pytest.raises(ValueError, match="cannot fill"):
        faces.identity_folds(small, len(people) + 1)
    with pytest.raises(ValueError, match="n_folds"):
        faces.identity_folds(small, 1)


def test_identity_folds_deal_the_same_people_as_before():
    # pinned: chapters 4 and 5 (and their reports) rely on these very folds
    data = SimpleNamespace(identity=np.repeat(np.arange(10), 3))
    folds = faces.identity_folds(data, 3, seed=0)
    assert [f.tolist() for f in folds] == [[2, 4, 6, 7], [3, 5, 9], [0, 1, 8]]
    train, val, test = faces.fold_indices(data.identity, folds[0], seed=5)
    assert (train[:6].tolist(), val.tolist()) == ([0, 1, 2, 9, 10, 11], [3, 4, 5])
    assert test.tolist() == [6, 7, 8, 12, 13, 14, 18, 19, 20, 21, 22, 23]


def test_fold_indices_split_the_other_people_into_training_and_validation(small):
    test_people = faces.identity_folds(small, 3, seed=0)[0]
    train, val, test = faces.fold_indices(small.identity, test_people, seed=1)
    assert sorted(np.concatenate([train, val, test])) == list(range(len(small)))
    ids = [set(small.identity[rows]) for rows in (train, val, test)]
    assert not (ids[0] & ids[1] or ids[0] & ids[2] or ids[1] & ids[2])
    assert ids[2] == set(test_people)
    others = len(ids[0]) + len(ids[1])
    assert len(ids[1]) == max(1, round(0.2 * others))  # §4.5: 20 % of the training set
    _, val_half, _ = faces.fold_indices(small.identity, test_people, seed=1, val_fraction=0.5)
    assert len(set(small.identity[val_half])) == round(0.5 * others)
    with pytest.raises(ValueError, match="val_fraction"):
        faces.fold_indices(small.identity, test_people, seed=1, val_fraction=1.0)


def test_same_images_for_any_number_of_workers():
    kw = dict(n_identities=4, seed=7, progress=False, use_cache=False)
    one = faces.render_heads(300, n_workers=1, **kw)
    two = faces.render_heads(300, n_workers=2, **kw)
    for name, value in one.to_arrays().items():
        np.testing.assert_array_equal(getattr(two, name), value, err_msg=name)


@pytest.mark.parametrize("kind", faces.POSE_KINDS)
def test_samplers_stay_in_their_ranges(kind):
    poses = faces.sample_poses(kind, 4000, np.random.default_rng(0))
    assert poses.shape == (4000, 3)
    limit = {"yaw": np.array([15.0, 90.0, 10.0]), "frontal": np.array([30.0, 45.0, 20.0])}.get(
        kind, faces.RANGES
    )
    assert np.all(np.abs(poses) <= limit + 1e-9)


def test_samplers_have_their_shapes():
    rng = np.random.default_rng(0)
    biwi, uniform = (
        faces.sample_poses("biwi", 20000, rng),
        faces.sample_poses("uniform", 20000, rng),
    )
    assert np.abs(biwi).mean(0)[1] < np.abs(uniform).mean(0)[1]  # concentrated near frontal
    s2g = faces.sample_poses("s2g", 20000, rng)
    assert np.mean(np.sign(s2g[:, 0]) == np.sign(s2g[:, 1])) > 0.95  # the two modes
    near_frontal = lambda p: np.mean(np.all(np.abs(p) < [15, 15, 10], axis=1))  # noqa: E731
    assert near_frontal(faces.sample_poses("ssv", 20000, rng)) < 0.3 * near_frontal(uniform)
    with pytest.raises(ValueError, match="pose kind"):
        faces.sample_poses("sideways", 3, rng)


def test_cache_is_hit_on_the_second_call(monkeypatch):
    kw = dict(n_identities=3, seed=11, progress=False, n_workers=1)
    first = faces.render_heads(40, **kw)

    def must_not_render(*args, **kwargs):
        raise AssertionError("rendered again instead of loading the cache")

    monkeypatch.setattr(faces_dataset, "render_parallel", must_not_render)
    second = faces.render_heads(40, **kw)
    np.testing.assert_array_equal(first.images, second.images)
    with pytest.raises(AssertionError, match="rendered again"):
        faces.render_heads(40, **{**kw, "seed": 12})  # another seed is another file


def test_a_corrupted_cache_file_is_reported_and_regenerated():
    kw = dict(n_identities=3, seed=13, progress=False, n_workers=1)
    first = faces.render_heads(30, **kw)
    (path,) = [
        p
        for p in (hw.paths.cache_root() / "heads").glob("*.npz")
        if "heads-" in p.name and cache.cache_key(_params(30, **kw)) in p.name
    ]
    path.write_bytes(path.read_bytes()[:1000])
    with pytest.warns(cache.CacheWarning, match=f"{path.name}.*regenerating"):
        again = faces.render_heads(30, **kw)
    np.testing.assert_array_equal(first.images, again.images)
    np.testing.assert_array_equal(faces.render_heads(30, **kw).images, first.images)


def _params(n, n_identities, seed, **_):
    return dict(
        version=faces_dataset.RENDERER_VERSION,
        n_images=n,
        n_identities=n_identities,
        pose="biwi",
        image_size=64,
        clutter=False,
        jitter=0.01,
        seed=seed,
    )


def test_cache_refuses_parameters_that_are_not_plain_data(tmp_path):
    with pytest.raises(TypeError, match="plain JSON"):
        cache.cached_arrays("x", {"a": object()}, dict, root=tmp_path)


@pytest.mark.parametrize(
    "kw, message",
    [
        (dict(pose="random"), "pose must be one of"),
        (dict(image_size=16), "image_size"),
        (dict(n_identities=0), "n_identities"),
    ],
)
def test_bad_arguments_are_named(kw, message):
    with pytest.raises(ValueError, match=message):
        faces.render_heads(10, progress=False, **kw)


def test_crop_faces_maps_labels_with_the_pixels(render_tiny_heads):
    data = render_tiny_heads(12, n_identities=3, image_size=96, seed=2)
    crops = hw.data.faces.crop_faces(data, size=48, margin=0.2)
    assert crops.images.shape == (12, 48, 48, 3) and crops.images.dtype == np.uint8
    # the face box fills the crop: centred, its larger side 1 / (1 + 2 · 0.2) of the crop
    w = crops.bbox[:, 2] - crops.bbox[:, 0]
    h = crops.bbox[:, 3] - crops.bbox[:, 1]
    np.testing.assert_allclose(np.maximum(w, h), 48 / 1.4, rtol=0.06)
    np.testing.assert_allclose((crops.bbox[:, 0] + crops.bbox[:, 2]) / 2, 24, atol=1.5)
    # landmarks move by the same affine map as the box corners
    for n in range(12):
        s = (crops.bbox[n, 2] - crops.bbox[n, 0]) / (data.bbox[n, 2] - data.bbox[n, 0])
        expected = (data.landmarks[n] - data.bbox[n, :2]) * s + crops.bbox[n, :2]
        np.testing.assert_allclose(crops.landmarks[n], expected, atol=1e-3)
    np.testing.assert_array_equal(crops.pose, data.pose)
    with pytest.raises(ValueError, match="size"):
        hw.data.faces.crop_faces(data, size=1)
    with pytest.raises(ValueError, match="margin"):
        hw.data.faces.crop_faces(data, margin=-0.1)
