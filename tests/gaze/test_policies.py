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
    evaluate_policy,
)

STAY, LEFT, UP, RIGHT, DOWN = range(5)
K, L = g.GRID
NOSE, LEFT_EYE, KNEE, WRIST = 0, 15, 9, 4
VIEW_HEIGHT = 2 * g.VIEW_HALF[1]
assert g.ACTIONS == ("stay", "left", "up", "right", "down")


def make_obs(thetas, faces=None, limbs=None, audio=None):
    """Observations of n envs: ``faces``/``limbs`` per env a list of visual cells (k, l),
    ``audio`` per env a list of lit audio columns."""
    thetas = np.asarray(thetas, dtype=np.float32).reshape(-1, 2)
    n = thetas.shape[0]
    visual = np.zeros((n, K, L, g.J), dtype=np.int8)
    sound = np.zeros((n, K, L), dtype=np.int8)
    for i in range(n):
        for k, l in (faces or [[]] * n)[i]:  # noqa: E741
            visual[i, k, l, NOSE] = 1
            visual[i, k, l, LEFT_EYE] = 1
        for k, l in (limbs or [[]] * n)[i]:  # noqa: E741
            visual[i, k, l, KNEE] = 1
            visual[i, k, l, WRIST] = 1
        for k in (audio or [[]] * n)[i]:
            sound[i, k, :] = 1
    return {"motor": thetas, "visual": visual, "audio": sound}


def empty(thetas):
    return make_obs(thetas)


