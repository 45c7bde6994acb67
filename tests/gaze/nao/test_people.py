"""The people of the NAO gaze scene (hri_workbench.gaze.nao.people): Algorithm 3 on the floor."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from hri_workbench.gaze import motion
from hri_workbench.gaze.config import PeopleConfig
from hri_workbench.gaze.nao import people as pp
from hri_workbench.gaze.nao.people import Crowd, CrowdConfig

LIMIT = 1.4 * np.pi / 2
ALL = np.ones(3, dtype=bool)


def _angle(a):
    return np.angle(np.exp(1j * np.asarray(a)))


def test_people_stay_within_the_floor_region(client):
    crowd = Crowd(client, seed=1)
    rng = np.random.default_rng(0)
    assert crowd.config.azimuth_limit == pytest.approx(LIMIT)
    reached = []
    for _ in range(4):
        crowd.reset()
        assert 1 <= crowd.n <= 3
        for _ in range(150):
            head = (rng.uniform(-np.pi / 2, np.pi / 2), rng.uniform(-0.6, 0.5))
            crowd.step(None, np.ones(crowd.n, dtype=bool), head)
            a, r = crowd.azimuths, crowd.distances
            assert (np.abs(a) <= LIMIT + 1e-12).all()
            assert (r >= 0.8).all() and (r <= 3.5).all()
            np.testing.assert_allclose(crowd.positions, np.c_[r * np.cos(a), r * np.sin(a)])
            reached.append(np.abs(a).max())
        # the humanoids stand where the crowd says
        for h, xy in zip(crowd.humanoids, crowd.positions, strict=True):
            base = p.getBasePositionAndOrientation(h.body_id, physicsClientId=client)[0]
            np.testing.assert_allclose(base[:2], xy, atol=1e-6)
        assert crowd.landmarks().shape == (crowd.n, 18, 3)
        assert crowd.heads().shape == (crowd.n, 3)
    assert max(reached) > np.pi / 2  # people do go where the head cannot look


def test_people_never_seen_do_not_move(client):
    crowd = Crowd(client, CrowdConfig(n_persons_range=(3, 3)), seed=2)
    crowd.reset()
    start = crowd.positions
    for _ in range(100):
        moved = crowd.step(None, np.zeros(3, dtype=bool), (0.3, 0.1))
        assert not moved.any()
    np.testing.assert_array_equal(crowd.positions, start)
    # once seen, a person moves now and then (25 % or 85 %), the others still never
    crowd.step(None, np.array([True, False, False]), (0.0, 0.0))
    assert crowd.seen.tolist() == [True, False, False]
    moves = np.zeros(3)
    for _ in range(60):
        moves += crowd.step(None, np.zeros(3, dtype=bool), (0.0, 0.0))
    assert moves[0] >= 10 and moves[1] == moves[2] == 0
    np.testing.assert_array_equal(crowd.positions[1:], start[1:])


def test_people_in_view_move_95_percent_of_steps(client):
    crowd = Crowd(client, CrowdConfig(n_persons_range=(3, 3)), seed=3)
    moves = changed = total = 0
    for _ in range(3):
        crowd.reset()
        for _ in range(150):
            before = crowd.positions
            moved = crowd.step(None, ALL, (0.0, 0.0))
            change = np.linalg.norm(crowd.positions - before, axis=1) > 0
            assert not (change & ~moved).any()  # only a move changes a position
            moves += moved.sum()
            changed += change.sum()
            total += 3
    assert moves / total == pytest.approx(0.95, abs=0.025)  # 1350 draws: 3.9 σ
    assert changed / total == pytest.approx(moves / total, abs=0.01)


def test_speech_and_tau_are_part_1s():
    part1 = PeopleConfig()
    assert (pp.TAU, pp.SPEECH_START, pp.SPEECH_STOP) == (
        part1.tau,
        part1.speech_start,
        part1.speech_stop,
    )
    assert (CrowdConfig().tau, CrowdConfig().speech_start) == (part1.tau, part1.speech_start)
    assert pp.move_probabilities is motion.move_probabilities  # one rule for both scenes


@pytest.mark.parametrize(
    ("yaw", "azimuth", "expected"),
    [(0.6, 0.6, 0.85), (-0.9, 0.6, 0.25), (0.0, 1.9, 0.85)],
    ids=["near", "far", "unreachable"],
)
def test_seen_people_out_of_view_move_with_a1s_rates(client, yaw, azimuth, expected):
    # the head direction given in NAO's (yaw, pitch) is compared with the person's direction:
    # looking at the person (yaw = azimuth) is near, looking 1.5 rad away is far
    crowd = Crowd(client, CrowdConfig(n_persons_range=(1, 1)), seed=4)
    crowd.reset()
    pitch = -np.arctan2(crowd.heads()[0, 2] - pp.NAO_HEAD_HEIGHT, 2.0)
    moves = 0
    for _ in range(400):
        crowd.place([azimuth], [2.0], seen=True)
        moves += crowd.step(None, np.zeros(1, dtype=bool), (yaw, pitch))[0]
    assert moves / 400 == pytest.approx(expected, abs=0.07)  # ≥ 3.2 σ


def test_leaving_sideways_wraps_or_turns_back_with_equal_chance(client):
    crowd = Crowd(client, CrowdConfig(n_persons_range=(1, 1)), seed=5)
    crowd.reset()
    wraps = backs = 0
    for k in range(400):
        side = 1.0 if k % 2 else -1.0
        a0 = side * (LIMIT - 1e-3)
        crowd.place([a0], [2.0], velocities=[[side * 0.5, 0.0]], seen=True)
        moved = crowd.step(None, np.ones(1, dtype=bool), (0.0, 0.0))[0]
        a, v = crowd.azimuths[0], crowd.velocities[0]
        if not moved:
            continue
        if a == pytest.approx(-side * LIMIT, abs=1e-12) and np.sign(v[0]) == side:
            wraps += 1  # recreated on the other side, same velocity
        elif a == a0 and np.sign(v[0]) == -side:
            backs += 1  # going back towards the centre
        else:
            raise AssertionError(f"leaving at {a0:.3f}: went to {a:.3f} with velocity {v}")
    assert wraps + backs > 350
    assert wraps / (wraps + backs) == pytest.approx(0.5, abs=0.08)  # ≥ 3.2 σ
    # leaving in distance turns back, never wraps
    for r0, sign in ((3.5 - 1e-3, 1.0), (0.8 + 1e-3, -1.0)):
        for _ in range(20):
            crowd.place([0.3], [r0], velocities=[[0.0, sign * 0.5]], seen=True)
            if crowd.step(None, np.ones(1, dtype=bool), (0.0, 0.0))[0]:
                assert crowd.distances[0] == r0 and np.sign(crowd.velocities[0, 1]) == -sign


def test_nobody_one_or_two_speakers_per_episode(client):
    crowd = Crowd(client, seed=6)
    counts = np.zeros(4, dtype=int)
    statuses = set()
    for _ in range(150):
        crowd.reset()
        k = int(crowd.speakers.sum())
        counts[k] += 1
        assert k <= min(2, crowd.n)
        for _ in range(8):
            crowd.step(None, np.zeros(crowd.n, dtype=bool), (0.0, 0.0))
            assert not (crowd.speaking & ~crowd.speakers).any()
            statuses.update(crowd.speaking[crowd.speakers].tolist())
        assert len(crowd.body_ids) == crowd.n
        assert p.getNumBodies(physicsClientId=client) == crowd.n  # the last people removed
    assert counts[3] == 0 and (counts[:3] > 15).all()
    assert statuses == {True, False}  # speakers do fall silent and speak again


def _run(client, seed, steps=60):
    crowd = Crowd(client, seed=99)
    crowd.reset(np.random.default_rng(seed))
    inputs = np.random.default_rng(1)
    out = []
    for _ in range(steps):
        crowd.step(None, inputs.random(crowd.n) < 0.6, (inputs.uniform(-1, 1), 0.0))
        out.append(
            (crowd.positions, crowd.headings, crowd.speaking, crowd.landmarks(), crowd.heads())
        )
    crowd.reset()  # removes its humanoids before the next run
    for h in crowd.humanoids:
        h.remove()
    return out


def test_the_same_seed_gives_the_same_episode(client):
    first, again, other = _run(client, 7), _run(client, 7), _run(client, 8)
    for x, y in zip(first, again, strict=True):
        for u, v in zip(x, y, strict=True):
            np.testing.assert_array_equal(u, v)
    assert any(
        x[0].shape != y[0].shape or not np.array_equal(x[0], y[0])
        for x, y in zip(first, other, strict=True)
    )


def test_bodies_face_their_walk_or_mostly_the_robot_and_legs_swing(client):
    crowd = Crowd(client, CrowdConfig(n_persons_range=(3, 3)), seed=8)
    facing_walk, facing_robot, leg_spread_still, leg_spread_walk = [], [], [], []
    for _ in range(3):
        crowd.reset()
        for t in range(200):
            in_view = ALL if t % 40 < 20 else np.zeros(3, dtype=bool)
            before = crowd.positions
            moved = crowd.step(None, in_view, (0.0, 0.0))
            xy, heading = crowd.positions, crowd.headings
            lm = crowd.landmarks()
            spread = np.abs(lm[:, 10, 2] - lm[:, 13, 2])  # ankle heights differ when striding
            d = xy - before
            for i in range(3):
                walked = np.linalg.norm(d[i]) > 1e-3 and np.linalg.norm(d[i]) < 0.5
                if moved[i] and walked:
                    facing_walk.append(abs(_angle(heading[i] - np.arctan2(d[i, 1], d[i, 0]))))
                    leg_spread_walk.append(spread[i])
                elif not moved[i]:
                    facing_robot.append(abs(_angle(heading[i] - np.arctan2(-xy[i, 1], -xy[i, 0]))))
                    leg_spread_still.append(spread[i])
    facing_walk, facing_robot = np.array(facing_walk), np.array(facing_robot)
    assert np.median(facing_walk) < 0.3
    assert np.mean(facing_robot < np.pi / 3) > 0.5  # mostly towards the robot …
    assert np.mean(facing_robot > np.pi / 2) > 0.05  # … but back views occur
    assert np.max(leg_spread_still) < 1e-9 and np.mean(np.array(leg_spread_walk) > 0.02) > 0.5


def test_arms_gesture_smoothly(client):
    crowd = Crowd(client, CrowdConfig(n_persons_range=(2, 2)), seed=9)
    crowd.reset()
    wrists, jumps = [], []
    for _ in range(200):
        prev = crowd.arms
        crowd.step(None, np.zeros(2, dtype=bool), (0.0, 0.0))  # never seen: standing still
        jumps.append(np.abs(crowd.arms - prev).max())
        lm = crowd.landmarks()
        wrists.append(lm[:, [4, 7], 2] - lm[:, [2, 5], 2])  # wrist below / above shoulder
    wrists = np.array(wrists)
    assert max(jumps) <= crowd.config.arm_rate * crowd.config.dt + 1e-9  # no arm jumps
    assert wrists.max() - wrists.min() > 0.3  # the arms do move


def test_bad_arguments_are_named(client):
    crowd = Crowd(client, seed=10)
    crowd.reset()
    with pytest.raises(ValueError, match="seen_in_view"):
        crowd.step(None, np.ones(crowd.n + 1, dtype=bool), (0.0, 0.0))
    with pytest.raises(ValueError, match="head_direction"):
        crowd.step(None, np.ones(crowd.n, dtype=bool), (0.0, 0.0, 1.0))
    with pytest.raises(ValueError, match="n_persons_range"):
        CrowdConfig(n_persons_range=(0, 2))
    with pytest.raises(ValueError, match="distance_range"):
        CrowdConfig(distance_range=(2.0, 1.0))
    with pytest.raises(ValueError, match="body_shapes"):
        CrowdConfig(body_shapes=("giant",))
    with pytest.raises(TypeError, match="config must be a CrowdConfig"):
        Crowd(client, {"n_persons_range": (1, 1)})
    with pytest.raises(ValueError, match="azimuths"):
        crowd.place(np.full(crowd.n, 3.0), np.full(crowd.n, 2.0))
