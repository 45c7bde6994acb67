"""Forward kinematics in numpy (hri_workbench.activity.video.kinematics) against pybullet's."""

from __future__ import annotations

import numpy as np
import pybullet as p

from hri_workbench.activity.video.kinematics import body_frames, body_landmarks
from hri_workbench.data.humanoid import Humanoid


def test_numpy_kinematics_match_pybullet(client):
    rng = np.random.default_rng(0)
    h = Humanoid(client, height=1.63, build=1.1, seed=1)
    for _ in range(4):
        x, y, hd, ph, hy, st = rng.uniform([-3, 2, -4, 0, -1.6, 0], [3, 8, 4, 7, 1.6, 1.4])
        arms = rng.uniform(-1.0, 3.0, 6)
        h.set_pose(x, y, hd, walk_phase=ph, arms=arms, head_yaw=hy, stride=st)
        pos, rot = body_frames(1.63, 1.1, x, y, hd, ph, st, arms, hy)
        states = p.getLinkStates(h.body_id, list(range(17)), computeForwardKinematics=True,
                                 physicsClientId=client)  # fmt: skip
        np.testing.assert_allclose(pos[1:], [s[4] for s in states], atol=1e-5)
        R = np.array([p.getMatrixFromQuaternion(s[5]) for s in states]).reshape(-1, 3, 3)
        np.testing.assert_allclose(rot[1:], R, atol=1e-5)
        base = p.getBasePositionAndOrientation(h.body_id, physicsClientId=client)[0]
        np.testing.assert_allclose(pos[0], base, atol=1e-6)
    h.remove()


def test_body_frames_broadcast_over_poses():
    x = np.array([[0.0, 1.0, 2.0]])
    pos, rot = body_frames(1.7, 1.0, x, 5.0, 0.3, 0.0, 0.0, np.zeros(6), 0.0)
    assert pos.shape == (1, 3, 18, 3) and rot.shape == (1, 3, 18, 3, 3)
    # the same pose moved along x: every frame moves with it
    np.testing.assert_allclose(pos[0, 1] - pos[0, 0], np.tile([1.0, 0.0, 0.0], (18, 1)))


def test_landmarks_are_the_pybullet_humanoids(client, sim):
    seq = sim("A", seed=2, activities=["crossing", "talking"])
    lm = body_landmarks(seq)
    assert lm.shape == (seq.n_frames, seq.n_people, 18, 3)
    assert np.isnan(lm[~seq.present]).all() and np.isfinite(lm[seq.present]).all()
    t, i = np.argwhere(seq.in_view)[[0, -1]].T
    for tt, ii in zip(t, i, strict=True):
        hu = Humanoid(client, height=seq.body[ii, 0], build=seq.body[ii, 1], seed=0)
        hu.set_pose(*seq.position[tt, ii], seq.heading[tt, ii], walk_phase=seq.walk_phase[tt, ii],
                    arms=seq.arms[tt, ii], head_yaw=seq.head_yaw[tt, ii],
                    stride=seq.stride[tt, ii])  # fmt: skip
        np.testing.assert_allclose(hu.landmarks(), lm[tt, ii], atol=1e-5)
        hu.remove()