CENTRE = (K // 2, L // 2)  # (3, 2): the view's centre cell


# ---------------------------------------------------------------------------- Ban et al. [6]


@pytest.mark.parametrize("cls", [BanRand, BanCenter, BanBody, BanAudio, BennewitzPolicy])
def test_faces_are_centred(cls):
    theta = np.zeros((4, 2))
    obs = make_obs(theta, faces=[[(4, 2)], [(3, 1)], [CENTRE], [(2, 2)]])
    policy = cls(seed=0)
    policy.reset(obs)
    assert policy.act(obs).tolist() == [RIGHT, UP, STAY, LEFT]


def test_infinite_target_is_the_face_position():
    theta = np.array([[0.2, -0.1], [0.2, -0.1]])
    obs = make_obs(theta, faces=[[(5, 1)], [(5, 1), (1, 3)]])
    policy = BanRand(seed=0)
    policy.reset(obs)
    target = policy.act_target(obs)
    centres = g.cell_centres(obs["motor"][0])
    np.testing.assert_allclose(target[0], centres[5, 1], atol=1e-6)
    np.testing.assert_allclose(target[1], (centres[5, 1] + centres[1, 3]) / 2, atol=1e-6)
    assert g.in_view(target[0], theta[0])


def test_limbs_alone_are_not_faces():
    obs = make_obs([[0.0, 0.0]], faces=[[(5, 2)]], limbs=[[(1, 4)]])
    policy = BanBody(seed=0)
    policy.reset(obs)
    assert policy.act(obs).tolist() == [RIGHT]  # the face wins over the limb


def test_audio_turns_towards_the_last_speaker_and_forgets_on_reset_done():
    n = 40
    theta = np.zeros((n, 2))
    policy = BanAudio(seed=1)
    first = make_obs(theta, audio=[[1]] * n)  # speech on the left (column 1)
    policy.reset(first)
    assert (policy.act(first) == LEFT).all()
    # nothing heard nor seen now: still towards the remembered speaker
    assert (policy.act(empty(theta)) == LEFT).all()
    target = policy.act_target(empty(theta))
    np.testing.assert_allclose(target[:, 0], g.audio_column_centres()[1])
    np.testing.assert_allclose(target[:, 1], theta[:, 1])  # no elevation: keep v
    # the episodes of half the envs end: their memory goes, the others keep it
    done = np.arange(n) % 2 == 0
    policy.reset_done(done, empty(theta))
    actions = policy.act(empty(theta))
    assert (actions[~done] == LEFT).all()
    assert len(set(actions[done].tolist())) > 1  # Rand: no speech yet in the new episode


def test_audio_without_any_speech_is_random():
    theta = np.zeros((60, 2))
    policy = BanAudio(seed=2)
    policy.reset(empty(theta))
    assert set(policy.act(empty(theta)).tolist()) == set(range(5))


def test_audio_keeps_the_latest_speaker():
    theta = np.zeros((1, 2))
    policy = BanAudio(seed=0)
    policy.reset(empty(theta))
    policy.act(make_obs(theta, audio=[[0]]))
    policy.act(make_obs(theta, audio=[[6]]))
    assert policy.act(empty(theta)).tolist() == [RIGHT]


def test_body_looks_up_at_a_limb():
    theta = np.array([[0.1, -0.4], [-0.3, 0.2]])
    obs = make_obs(theta, limbs=[[(2, 4), (3, 3)], [(6, 0)]])
    policy = BanBody(seed=0)
    policy.reset(obs)
    assert policy.act(obs).tolist() == [UP, UP]
    np.testing.assert_allclose(
        policy.act_target(obs), theta + np.array([0.0, VIEW_HEIGHT]), atol=1e-6
    )


def test_body_jump_length_is_a_parameter():
    theta = np.array([[0.1, -0.4]])
    obs = make_obs(theta, limbs=[[(2, 4)]])
    policy = BanBody(seed=0, up_jump=g.STEP[1])
    policy.reset(obs)
    np.testing.assert_allclose(policy.act_target(obs), theta + np.array([0.0, g.STEP[1]]))
    assert policy.act(obs).tolist() == [UP]
    with pytest.raises(ValueError):
        BanBody(up_jump=0.0)


def test_body_without_limbs_is_random():
    theta = np.zeros((60, 2))
    policy = BanBody(seed=3)
    policy.reset(empty(theta))
    assert set(policy.act(empty(theta)).tolist()) == set(range(5))


def test_center_goes_towards_the_acoustic_centre():
    theta = np.array([[0.5, -0.3], [0.1, 0.6], [-0.7, 0.0], [0.0, -0.9], [0.02, -0.01]])
    obs = empty(theta)
    policy = BanCenter(seed=0)
    policy.reset(obs)
    assert policy.act(obs).tolist() == [LEFT, DOWN, RIGHT, UP, STAY]
    np.testing.assert_allclose(policy.act_target(obs), 0.0)


@pytest.mark.parametrize("cls", [BanRand, RandomPolicy])
def test_rand_is_seeded_and_covers_all_actions(cls):
    theta = np.zeros((8, 2))
    obs = empty(theta)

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


def test_rand_infinite_speed_is_one_random_step():
    theta = np.zeros((200, 2))
    policy = BanRand(seed=0)
    policy.reset(empty(theta))
    step = policy.act_target(empty(theta)) - theta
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


def test_bennewitz_turns_towards_speech_outside_the_view():
    theta = np.zeros((3, 2))
    # a visible face at the centre; speech far right / far left / nowhere
    obs = make_obs(theta, faces=[[CENTRE]] * 3, audio=[[6], [0], []])
    policy = BennewitzPolicy(seed=0)
    policy.reset(obs)
    assert policy.act(obs).tolist() == [RIGHT, LEFT, STAY]
    target = BennewitzPolicy(seed=0).act_target(obs)
    np.testing.assert_allclose(target[:2, 0], g.audio_column_centres()[[6, 0]])


def test_bennewitz_ignores_speech_in_view_when_faces_are_visible():
    theta = np.zeros((1, 2))
    obs = make_obs(theta, faces=[[(4, 2)]], audio=[[3]])  # column 3: centre u = 0, in view
    policy = BennewitzPolicy(seed=0)
    policy.reset(obs)
    assert policy.act(obs).tolist() == [RIGHT]


def test_bennewitz_centres_visible_faces_without_speech():
    theta = np.array([[0.3, 0.2], [0.3, 0.2]])
    obs = make_obs(theta, faces=[[(1, 1)], [(3, 4)]])
    policy = BennewitzPolicy(seed=0)
    policy.reset(obs)
    assert policy.act(obs).tolist() == [LEFT, DOWN]
    centres = g.cell_centres(obs["motor"])
    np.testing.assert_allclose(
        BennewitzPolicy(seed=0).act_target(obs), [centres[0, 1, 1], centres[1, 3, 4]], atol=1e-6
    )


def test_bennewitz_returns_to_the_last_seen_face():
    n = 30
    theta = np.zeros((n, 2))
    policy = BennewitzPolicy(seed=0)
    seen = make_obs(theta, faces=[[(6, 2)]] * n)  # a face at the view's right edge
    policy.reset(seen)
    assert (policy.act(seen) == RIGHT).all()
    face = g.cell_centres(seen["motor"][0])[6, 2]
    # the face leaves the view: go back to where it was last seen
    for _ in range(3):
        assert (policy.act(empty(theta)) == RIGHT).all()
    np.testing.assert_allclose(policy.act_target(empty(theta)), np.tile(face, (n, 1)), atol=1e-6)
    # there, and nobody: the memory is given up for random search
    at_face = np.tile(face, (n, 1))
    assert len(set(policy.act(empty(at_face)).tolist())) > 1
    # an ended episode forgets too
    policy2 = BennewitzPolicy(seed=0)
    policy2.reset(seen)
    policy2.act(seen)
    policy2.reset_done(np.ones(n, dtype=bool), empty(theta))
    assert len(set(policy2.act(empty(theta)).tolist())) > 1


def test_bennewitz_searches_vertically_at_the_speech_position():
    n = 40
    policy = BennewitzPolicy(seed=4)
    # nobody ever seen, speech in column 3 (u = 0): first go there horizontally ...
    far = np.tile([[-0.6, 0.1]], (n, 1))
    policy.reset(empty(far))
    assert (policy.act(make_obs(far, audio=[[3]] * n)) == RIGHT).all()
    # ... then move randomly up or down along that column
    here = np.tile([[0.0, 0.1]], (n, 1))
    actions = np.concatenate([policy.act(make_obs(here, audio=[[3]] * n)) for _ in range(5)])
    assert set(actions.tolist()) == {UP, DOWN}
    jumps = policy.act_target(make_obs(here, audio=[[3]] * n)) - here
    np.testing.assert_allclose(jumps[:, 0], 0.0, atol=1e-9)
    np.testing.assert_allclose(np.abs(jumps[:, 1]), VIEW_HEIGHT, atol=1e-6)
    short = BennewitzPolicy(seed=4, walk_jump=g.STEP[1])
    short.reset(empty(here))
    jumps = short.act_target(make_obs(here, audio=[[3]] * n)) - here
    np.testing.assert_allclose(np.abs(jumps[:, 1]), g.STEP[1], atol=1e-6)
    # at the top of the field the walk goes down
    top = np.tile([[0.0, 1.0]], (n, 1))
    assert (policy.act(make_obs(top, audio=[[3]] * n)) == DOWN).all()


def test_bennewitz_uses_the_remembered_height_of_a_person():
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


# ------------------------------------------------------------------------ evaluation loop


class _ToyEnv:
    """A stand-in vector env: a face in the centre cell every other step, episodes of 3
    steps that reset in the same step (the gaze contract's autoreset)."""

    def __init__(self, n_envs=2):
        self.num_envs = n_envs
        self.t = 0
        self.commands = []

    def _obs(self):
        faces = [[CENTRE]] * self.num_envs if self.t % 2 == 0 else None
        return make_obs(np.zeros((self.num_envs, 2)), faces=faces)

    def reset(self, seed=None):
        self.t = 0
        return self._obs(), {}

    def _step(self):
        self.t += 1
        faces = np.full(self.num_envs, self.t % 2 == 0, dtype=np.int64)
        speaker = np.zeros(self.num_envs, dtype=bool)
        speaker[0] = True
        reward = faces + 0.5 * speaker
        ended = np.zeros(self.num_envs, dtype=bool)
        ended[0] = self.t % 3 == 0
        info = {"faces": faces, "persons": faces, "speaker_in_view": speaker}
        info["final_obs"], info["_final_obs"] = self._obs(), ended
        return self._obs(), reward, np.zeros_like(ended), ended, info

    def step(self, actions):
        self.commands.append(("step", np.asarray(actions).copy()))
        return self._step()

    def step_to(self, targets):
        self.commands.append(("step_to", np.asarray(targets).copy()))
        return self._step()


class _Spy(BanRand):
    def __init__(self, seed=None):
        super().__init__(seed=seed)
        self.done_masks = []

    def reset_done(self, mask, obs=None):
        self.done_masks.append(np.asarray(mask).copy())
        super().reset_done(mask, obs)


@pytest.mark.parametrize("speed", ["equal", "infinite"])
def test_evaluate_policy_averages_per_step_and_resets_ended_episodes(speed):
    env, policy = _ToyEnv(n_envs=2), _Spy(seed=0)
    result = evaluate_policy(policy, env, steps=6, seed=0, speed=speed)
    kinds = {kind for kind, _ in env.commands}
    assert kinds == {"step" if speed == "equal" else "step_to"}
    assert len(env.commands) == 6
    assert result.faces == pytest.approx(0.5)  # faces at steps 2, 4, 6
    assert result.speaker_in_view == pytest.approx(0.5)  # env 0 only
    assert result.reward == pytest.approx(0.5 + 0.5 * 0.5)
    np.testing.assert_allclose(result.speaker_per_env, [1.0, 0.0])
    assert result.rewards.shape == (6, 2)
    np.testing.assert_allclose(result.rewards.mean(axis=0), result.reward_per_env)
    assert result.episodes == 2  # env 0 at steps 3 and 6
    assert [m.tolist() for m in policy.done_masks] == [[True, False], [True, False]]
    with pytest.raises(ValueError):
        evaluate_policy(policy, env, steps=1, speed="warp")


def test_evaluate_policy_on_the_simulated_environment():
    env_module = pytest.importorskip("hri_workbench.gaze.env")
    if not hasattr(env_module, "SimulatedGazeEnv"):
        pytest.skip("hri_workbench.gaze.env has no SimulatedGazeEnv yet")
    for name, cls in [*HANDCRAFTED.items(), ("Random", RandomPolicy)]:
        for speed in ("equal", "infinite"):
            env = env_module.SimulatedGazeEnv(n_envs=2, episode_steps=5, seed=0)
            result = evaluate_policy(cls(seed=0), env, steps=12, seed=0, speed=speed)
            values = [result.reward, result.faces, result.speaker_in_view]
            assert np.isfinite(values).all(), (name, speed, values)
            assert result.faces >= 0 and 0 <= result.speaker_in_view <= 1
            assert result.episodes >= 2
