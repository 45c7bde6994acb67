"""The body-pose data set: determinism, the cache, subsets and splits, rotations, errors."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.data import bodies
from hri_workbench.data.bodies import dataset


def _marked(point_rc=(10, 40), size=64):
    """One black image with a white pixel at (row, column), every joint on that pixel's centre."""
    img = np.zeros((1, size, size, 3), np.uint8)
    img[0, point_rc[0], point_rc[1]] = 255
    centre = np.array([point_rc[1] + 0.5, point_rc[0] + 0.5], np.float32)
    return bodies.BodyPoseData(
        images=img,
        joints=np.tile(centre, (1, 14, 1)),
        visible=np.ones((1, 14), bool),
        identity=np.zeros(1, np.int32),
    )


def test_render_bodies_types_and_shapes(small_bodies):
    d = small_bodies
    assert len(d) == 24 and d.image_size == 64
    assert d.images.dtype == np.uint8 and d.images.shape == (24, 64, 64, 3)
    assert d.joints.dtype == np.float32 and d.joints.shape == (24, 14, 2)
    assert d.visible.dtype == bool and d.identity.dtype == np.int32
    assert sorted(np.unique(d.identity)) == [0, 1, 2, 3]
    assert d.joint_targets.shape == (24, 28)
    # the people fill most of the frame: the joints span 0.72–0.88 of the side
    extent = np.ptp(d.joints, axis=1).max(axis=1)
    assert np.all((extent > 0.70 * 64) & (extent < 0.90 * 64))
    assert d.visible.mean() > 0.7


def test_rendering_is_deterministic_and_worker_independent(small_bodies):
    again = bodies.render_bodies(24, n_identities=4, n_workers=2, progress=False, use_cache=False)
    for name, value in small_bodies.to_arrays().items():
        np.testing.assert_array_equal(value, getattr(again, name), err_msg=name)
    other = bodies.render_bodies(
        24, n_identities=4, seed=1, n_workers=1, progress=False, use_cache=False
    )
    assert not np.array_equal(other.joints, small_bodies.joints)


def test_the_second_call_renders_nothing(monkeypatch):
    first = bodies.render_bodies(6, n_identities=2, image_size=32, n_workers=1, progress=False)

    def fail(*args, **kwargs):
        raise AssertionError("rendered again")

    monkeypatch.setattr(dataset, "render_parallel", fail)
    second = bodies.render_bodies(6, n_identities=2, image_size=32, n_workers=1, progress=False)
    np.testing.assert_array_equal(first.images, second.images)
    with pytest.raises(AssertionError, match="rendered again"):  # another parameter: a new key
        bodies.render_bodies(6, n_identities=2, image_size=32, seed=5, progress=False)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"n_images": 0}, "n_images"),
        ({"image_size": 16}, "image_size"),
        ({"n_identities": 0}, "n_identities"),
        ({"clutter_share": 1.5}, "clutter_share"),
        ({"n_workers": 0}, "n_workers"),
    ],
)
def test_render_bodies_names_bad_arguments(kwargs, message):
    args = {"n_images": 4, **kwargs}
    with pytest.raises(ValueError, match=message):
        bodies.render_bodies(**args, use_cache=False, progress=False)


def test_subset_and_identity_split(small_bodies):
    part = small_bodies.subset([3, 1])
    np.testing.assert_array_equal(part.joints, small_bodies.joints[[3, 1]])
    assert isinstance(part, bodies.BodyPoseData)
    train, val, test = bodies.identity_split(small_bodies, (0.5, 0.25, 0.25), seed=0)
    people = [set(p.identity.tolist()) for p in (train, val, test)]
    assert (
        not (people[0] & people[1]) and not (people[0] & people[2]) and not (people[1] & people[2])
    )
    assert len(train) + len(val) + len(test) == len(small_bodies)
    with pytest.raises(ValueError, match="joints has 2 rows but images has 1"):
        bodies.BodyPoseData(part.images[:1], part.joints, part.visible[:1], part.identity[:1])


def test_mirrored_data_flips_pixels_and_labels(small_bodies):
    m = small_bodies.mirrored()
    np.testing.assert_array_equal(m.images[:, :, ::-1], small_bodies.images)
    np.testing.assert_allclose(m.mirrored().joints, small_bodies.joints, atol=1e-4)
    np.testing.assert_array_equal(m.visible[:, 0], small_bodies.visible[:, 5])


def test_rotation_angles_are_the_thesis_grid():
    angles = bodies.rotation_angles()
    assert len(angles) == 49 and angles[0] == -12 and angles[-1] == 12
    np.testing.assert_allclose(np.diff(angles), 0.5)


@pytest.mark.parametrize("angle", [10.0, -7.5, 90.0])
def test_a_rotated_joint_lands_on_the_rotated_marked_pixel(angle):
    r = bodies.rotate(_marked(), [angle])
    weight = r.images[0].astype(float).sum(-1)
    rows, cols = np.mgrid[:64, :64]
    centroid = [
        (weight * cols).sum() / weight.sum() + 0.5,
        (weight * rows).sum() / weight.sum() + 0.5,
    ]
    np.testing.assert_allclose(r.joints[0, 0], centroid, atol=0.05)
    # positive angles turn anticlockwise as shown: a point right of the centre moves up
    if angle > 0:
        assert r.joints[0, 0, 1] < 10.5 + 22 * np.sin(np.radians(angle))


def test_rotating_by_a_then_minus_a_gives_the_joints_back(small_bodies):
    some = small_bodies.subset(np.arange(4))
    there = bodies.rotate(some, [7.0])
    back = bodies.rotate(there, [-7.0])
    np.testing.assert_allclose(back.joints, some.joints, atol=1e-4)


def test_rotate_rows_fill_and_visibility(small_bodies):
    some = small_bodies.subset(np.arange(3))
    r = bodies.rotate(some, [-12.0, 0.0, 12.0], fill=bodies.IMAGENET_MEAN_RGB)
    assert len(r) == 9
    np.testing.assert_array_equal(r.identity, np.repeat(some.identity, 3))
    np.testing.assert_array_equal(r.images[1::3], some.images)  # 0°: the image itself
    np.testing.assert_allclose(r.joints[1::3], some.joints, atol=1e-5)
    np.testing.assert_array_equal(r.images[0, 0, 0], np.round(bodies.IMAGENET_MEAN_RGB))
    mean = bodies.rotate(some, [12.0], fill="mean")
    np.testing.assert_allclose(
        mean.images[0, 0, 0], some.images[0].reshape(-1, 3).mean(0), atol=0.51
    )
    zero = bodies.rotate(_marked((1, 62)), [45.0])  # a corner point leaves the image
    assert not zero.visible.any()


def test_rotate_names_bad_arguments(small_bodies):
    with pytest.raises(ValueError, match="fill"):
        bodies.rotate(small_bodies, [1.0], fill="median")
    with pytest.raises(ValueError, match="fill"):
        bodies.rotate(small_bodies, [1.0], fill=(0, 300, 0))
    with pytest.raises(ValueError, match="angles_deg"):
        bodies.rotate(small_bodies, [np.nan])
