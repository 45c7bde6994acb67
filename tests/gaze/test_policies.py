"""Handcrafted gaze policies of Table 3.5 (§3.6.5), on observations built by hand."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.gaze import geometry as g
from hri_workbench.gaze.policies import (
    HANDCRAFTED,
    BanAudio,
    BanBody,
    BanCenter,
    BanPolicy,
    BanRand,
    BennewitzPolicy,
    RandomPolicy,
)

STAY, LEFT, UP, RIGHT, DOWN = range(5)
K, L = g.GRID
VIEW_HEIGHT = 2 * g.VIEW_HALF[1]
assert g.ACTIONS == ("stay", "left", "up", "right", "down")


CENTRE = (K // 2, L // 2)  # (3, 2): the view's centre cell


# ---------------------------------------------------------------------------- Ban et al. [6]


@pytest.mark.parametrize("cls", [BanRand, BanCenter, BanBody, BanAudio, BennewitzPolicy])
def test_faces_are_centred(cls, make_obs):
    theta = np.zeros((4, 2))
    obs = make_obs(theta, faces=[[(4, 2)], [(3, 1)], [CENTRE], [(2, 2)]])
    policy = cls(seed=0)
    policy.reset(obs)
    assert policy.act(obs).tolist() == [RIGHT, UP, STAY, LEFT]


def test_infinite_target_is_the_face_position(make_obs):
    theta = np.array([[0.2, -0.1], [0.2, -0.1]])
    obs = make_obs(theta, faces=[[(5, 1)], [(5, 1), (1, 3)]])
    policy = BanRand(seed=0)
    policy.reset(obs)
    target = policy.act_target(obs)
    centres = g.cell_centres(obs["motor"][0])
    np.testing.assert_allclose(target[0], centres[5, 1], atol=1e-6)
    np.testing.assert_allclose(target[1], (centres[5, 1] + centres[1, 3]) / 2, atol=1e-6)
    assert g.in_view(target[0], theta[0])


def test_limbs_alone_are_not_faces(make_obs):
    obs = make_obs([[0.0, 0.0]], faces=[[(5, 2)]], limbs=[[(1, 4)]])
    policy = BanBody(seed=0)
    policy.reset(obs)
    assert policy.act(obs).tolist() == [RIGHT]  # the face wins over the limb


def test_audio_turns_towards_the_last_speaker_and_forgets_on_reset_done(make_obs):
    n = 40
    theta = np.zeros((n, 2))
    policy = BanAudio(seed=1)
    first = make_obs(theta, audio=[[1]] * n)  # speech on the left (column 1)
    policy.reset(first)
    assert (policy.act(first) == LEFT).all()
    # nothing heard nor seen now: still towards the remembered speaker
    assert (policy.act(make_obs(theta)) == LEFT).all()
    target = policy.act_target(make_obs(theta))
    np.testing.assert_allclose(target[:, 0], g.audio_column_centres()[1])
    np.testing.assert_allclose(target[:, 1], theta[:, 1])  # no elevation: keep v
    # the episodes of half the envs end: their memory goes, the others keep it
    done = np.arange(n) % 2 == 0
    policy.reset_done(done, make_obs(theta))
    actions = policy.act(make_obs(theta))
    assert (actions[~done] == LEFT).all()
    assert len(set(actions[done].tolist())) > 1  # Rand: no speech yet in the new episode


def test_audio_without_any_speech_is_random(make_obs):
    theta = np.zeros((60, 2))
    policy = BanAudio(seed=2)
    policy.reset(make_obs(theta))
    assert set(policy.act(make_obs(theta)).tolist()) == set(range(5))


def test_audio_keeps_the_latest_speaker(make_obs):
    theta = np.zeros((1, 2))
    policy = BanAudio(seed=0)
    policy.reset(make_obs(theta))
    policy.act(make_obs(theta, audio=[[0]]))
    policy.act(make_obs(theta, audio=[[6]]))
    assert policy.act(make_obs(theta)).tolist() == [RIGHT]


def test_body_looks_up_at_a_limb(make_obs):
    theta = np.array([[0.1, -0.4], [-0.3, 0.2]])
    obs = make_obs(theta, limbs=[[(2, 4), (3, 3)], [(6, 0)]])
    policy = BanBody(seed=0)
    policy.reset(obs)
    assert policy.act(obs).tolist() == [UP, UP]
    np.testing.assert_allclose(
        policy.act_target(obs), theta + np.array([0.0, VIEW_HEIGHT]), atol=1e-6
    )


def test_body_jump_length_is_a_parameter(make_obs):
    theta = np.array([[0.1, -0.4]])
    obs = make_obs(theta, limbs=[[(2, 4)]])
    policy = BanBody(seed=0, up_jump=g.STEP[1])
    policy.reset(obs)
    np.testing.assert_allclose(policy.act_target(obs), theta + np.array([0.0, g.STEP[1]]))
    assert policy.act(obs).tolist() == [UP]
    with pytest.raises(ValueError):
        BanBody(up_jump=0.0)


def test_body_without_limbs_is_random(make_obs):
    theta = np.zeros((60, 2))
    policy = BanBody(seed=3)
    policy.reset(make_obs(theta))
    assert set(policy.act(make_obs(theta)).tolist()) == set(range(5))


def test_center_goes_towards_the_acoustic_centre(make_obs):
    theta = np.array([[0.5, -0.3], [0.1, 0.6], [-0.7, 0.0], [0.0, -0.9], [0.02, -0.01]])
    obs = make_obs(theta)
    policy = BanCenter(seed=0)
    policy.reset(obs)
    assert policy.act(obs).tolist() == [LEFT, DOWN, RIGHT, UP, STAY]
    np.testing.assert_allclose(policy.act_target(obs), 0.0)


@pytest.mark.parametrize("cls", [BanRand, RandomPolicy])
def test_rand_is_seeded_and_covers_all_actions(cls, make_obs):
    theta = np.zeros((8, 2))
    obs = make_obs(theta)

    def run(seed):
        policy = cls(seed=seed)
        policy.reset(obs)
        return np.stack([policy.act(obs) for _ in range(50)])

    a, b, c = run(7), run(7), run(8)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert set(np.unique(a).tolist()) == set(range(5))
    counts = np.bincount(a.ravel(), minlength=5) / a.size
    assert counts.min() > 0.1  # uniform over 5 (400 draws)


def test_rand_infinite_speed_is_one_random_step(make_obs):
    theta = np.zeros((200, 2))
    policy = BanRand(seed=0)
    policy.reset(make_obs(theta))
    step = policy.act_target(make_obs(theta)) - theta
    deltas = g.action_deltas()
    matches = np.isclose(step[:, None, :], deltas[None], atol=1e-9).all(-1)
    assert matches.any(axis=1).all()
    assert matches.any(axis=0).all()  # every action drawn


def test_registry_and_fallback_names():
    assert list(HANDCRAFTED) == ["Ban+Rand", "Ban+Center", "Ban+Body", "Ban+Audio", "Bennewitz"]
    for name, cls in HANDCRAFTED.items():
        assert cls(seed=0).name == name
    assert BanPolicy("audio").fallback == "audio"
    with pytest.raises(ValueError):
        BanPolicy("nowhere")


# -------------------------------------------------------------------- Bennewitz et al. [13]


def test_bennewitz_turns_towards_speech_outside_the_view(make_obs):
    theta = np.zeros((3, 2))
    # a visible face at the centre; speech far right / far left / nowhere
    obs = make_obs(theta, faces=[[CENTRE]] * 3, audio=[[6], [0], []])
    policy = BennewitzPolicy(seed=0)
    policy.reset(obs)
    assert policy.act(obs).tolist() == [RIGHT, LEFT, STAY]
    target = BennewitzPolicy(seed=0).act_target(obs)
    np.testing.assert_allclose(target[:2, 0], g.audio_column_centres()[[6, 0]])


def test_bennewitz_ignores_speech_in_view_when_faces_are_visible(make_obs):
    theta = np.zeros((1, 2))
    obs = make_obs(theta, faces=[[(4, 2)]], audio=[[3]])  # column 3: centre u = 0, in view
    policy = BennewitzPolicy(seed=0)
    policy.reset(obs)
    assert policy.act(obs).tolist() == [RIGHT]


def test_bennewitz_centres_visible_faces_without_speech(make_obs):
    theta = np.array([[0.3, 0.2], [0.3, 0.2]])
    obs = make_obs(theta, faces=[[(1, 1)], [(3, 4)]])
    policy = BennewitzPolicy(seed=0)
    policy.reset(obs)
    assert policy.act(obs).tolist() == [LEFT, DOWN]
    centres = g.cell_centres(obs["motor"])
    np.testing.assert_allclose(
        BennewitzPolicy(seed=0).act_target(obs), [centres[0, 1, 1], centres[1, 3, 4]], atol=1e-6
    )


def test_bennewitz_returns_to_the_last_seen_face(make_obs):
    n = 30
    theta = np.zeros((n, 2))
    policy = BennewitzPolicy(seed=0)
    seen = make_obs(theta, faces=[[(6, 2)]] * n)  # a face at the view's right edge
    policy.reset(seen)
    assert (policy.act(seen) == RIGHT).all()
    face = g.cell_centres(seen["motor"][0])[6, 2]
    # the face leaves the view: go back to where it was last seen
    for _ in range(3):
        assert (policy.act(make_obs(theta)) == RIGHT).all()
    np.testing.assert_allclose(policy.act_target(make_obs(theta)), np.tile(face, (n, 1)), atol=1e-6)
    # there, and nobody: the memory is given up for random search
    at_face = np.tile(face, (n, 1))
    assert len(set(policy.act(make_obs(at_face)).tolist())) > 1
    # an ended episode forgets too
    policy2 = BennewitzPolicy(seed=0)
    policy2.reset(seen)
    policy2.act(seen)
    policy2.reset_done(np.ones(n, dtype=bool), make_obs(theta))
    assert len(set(policy2.act(make_obs(theta)).tolist())) > 1


def test_bennewitz_searches_vertically_at_the_speech_position(make_obs):
    n = 40
    policy = BennewitzPolicy(seed=4)
    # nobody ever seen, speech in column 3 (u = 0): first go there horizontally ...
    far = np.tile([[-0.6, 0.1]], (n, 1))
    policy.reset(make_obs(far))
    assert (policy.act(make_obs(far, audio=[[3]] * n)) == RIGHT).all()
    # ... then move randomly up or down along that column
    here = np.tile([[0.0, 0.1]], (n, 1))
    actions = np.concatenate([policy.act(make_obs(here, audio=[[3]] * n)) for _ in range(5)])
    assert set(actions.tolist()) == {UP, DOWN}
    jumps = policy.act_target(make_obs(here, audio=[[3]] * n)) - here
    np.testing.assert_allclose(jumps[:, 0], 0.0, atol=1e-9)
    np.testing.assert_allclose(np.abs(jumps[:, 1]), VIEW_HEIGHT, atol=1e-6)
    short = BennewitzPolicy(seed=4, walk_jump=g.STEP[1])
    short.reset(make_obs(here))
    jumps = short.act_target(make_obs(here, audio=[[3]] * n)) - here
    np.testing.assert_allclose(np.abs(jumps[:, 1]), g.STEP[1], atol=1e-6)
    # at the top of the field the walk goes down
    top = np.tile([[0.0, 1.0]], (n, 1))
    assert (policy.act(make_obs(top, audio=[[3]] * n)) == DOWN).all()


def test_bennewitz_uses_the_remembered_height_of_a_person(make_obs):
    theta = np.array([[0.0, 0.5]])
    seen = make_obs(theta, faces=[[(3, 0)]])  # a face at u = 0 (audio column 3), high up
    face = g.cell_centres(seen["motor"][0])[3, 0]
    policy = BennewitzPolicy(seed=0)
    policy.reset(seen)
    policy.act(seen)
    away = np.array([[-0.8, -0.5]])
    target = policy.act_target(make_obs(away, audio=[[3]]))
    np.testing.assert_allclose(target[0], [g.audio_column_centres()[3], face[1]], atol=1e-6)


# ------------------------------------------------------------------------------- consistency


def _random_obs(rng, n):
    theta = rng.uniform(-1, 1, size=(n, 2))
    visual = (rng.random((n, K, L, g.J)) < 0.01).astype(np.int8)
    visual[rng.random(n) < 0.4] = 0
    audio = np.zeros((n, K, L), dtype=np.int8)
    speak = rng.random(n) < 0.3
    audio[speak, rng.integers(0, K, size=speak.sum())] = 1
    return {"motor": theta.astype(np.float32), "visual": visual, "audio": audio}


@pytest.mark.parametrize("name", [*HANDCRAFTED, "Random"])
def test_equal_speed_action_moves_closer_to_the_target(name):
    cls = HANDCRAFTED.get(name, RandomPolicy)
    rng = np.random.default_rng(0)
    acting, aiming = cls(seed=5), cls(seed=5)  # same seed, same decisions
    n = 64
    first = _random_obs(rng, n)
    acting.reset(first)
    aiming.reset(first)
    deltas = g.action_deltas()
    for _ in range(20):
        obs = _random_obs(rng, n)
        theta = obs["motor"].astype(np.float64)
        action = acting.act(obs)
        target = aiming.target(obs)
        before = np.linalg.norm(target - theta, axis=1)
        after = np.linalg.norm(target - (theta + deltas[action]), axis=1)
        moving = action != STAY
        assert (after[moving] < before[moving]).all()
        assert (np.abs(target - theta)[~moving] <= 0.5 * g.STEP + 1e-9).all()
