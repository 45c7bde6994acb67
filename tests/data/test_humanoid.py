"""Articulated humanoids for pybullet scenes (hri_workbench.data.humanoid)."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from hri_workbench.data import humanoid as hum
from hri_workbench.data.humanoid import BODY_SHAPES, LANDMARK_ORDER, Humanoid, visible_from
from hri_workbench.gaze import geometry as geo

J = {name: i for i, name in enumerate(LANDMARK_ORDER)}


@pytest.fixture
def client():
    cid = p.connect(p.DIRECT)
    yield cid
    p.disconnect(cid)


def _lowest_point(cid, body):
    n = p.getNumJoints(body, physicsClientId=cid)
    return min(p.getAABB(body, i, physicsClientId=cid)[0][2] for i in range(-1, n))


@pytest.mark.parametrize("height", [1.2, 1.7, 1.9])
def test_nose_at_093_of_the_height_and_feet_on_the_floor(client, height):
    h = Humanoid(client, height=height, seed=0)
    h.set_pose(0.4, -0.3, 1.0)
    lm = h.landmarks()
    assert lm[J["nose"], 2] == pytest.approx(0.93 * height, abs=0.01 * height)
    for ankle in ("left_ankle", "right_ankle"):
        assert 0.0 < lm[J[ankle], 2] < 0.06 * height
    assert _lowest_point(client, h.body_id) == pytest.approx(0.0, abs=0.015 * height)
    top = p.getAABB(h.body_id, hum.LINK_NAMES.index("head"), physicsClientId=client)[1][2]
    assert top == pytest.approx(height, abs=0.01 * height)
    # walking, the stance foot stays on the floor: the lower ankle keeps its standing height
    standing = lm[J["left_ankle"], 2]
    for phase in (0.7, 1.6, 2.5, 4.0, 5.5):
        h.set_pose(0.4, -0.3, 1.0, walk_phase=phase)
        ankles = h.landmarks()[[J["left_ankle"], J["right_ankle"]], 2]
        assert ankles.min() == pytest.approx(standing, abs=1e-6)


@pytest.mark.parametrize("heading", [0.0, 2.1, -2.8])
def test_set_pose_stands_at_xy_facing_the_heading(client, heading):
    h = Humanoid(client, seed=1)
    h.set_pose(1.3, -0.7, heading)
    lm = h.landmarks()
    np.testing.assert_allclose(lm[J["neck"], :2], [1.3, -0.7], atol=1e-6)
    forward = np.array([np.cos(heading), np.sin(heading)])
    left = np.array([-forward[1], forward[0]])
    ahead = lm[J["nose"], :2] - lm[J["neck"], :2]
    assert ahead @ forward > 0.08 and abs(ahead @ left) < 1e-6  # the nose is in front
    for part in ("shoulder", "hip", "eye", "ear"):
        side = (lm[J[f"left_{part}"], :2] - lm[J[f"right_{part}"], :2]) @ left
        assert side > 0.05, part  # the person's left is to the left of their heading
    # the head turns relative to the body, to the person's left for a positive yaw
    h.set_pose(1.3, -0.7, heading, head_yaw=0.8)
    lm = h.landmarks()
    d = lm[J["nose"], :2] - h.head()[:2]
    assert np.arctan2(d[1], d[0]) == pytest.approx(np.angle(np.exp(1j * (heading + 0.8))), abs=1e-3)
    np.testing.assert_allclose(lm[J["neck"], :2], [1.3, -0.7], atol=1e-6)


def test_eighteen_landmarks_in_the_openpose_order_on_their_links(client):
    assert LANDMARK_ORDER == geo.LANDMARKS
    h = Humanoid(client, seed=2)
    h.set_pose(0.0, 0.0, 0.0)
    lm, links = h.landmarks(), h.landmark_links()
    assert lm.shape == (18, 3) and links.shape == (18,)
    assert np.issubdtype(links.dtype, np.integer)
    names = [hum.LINK_NAMES[i] for i in links]
    for landmark, link in zip(LANDMARK_ORDER, names, strict=True):
        if landmark in ("nose", "left_eye", "right_eye", "left_ear", "right_ear"):
            assert link == "head"
        elif landmark != "neck":
            assert link.split("_")[0] == landmark.split("_")[0]  # the same side
    # each landmark lies in (the bounding box of) the pybullet link it is said to be on
    for j, i in enumerate(links):
        lo, hi = p.getAABB(h.body_id, int(i), physicsClientId=client)
        assert (lm[j] >= np.array(lo) - 0.005).all() and (lm[j] <= np.array(hi) + 0.005).all()
    z = lm[:, 2]
    assert z[J["right_eye"]] > z[J["nose"]] > z[J["neck"]]
    for side in ("left", "right"):
        assert z[J[f"{side}_shoulder"]] > z[J[f"{side}_elbow"]] > z[J[f"{side}_wrist"]]
        assert z[J[f"{side}_hip"]] > z[J[f"{side}_knee"]] > z[J[f"{side}_ankle"]]
        assert lm[J[f"{side}_ear"], 0] < lm[J[f"{side}_eye"], 0]  # ears behind the eyes
    # the nose, eyes and ears lie on the head sphere's surface
    r = np.linalg.norm(lm[list(geo.FACE)] - h.head(), axis=1)
    np.testing.assert_allclose(r, h.head_radius, rtol=1e-6)
    # the landmarks follow their links: an arm's move moves its elbow and wrist only
    h.set_pose(0.0, 0.0, 0.0, arms=(1.2, 0.0, 0.5, 0.0))
    moved = np.linalg.norm(h.landmarks() - lm, axis=1) > 1e-6
    assert set(np.flatnonzero(moved)) == {J["left_elbow"], J["left_wrist"]}


def test_eyes_seen_from_behind_are_hidden_by_the_head(client):
    h = Humanoid(client, height=1.75, seed=3)
    x, y, heading = 1.0, 2.0, 0.7
    h.set_pose(x, y, heading)
    lm = h.landmarks()
    forward = np.array([np.cos(heading), np.sin(heading), 0.0])
    head = h.head()
    behind, front = head - 1.5 * forward, head + 1.5 * forward
    eyes = lm[[J["left_eye"], J["right_eye"]]]
    for eye in eyes:
        hit = p.rayTest(tuple(behind), tuple(eye), physicsClientId=client)[0]
        assert hit[0] == h.body_id and hit[1] == hum.LINK_NAMES.index("head")
        assert np.linalg.norm(np.array(hit[3]) - eye) > 0.15  # stopped at the back of the head
    assert not visible_from(client, behind, eyes).any()
    assert visible_from(client, front, eyes).all()
    assert not h.visibility(behind)[list(geo.FACE[:3])].any()  # nose and eyes
    assert h.visibility(front)[list(geo.FACE)].all()
    # from the person's left, the right eye and ear are hidden, the left ones seen
    side = head + 1.5 * np.array([-forward[1], forward[0], 0.0])
    vis = h.visibility(side)
    assert vis[J["left_eye"]] and vis[J["left_ear"]]
    assert not vis[J["right_eye"]] and not vis[J["right_ear"]]
    # another person in between hides everything on the line of sight
    other = Humanoid(client, seed=4)
    other.set_pose(*(head + 0.7 * forward)[:2], heading + np.pi)
    assert not h.visibility(front)[list(geo.FACE)].any()


def test_walk_phase_swings_the_legs(client):
    h = Humanoid(client, seed=5)
    heading = -1.0
    forward = np.array([np.cos(heading), np.sin(heading)])
    h.set_pose(0.5, 0.5, heading, walk_phase=0.0)
    still = h.landmarks()
    h.set_pose(0.5, 0.5, heading, walk_phase=np.pi / 2)
    step = h.landmarks()
    la, ra = J["left_ankle"], J["right_ankle"]
    assert np.linalg.norm(step[la] - still[la]) > 0.1
    assert np.linalg.norm(step[ra] - still[ra]) > 0.1
    assert (step[la, :2] - step[ra, :2]) @ forward > 0.3  # the left foot ahead
    assert step[ra, 2] > step[la, 2] + 0.05  # the trailing foot lifts
    h.set_pose(0.5, 0.5, heading, walk_phase=3 * np.pi / 2)
    assert (h.landmarks()[ra, :2] - h.landmarks()[la, :2]) @ forward > 0.3
    # stride 0 stands whatever the phase
    h.set_pose(0.5, 0.5, heading, walk_phase=1.0, stride=0.0)
    np.testing.assert_allclose(h.landmarks(), still, atol=1e-9)


def test_body_shapes_have_different_widths_and_heights(client):
    widths, heights = {}, {}
    for name in BODY_SHAPES:
        h = Humanoid.from_shape(client, name, seed=0)
        lm = h.landmarks()
        widths[name] = np.linalg.norm(lm[J["left_shoulder"]] - lm[J["right_shoulder"]])
        torso = p.getAABB(h.body_id, hum.LINK_NAMES.index("torso"), physicsClientId=client)
        widths[name + "_torso"] = torso[1][1] - torso[0][1]
        heights[name] = p.getAABB(h.body_id, 2, physicsClientId=client)[1][2]
        h.remove()
    assert widths["broad"] > 1.25 * widths["slim"]
    assert widths["broad_torso"] > 1.25 * widths["slim_torso"]
    assert heights["child"] < 0.75 * heights["average"]
    assert len({round(w, 4) for w in widths.values()}) > len(BODY_SHAPES)
    b = Humanoid(client, height=1.7, build=1.2).landmarks()
    s = Humanoid(client, height=1.7, build=0.8).landmarks()
    assert b[J["nose"], 2] == pytest.approx(s[J["nose"], 2])  # build changes widths only
    w = [np.linalg.norm(x[J["left_hip"]] - x[J["right_hip"]]) for x in (b, s)]
    assert w[0] == pytest.approx(1.5 * w[1])


def test_remove_takes_the_body_out_of_the_scene(client):
    h = Humanoid(client, seed=6)
    keep = Humanoid(client, seed=7)
    body = h.body_id
    assert p.getNumBodies(physicsClientId=client) == 2
    h.remove()
    ids = [p.getBodyUniqueId(i, physicsClientId=client) for i in range(2 - 1)]
    assert body not in ids and keep.body_id in ids and h.body_id is None
    h.remove()  # idempotent
    assert p.getNumBodies(physicsClientId=client) == 1


def test_same_seed_same_looks_and_bad_arguments(client):
    a, b = Humanoid(client, seed=8), Humanoid(client, seed=8)
    assert a.colour == b.colour and a.skin == b.skin and a.trousers == b.trousers
    with pytest.raises(ValueError, match="arms"):
        a.set_pose(0.0, 0.0, 0.0, arms=(0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match=r"height must be a real number in \[0.5, 2.5\], got 4.0"):
        Humanoid(client, height=4.0)
    with pytest.raises(ValueError, match=r"build must be a real number in \[0.5, 2\], got 0.2"):
        Humanoid(client, build=0.2)
    with pytest.raises(ValueError, match="shape"):
        Humanoid.from_shape(client, "giant")
    with pytest.raises(ValueError, match="points"):
        visible_from(client, (0, 0, 1), np.zeros((3, 2)))
