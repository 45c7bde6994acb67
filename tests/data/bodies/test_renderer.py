"""Known answers of the body renderer: where the joints land, what hides them, mirror symmetry."""

from __future__ import annotations

import numpy as np

from hri_workbench.data import bodies

J = {name: k for k, name in enumerate(bodies.LSP_JOINTS)}
LEFT = [J[n] for n in ("left_ankle", "left_knee", "left_hip", "left_wrist", "left_elbow",
                       "left_shoulder")]  # fmt: skip
RIGHT = [J[n] for n in ("right_ankle", "right_knee", "right_hip", "right_wrist", "right_elbow",
                        "right_shoulder")]  # fmt: skip


def _body_mask(out, k=0):
    # the test background is a dark grey gradient (20–40); the person is brighter than that
    img = out["images"][k].astype(int)
    grey = (np.ptp(img, axis=-1) == 0) & (img[..., 0] <= 40)
    return ~grey


def test_frontal_person_fills_the_frame_around_its_joints(render_draws, frontal_draws):
    out = render_draws(frontal_draws())
    joints, mask = out["joints"][0], _body_mask(out)
    assert out["visible"][0].all()
    rows, cols = np.nonzero(mask)
    # the joints fill 0.8 of the side (the fill drawn), centred
    extent = np.ptp(joints, axis=0).max()
    assert abs(extent - 0.8 * 64) < 1.0
    np.testing.assert_allclose((joints.min(0) + joints.max(0)) / 2, [32, 32], atol=1.0)
    # every projected joint lies on the person's pixels (within one pixel)
    for x, y in joints:
        c, r = int(x), int(y)
        assert mask[max(r - 1, 0) : r + 2, max(c - 1, 0) : c + 2].any(), (x, y)
    # the person's pixels stay near the skeleton (hands, feet and head reach a little beyond)
    assert cols.min() > joints[:, 0].min() - 8 and cols.max() < joints[:, 0].max() + 8
    assert rows.min() >= joints[:, 1].min() - 1 and rows.max() < joints[:, 1].max() + 6


def test_frontal_view_puts_the_left_joints_on_the_image_right(render_draws, frontal_draws):
    joints = render_draws(frontal_draws())["joints"][0]
    assert np.all(joints[LEFT, 0] > joints[RIGHT, 0])
    assert joints[J["head_top"], 1] < joints[J["neck"], 1] < joints[J["right_hip"], 1]
    assert joints[J["right_hip"], 1] < joints[J["right_knee"], 1] < joints[J["right_ankle"], 1]
    # seen from behind, the sides swap
    back = render_draws(frontal_draws(heading=np.array([np.pi])))["joints"][0]
    assert np.all(back[LEFT, 0] < back[RIGHT, 0])


def test_a_raised_arm_puts_the_wrist_above_the_head(render_draws, frontal_draws):
    arms = np.radians([[170.0, 0.0, 0.0, 10.0, 10.0, 8.0]])  # left arm straight up
    joints = render_draws(frontal_draws(arms=arms))["joints"][0]
    assert joints[J["left_wrist"], 1] < joints[J["head_top"], 1]
    assert joints[J["right_wrist"], 1] > joints[J["right_elbow"], 1]


def test_side_view_hides_the_far_arm(render_draws, frontal_draws):
    # heading +90°: the person faces the image's left... their right side turns to the camera
    side = frontal_draws(heading=np.array([np.pi / 2]), camera=np.array([[4.0, 1.4, 0.8, 0, 0]]))
    out = render_draws(side)  # the camera at shoulder height: the throat shows above them
    visible = out["visible"][0]
    assert visible[J["right_elbow"]] and not visible[J["left_elbow"]]
    assert visible[J["head_top"]] and visible[J["neck"]]


def test_out_of_frame_joints_are_invisible(render_draws, frontal_draws):
    shifted = frontal_draws(camera=np.array([[4.0, 1.0, 0.8, 0.5, 0.0]]))  # shifted right by half
    out = render_draws(shifted)
    outside = out["joints"][0, :, 0] >= 64
    assert outside.any() and not out["visible"][0][outside].any()


def test_mirrored_image_labels_equal_the_mirrored_pose(render_draws, frontal_draws):
    draws = frontal_draws(
        heading=np.radians([35.0]),
        arms=np.radians([[90.0, 20.0, 30.0, 100.0, 40.0, 10.0]]),
        legs=np.radians([[25.0, -10.0, 30.0, 5.0]]),
        head_yaw=np.radians([20.0]),
        tilt=np.radians([[4.0, 3.0]]),
        camera=np.array([[3.0, 1.4, 0.8, 0.03, -0.02]]),
    )
    twin = frontal_draws(
        heading=-draws.heading,
        arms=draws.arms[:, [1, 0, 3, 2, 5, 4]],
        legs=draws.legs[:, [1, 0, 3, 2]],
        head_yaw=-draws.head_yaw,
        tilt=draws.tilt * [1, -1],
        camera=draws.camera * [1, 1, 1, -1, 1],
    )
    a, b = render_draws(draws), render_draws(twin)
    mirrored = bodies.mirror_joints(a["joints"][0], 64)
    np.testing.assert_allclose(mirrored, b["joints"][0], atol=1e-3)
    # the pictures agree too, but for a few pixels on the silhouette's edges
    flipped = a["images"][0][:, ::-1].astype(int)
    assert np.mean(np.abs(flipped - b["images"][0]).max(-1) > 30) < 0.05
