"""Group-activity model of thesis chapter 2: eq. 2.1-2.8, §2.4, §2.5, §2.7 variants."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hri_workbench.activity import energy as E
from hri_workbench.activity.model import GroupActivityModel, causal_mode_filter
from hri_workbench.activity.pairwise import (
    PoseActivityWords,
    f,
    f_matrix,
    ground_positions,
    interaction_descriptor,
    mu,
    pose_heading,
)
from hri_workbench.activity.ssvm import StructuredSVM

# ----------------------------------------------------------------------------- helpers


def look_at_camera(centre, target, focal=800.0, size=(640, 480)):
    """Upright pinhole camera at ``centre`` looking at ``target`` (world z up)."""
    centre, target = np.asarray(centre, float), np.asarray(target, float)
    forward = (target - centre) / np.linalg.norm(target - centre)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    R = np.stack([right, down, forward])
    K = np.array([[focal, 0, size[0] / 2], [0, focal, size[1] / 2], [0, 0, 1.0]])
    return {"K": K, "R": R, "t": -R @ centre, "size": size}


def project(camera, X):
    cam = X @ camera["R"].T + camera["t"]
    uv = cam @ camera["K"].T
    return uv[..., :2] / uv[..., 2:]


def boxes_of(camera, ground, height=1.7, half_width=0.25):
    """Boxes whose bottom centre is the image of the feet at ``ground`` (N, 2)."""
    feet = project(camera, np.c_[ground, np.zeros(len(ground))])
    head = project(camera, np.c_[ground, np.full(len(ground), height)])
    w = half_width * (feet[:, 1] - head[:, 1]) / height
    return np.c_[feet[:, 0] - w, head[:, 1], feet[:, 0] + w, feet[:, 1]]


def random_descriptors(rng, n):
    return np.c_[
        rng.uniform(0, 5, n),
        rng.uniform(-np.pi, np.pi, (n, 2)),
        rng.integers(0, 3, (n, 2)),
    ]


def swapped(p):
    return p[..., [0, 2, 1, 4, 3]]


def random_frame(rng, n, m, d1=3, d2=2):
    phi1 = rng.random((n, d1))
    phi2 = rng.random((n, n, d2))
    phi2[np.arange(n), np.arange(n)] = 0.0
    return phi1, phi2


# ----------------------------------------------------------------------------- eq. 2.5-2.6


def test_f_is_zero_for_identical_and_swapped_descriptors():
    rng = np.random.default_rng(0)
    p = random_descriptors(rng, 50)
    np.testing.assert_allclose(f(p, p), 0.0, atol=1e-12)
    np.testing.assert_allclose(f(p, swapped(p)), 0.0, atol=1e-12)
    F = f_matrix(p)
    assert F.shape == (50, 50)
    np.testing.assert_allclose(F, F.T, atol=1e-12)
    np.testing.assert_allclose(np.diag(F), 0.0, atol=1e-12)


def test_f_is_invariant_to_2pi_shifts_of_the_angles():
    rng = np.random.default_rng(1)
    p, q = random_descriptors(rng, 40), random_descriptors(rng, 40)
    for k in (1, -1, 3):
        shifted = q.copy()
        shifted[:, 1] += 2 * np.pi * k
        shifted[:, 2] -= 2 * np.pi * k
        np.testing.assert_allclose(f(p, shifted), f(p, q), atol=1e-12)
    np.testing.assert_allclose(mu(0.1, 0.1 + 2 * np.pi), 0.0, atol=1e-12)
    np.testing.assert_allclose(mu(np.pi - 0.1, -np.pi + 0.1), 0.2, atol=1e-12)
    # on angles in (-π, π] mu is literally eq. 2.6's min over k in {1, 0, -1}
    a, b = rng.uniform(-np.pi, np.pi, (2, 200))
    literal = np.min([np.abs(a - (b + 2 * k * np.pi)) for k in (1, 0, -1)], axis=0)
    np.testing.assert_allclose(mu(a, b), literal, atol=1e-12)


def test_f_is_positive_otherwise_and_grows_with_the_distance_difference():
    rng = np.random.default_rng(2)
    p = random_descriptors(rng, 30)
    other_activity = p.copy()
    other_activity[:, 3] += 1
    assert np.all(f(p, other_activity) > 0.5)
    other_pose = p.copy()
    other_pose[:, 1] = p[:, 1] + 0.5
    assert np.all(f(p, other_pose) > 0)
    values = [f(p[0], p[0] + [delta, 0, 0, 0, 0]) for delta in (0.5, 1.0, 2.0, 4.0)]
    assert np.all(np.diff(values) > 0)
    np.testing.assert_allclose(values[-1], 0.25 * 4.0)  # λ2 |d_ij - d_kl|


def test_pose_activity_words_cluster_facing_pairs_apart_from_queues():
    rng = np.random.default_rng(3)
    # talking: face to face at ~1 m; queueing: one behind the other (θ_i = 0, θ_j = π) at ~1 m
    talking = np.c_[rng.normal(1, 0.1, 30), rng.normal(0, 0.1, (30, 2)), np.full((30, 2), 4)]
    queue = np.c_[rng.normal(1, 0.1, 30), rng.normal(0, 0.1, 30), rng.normal(np.pi, 0.1, 30)]
    queue = np.c_[queue, np.full((30, 2), 2)]
    words = PoseActivityWords(n_words=2, random_state=0).fit(np.r_[talking, queue])
    labels = words.labels_
    assert len(set(labels[:30])) == 1 and len(set(labels[30:])) == 1
    assert labels[0] != labels[-1]
    assert not hasattr(words, "predict")


# ----------------------------------------------------------------------------- §2.4 geometry


def test_ground_positions_recover_known_ground_points():
    camera = look_at_camera([1.0, -6.0, 3.0], [0.0, 4.0, 0.0])
    rng = np.random.default_rng(4)
    ground = np.c_[rng.uniform(-3, 3, 20), rng.uniform(1, 9, 20)]
    recovered = ground_positions(boxes_of(camera, ground), camera)
    np.testing.assert_allclose(recovered, ground, atol=1e-9)
    # vectorised over leading axes; a box bottom above the horizon has no ground point
    np.testing.assert_allclose(
        ground_positions(boxes_of(camera, ground).reshape(4, 5, 4), camera),
        ground.reshape(4, 5, 2),
        atol=1e-9,
    )
    above = ground_positions(np.array([[300.0, -400.0, 340.0, -300.0]]), camera)
    assert np.all(np.isnan(above))


def test_interaction_descriptor_of_persons_facing_each_other_and_in_a_queue():
    P_i, P_j = np.array([0.0, 0.0]), np.array([2.0, 0.0])
    facing = interaction_descriptor(P_i, P_j, 0.0, np.pi, 1, 1)
    np.testing.assert_allclose(facing, [2.0, 0.0, 0.0, 1, 1], atol=1e-12)
    queue = interaction_descriptor(P_i, P_j, 0.0, 0.0, 2, 2)  # j in front of i, both facing +x
    np.testing.assert_allclose(np.abs(queue[1:3]), [0.0, np.pi], atol=1e-12)
    # swapping the persons swaps the angles and activities: f(p_ij, p_ji) = 0
    p_ij = interaction_descriptor(P_i, P_j, 0.3, -2.0, 0, 3)
    p_ji = interaction_descriptor(P_j, P_i, -2.0, 0.3, 3, 0)
    np.testing.assert_allclose(p_ji, swapped(p_ij), atol=1e-12)
    side = interaction_descriptor(P_i, P_j, np.pi / 2, np.pi / 2, 0, 0)  # side by side
    np.testing.assert_allclose(side[1:3], [np.pi / 2, -np.pi / 2], atol=1e-12)


def test_pose_heading_follows_the_label_convention_of_labels_py():
    labels = pytest.importorskip("hri_workbench.activity.labels")
    camera = look_at_camera([0.5, -6.0, 3.0], [0.0, 4.0, 0.0])
    rng = np.random.default_rng(5)
    positions = np.c_[rng.uniform(-3, 3, 16), rng.uniform(1, 9, 16)]
    poses = np.arange(16) % 8
    heading = pose_heading(poses, camera, positions)
    C = -camera["R"].T @ camera["t"]
    ray_yaw = np.arctan2(positions[:, 1] - C[1], positions[:, 0] - C[0])
    np.testing.assert_array_equal(labels.pose_bin(heading, ray_yaw), poses)
    # "front" faces the camera
    front = pose_heading(np.array([2]), camera, positions[:1])
    np.testing.assert_allclose(np.cos(front[0] - (ray_yaw[0] + np.pi)), 1.0, atol=1e-12)


# ----------------------------------------------------------------------------- eq. 2.3, 2.7


def test_phi3_counts_distinct_activities():
    np.testing.assert_array_equal(E.phi3([0, 2, 2, 4], 6), [0, 0, 1, 0, 0, 0])
    assert E.n_distinct([0, 2, 2, 4]) == 3
    with pytest.raises(ValueError, match="i_max"):
        E.phi3([0, 1, 2], 2)


def direct_energy(w1, w2, w3, phi1, phi2, A, mask=None):
    """Eq. 2.3 evaluated term by term."""
    n = len(A)
    total = sum(w1[A[i]] @ phi1[i] for i in range(n))
    for i in range(n):
        for j in range(n):
            if i != j and A[i] == A[j] and (mask is None or mask[i, j]):
                total += w2[A[i]] @ phi2[i, j]
    if w3 is not None:
        total += w3[len(set(A.tolist())) - 1]
    return total


@pytest.mark.parametrize("use_mask", [False, True])
@pytest.mark.parametrize("regulariser", [True, False])
def test_joint_feature_energy_equals_eq_2_3(use_mask, regulariser):
    rng = np.random.default_rng(6)
    n, m, d1, d2, i_max = 5, 3, 4, 2, 4
    phi1, phi2 = random_frame(rng, n, m, d1, d2)
    w1, w2, w3 = rng.normal(size=(m, d1)), rng.normal(size=(m, d2)), rng.normal(size=i_max)
    w = np.r_[w1.ravel(), w2.ravel(), w3 if regulariser else []]
    mask = rng.random((n, n)) < 0.6 if use_mask else None
    for _ in range(20):
        A = rng.integers(0, m, n)
        expected = direct_energy(w1, w2, w3 if regulariser else None, phi1, phi2, A, mask)
        got = E.energy(w, phi1, phi2, A, m, i_max, mask=mask, regulariser=regulariser)
        np.testing.assert_allclose(got, expected, rtol=1e-12)
        pots = E.potentials(w, phi1, phi2, m, i_max, mask=mask, regulariser=regulariser)
        np.testing.assert_allclose(E.score_labellings(A[None], *pots)[0], expected, rtol=1e-12)


def test_joint_feature_errors_name_the_bad_argument():
    phi1 = np.zeros((3, 2))
    with pytest.raises(ValueError, match="phi2"):
        E.joint_feature(phi1, np.zeros((3, 2, 2)), [0, 0, 0], 2, 2)
    with pytest.raises(ValueError, match="A must have shape"):
        E.joint_feature(phi1, None, [0, 0], 2, 2)
    with pytest.raises(ValueError, match="w has shape"):
        E.potentials(np.zeros(3), phi1, None, 2, 2)


# ----------------------------------------------------------------------------- eq. 2.1


def random_potentials(rng, n, m):
    unary = rng.normal(size=(n, m))
    pair = rng.normal(size=(n, n, m))
    pair = pair + pair.transpose(1, 0, 2)
    pair[np.arange(n), np.arange(n)] = 0.0
    return unary, pair, 2.0 * rng.normal(size=m)


def test_exact_inference_is_the_maximum_of_the_energy():
    rng = np.random.default_rng(7)
    n, m = 4, 3
    pots = random_potentials(rng, n, m)
    A, score = E.infer_exact(*pots)
    all_scores = E.score_labellings(np.indices((m,) * n).reshape(n, -1).T, *pots)
    np.testing.assert_allclose(score, all_scores.max())
    np.testing.assert_allclose(E.score_labellings(A[None], *pots)[0], score)


def test_icm_agrees_with_enumeration_on_random_small_scenes():
    rng = np.random.default_rng(8)
    agree, trials = 0, 300
    for k in range(trials):
        pots = random_potentials(rng, int(rng.integers(2, 6)), 5)
        _, exact = E.infer_exact(*pots)
        A, approx = E.infer_icm(*pots, restarts=8, seed=k)
        np.testing.assert_allclose(E.score_labellings(A[None], *pots)[0], approx)
        assert approx <= exact + 1e-9
        agree += approx >= exact - 1e-9
    assert agree / trials >= 0.99


@pytest.mark.parametrize("method", ["exact", "icm"])
def test_loss_augmented_inference_is_consistent(method):
    rng = np.random.default_rng(9)
    run = E.infer_exact if method == "exact" else E.infer_icm
    for _ in range(50):
        n = int(rng.integers(2, 6))
        pots = random_potentials(rng, n, 4)
        truth = rng.integers(0, 4, n)
        A, score = run(*pots, truth=truth)
        energy_A = E.score_labellings(A[None], *pots)[0]
        np.testing.assert_allclose(score, energy_A + E.hamming_loss(truth, A))
        assert score >= E.score_labellings(truth[None], *pots)[0] - 1e-9  # Δ(truth, truth) = 0
    # a huge loss weight pushes every label away from the truth
    unary = np.zeros((3, 2))
    A, _ = E.infer_exact(unary, truth=np.array([0, 1, 0]))
    np.testing.assert_array_equal(A, [1, 0, 1])


def test_single_activity_prior_restricts_to_uniform_labellings():
    rng = np.random.default_rng(10)
    pots = random_potentials(rng, 4, 3)
    A, score = E.infer(*pots, single_activity=True)
    assert len(set(A.tolist())) == 1
    uniform = np.repeat(np.arange(3)[:, None], 4, axis=1)
    np.testing.assert_allclose(score, E.score_labellings(uniform, *pots).max())


# ----------------------------------------------------------------------------- eq. 2.8


class AgreementProblem:
    """Toy frames: noisy unary one-hots plus a constant pair feature (an agreement bonus)."""

    n_labels, i_max = 3, 3

    def joint_feature(self, x, y):
        return E.joint_feature(x["phi1"], x["phi2"], y, self.n_labels, self.i_max)

    def _infer(self, x, w, truth):
        pots = E.potentials(w, x["phi1"], x["phi2"], self.n_labels, self.i_max)
        return E.infer_exact(*pots, truth=truth)[0]

    def loss_augmented(self, x, y, w):
        return self._infer(x, w, y)

    def inference(self, x, w):
        return self._infer(x, w, None)


def agreement_data(rng, n_frames=40, n=5, m=3):
    """Frames where everyone does one activity but up to two persons' unary features show
    another: separable by agreement (the plurality label is always right)."""
    X, Y = [], []
    for _ in range(n_frames):
        y = np.full(n, rng.integers(0, m))
        seen = y.copy()
        wrong = rng.permutation(n)[: rng.integers(0, 3)]
        seen[wrong] = (y[wrong] + rng.integers(1, m, len(wrong))) % m
        phi1 = np.eye(m)[seen] + 0.05 * rng.random((n, m))
        phi2 = np.ones((n, n, 1)) - np.eye(n)[:, :, None]
        X.append({"phi1": phi1, "phi2": phi2})
        Y.append(y)
    return X, Y


def test_ssvm_optimises_eq_2_8_and_separates_an_agreement_problem():
    rng = np.random.default_rng(11)
    X, Y = agreement_data(rng)
    ssvm = StructuredSVM(AgreementProblem(), C=1.0, max_iter=60, tol=1e-4, random_state=0)
    ssvm.fit(X, Y)
    # BCFW ascends the dual: never decreasing; the primal stays above it (weak duality) and
    # the duality gap, the bound on the primal's suboptimality, shrinks
    assert np.all(np.diff(ssvm.dual_objective_) >= -1e-9)
    assert np.all(ssvm.objective_ >= ssvm.dual_objective_ - 1e-9)
    np.testing.assert_allclose(ssvm.gap_, ssvm.objective_ - ssvm.dual_objective_)
    assert ssvm.objective_[-1] < 0.2 * ssvm.objective_[0]
    assert ssvm.gap_[-1] < 0.1 * ssvm.gap_[0]
    truth = np.concatenate(Y)
    error = np.mean(np.concatenate(ssvm.predict(X)) != truth)
    unary_error = np.mean(np.concatenate([x["phi1"].argmax(1) for x in X]) != truth)
    assert unary_error > 0.1  # the unary features alone mislabel some persons
    assert error <= 0.01


def test_ssvm_accepts_examples_that_carry_their_callables():
    rng = np.random.default_rng(12)
    X, Y = agreement_data(rng, n_frames=20)
    problem = AgreementProblem()
    examples = [
        {
            "joint_feature": lambda y, x=x: problem.joint_feature(x, y),
            "loss_augmented": lambda y, w, x=x: problem.loss_augmented(x, y, w),
            "inference": lambda w, x=x: problem.inference(x, w),
        }
        for x in X
    ]
    a = StructuredSVM(C=10.0, max_iter=10, random_state=0).fit(examples, Y)
    b = StructuredSVM(problem, C=10.0, max_iter=10, random_state=0).fit(X, Y)
    np.testing.assert_allclose(a.w_, b.w_)
    with pytest.raises(ValueError, match="2 labels"):
        StructuredSVM(problem).fit(X[:3], Y[:2])


# ----------------------------------------------------------------------------- the model


def synthetic_scenes(seed, n_sequences=6, frames_per_sequence=8, noise=0.6):
    """Frames of one 3-person group: HOG/trajectory features reveal activity 2 only; the
    pairwise features y_ij reveal all three activities (0 and 1 only from the pairs)."""
    rng = np.random.default_rng(seed)
    camera = look_at_camera([0.0, -7.0, 3.0], [0.0, 3.0, 0.0])
    scenes = []
    for s in range(n_sequences):
        for t in range(frames_per_sequence):
            a = (s + t) % 3
            centre = np.array([rng.uniform(-2, 2), rng.uniform(2, 6)])
            ground = centre + rng.normal(0, 0.8, (3, 2))
            activity = np.full(3, a)
            unary_cue = np.where(activity == 2, 2.0, 0.0)[:, None]
            x_hog = rng.normal(size=(3, 4)) + unary_cue * [1, 0, 0, 0]
            x_traj = rng.normal(size=(3, 4)) + unary_cue * [0, 1, 0, 0]
            y = rng.normal(0, noise, (3, 3, 3)) + 2.0 * np.eye(3)[a]
            scenes.append(
                {
                    "x_hog": x_hog,
                    "x_traj": x_traj,
                    "y": y,
                    "boxes": boxes_of(camera, ground),
                    "camera": camera,
                    "pose": rng.integers(0, 8, 3),
                    "activity": activity,
                    "sequence": f"seq{seed}-{s}",
                    "frame": 10 * t,
                }
            )
    return scenes


def per_class_recall(scenes, predictions, m=3):
    truth = np.concatenate([s["activity"] for s in scenes])
    pred = np.concatenate(predictions)
    return np.array([np.mean(pred[truth == k] == k) for k in range(m)])


@pytest.fixture(scope="module")
def model_data():
    return synthetic_scenes(0), synthetic_scenes(1)


def test_pairwise_terms_reveal_what_single_person_terms_cannot(model_data):
    train, test = model_data
    kw = {"n_words": 6, "C": 10.0, "ssvm_max_iter": 20, "random_state": 0}
    single = GroupActivityModel(variant="single", **kw).fit(train)
    full = GroupActivityModel(variant="full", **kw).fit(train)
    single_recall = per_class_recall(test, single.predict(test))
    full_recall = per_class_recall(test, full.predict(test))
    # activities 0 and 1 look alike to the single-person terms: at best one of them is found
    assert single_recall[:2].mean() < 0.75
    assert np.all(full_recall >= 0.85)
    assert full.score(test) > single.score(test) + 0.15
    assert full.words_.labels_.max() == 5


@pytest.mark.parametrize(
    "variant", ["static_pairwise", "no_regularisation", "threshold_4m", "temporal_smoothing"]
)
def test_every_variant_fits_and_predicts_labels_per_person(model_data, variant):
    train, test = model_data
    model = GroupActivityModel(variant=variant, n_words=4, ssvm_max_iter=3, random_state=0)
    predictions = model.fit(train[:24]).predict(test[:12])
    assert [p.shape for p in predictions] == [(3,)] * 12
    assert all(p.min() >= 0 and p.max() < 3 for p in predictions)
    n_pair_block = 0 if variant == "single" else 3 * 4
    n_reg = 0 if variant == "no_regularisation" else 3
    assert model.w_.shape == (3 * 2 * 8 * 3 + n_pair_block + n_reg,)


def test_model_errors_name_the_bad_scene():
    scenes = synthetic_scenes(2, n_sequences=2, frames_per_sequence=2)
    scenes[1] = dict(scenes[1], y=None)
    with pytest.raises(ValueError, match="scene 1: variant 'full' needs y"):
        GroupActivityModel().fit(scenes)
    with pytest.raises(ValueError, match="variant must be one of"):
        GroupActivityModel(variant="pairwise").fit(scenes)


def test_causal_mode_filter_uses_only_the_past_window():
    frames = [0, 3, 6, 9, 12, 15, 30]
    labels = [0, 0, 1, 0, 1, 1, 2]
    preds = [np.full(2, a) for a in labels]
    out = causal_mode_filter(["s"] * 7, frames, preds, window=12)
    # frame 6: past {0, 0, 1} -> 0; frame 12: (0, 12] = {0, 1, 0, 1} tie -> most recent 1;
    # frame 30 sees only itself: the future never leaks backwards
    np.testing.assert_array_equal([o[0] for o in out], [0, 0, 0, 0, 1, 1, 2])
    other = causal_mode_filter(["a", "b"], [0, 3], [np.array([0]), np.array([1])], window=12)
    np.testing.assert_array_equal(np.concatenate(other), [0, 1])  # sequences kept apart


def test_cross_fitting_falls_back_when_a_fold_cannot_see_an_activity():
    from hri_workbench.activity.model import CalibratedLinearSVM, _cross_fit, _posteriors

    rng = np.random.default_rng(0)
    X = rng.normal(size=(60, 4))
    y = np.repeat([0, 1, 2], 20)
    X[np.arange(60), y] += 8.0  # class k stands out in feature k
    svm = CalibratedLinearSVM(random_state=0)
    full = svm.fit(X, y)
    # one activity per group (video): every fold misses the activity of its held-out group
    alone = _cross_fit(svm, X, y, y.copy(), 3, 3, fitted=full)
    np.testing.assert_allclose(alone, _posteriors(full, X, 3))
    assert (alone.argmax(axis=1) == y).mean() > 0.9
    # without the fallback the held-out posteriors never name the held-out activity
    blind = _cross_fit(svm, X, y, y.copy(), 3, 3)
    assert (blind.argmax(axis=1) == y).mean() == 0.0
    # mixed groups: every fold sees every activity, so no fold falls back
    groups = np.tile([0, 1, 2], 20)
    np.testing.assert_array_equal(
        _cross_fit(svm, X, y, groups, 3, 3, fitted=full), _cross_fit(svm, X, y, groups, 3, 3)
    )


def _cached_calls(location, name):
    """Cached results of one function in a joblib.Memory location."""
    return [p for p in Path(location).rglob("*") if p.is_dir() and p.parent.name == name]


def test_memory_shares_the_first_stages_between_variants_and_changes_nothing(model_data, tmp_path):
    train, test = model_data
    kw = {"n_words": 4, "ssvm_max_iter": 3, "random_state": 0}
    plain = GroupActivityModel(variant="full", **kw).fit(train[:24])
    cached = GroupActivityModel(variant="full", memory=str(tmp_path), **kw).fit(train[:24])
    np.testing.assert_allclose(cached.w_, plain.w_, rtol=1e-5, atol=1e-8)
    for a, b in zip(cached.predict(test[:12]), plain.predict(test[:12]), strict=True):
        np.testing.assert_array_equal(a, b)
    assert len(_cached_calls(tmp_path, "_fit_single_mapping")) == 1
    assert len(_cached_calls(tmp_path, "_fit_pair_mapping")) == 1
    # another variant on the same scenes reuses phi_1 and phi_2 instead of refitting them
    GroupActivityModel(variant="threshold_4m", memory=str(tmp_path), **kw).fit(train[:24])
    assert len(_cached_calls(tmp_path, "_fit_single_mapping")) == 1
    assert len(_cached_calls(tmp_path, "_fit_pair_mapping")) == 1
    # other scenes are other inputs: a new entry
    GroupActivityModel(variant="single", memory=str(tmp_path), **kw).fit(train[:18])
    assert len(_cached_calls(tmp_path, "_fit_single_mapping")) == 2
    assert set(plain.seconds_) == {"single", "pairwise", "ssvm"}


def test_calibrated_svm_posteriors_and_standardisation():
    from hri_workbench.activity.model import CalibratedLinearSVM

    rng = np.random.default_rng(0)
    y = np.repeat([0, 1, 2], [60, 15, 6])  # imbalanced
    X = rng.normal(size=(len(y), 5))
    X[np.arange(len(y)), y] += 3.0
    svm = CalibratedLinearSVM(random_state=0).fit(X, y)
    proba = svm.predict_proba(X)
    np.testing.assert_allclose(proba.sum(axis=1), 1.0)
    np.testing.assert_array_equal(svm.predict(X), svm.classes_[proba.argmax(axis=1)])
    assert svm.scaler_ is None and (svm.predict(X) == y).mean() > 0.9
    # a feature in other units: standardising puts it back on the others' scale
    Xs = X * [1e-3, 1, 1, 1, 1]
    scaled = CalibratedLinearSVM(standardize=True, random_state=0).fit(Xs, y)
    assert scaled.scaler_ is not None
    assert (scaled.predict(Xs)[y == 0] == 0).mean() > 0.8
    # one class: constant posteriors
    one = CalibratedLinearSVM().fit(X[:10], np.zeros(10, int))
    np.testing.assert_array_equal(one.predict_proba(X[:3]), np.ones((3, 1)))


def test_calibrated_svm_labels_with_a_gap_calibrate_like_their_indices():
    # a pose absent from the training data leaves a gap in the integer labels; scikit-learn's
    # temperature scaling then read past its logits and gave posteriors that changed per fit
    from hri_workbench.activity.model import CalibratedLinearSVM

    rng = np.random.default_rng(1)
    codes = np.repeat([0, 1, 2, 3], [12, 4, 9, 5])
    X = rng.normal(size=(len(codes), 6))
    X[np.arange(len(codes)), codes] += 1.5
    gappy = np.array([0, 2, 5, 7])[codes]
    dense = CalibratedLinearSVM(random_state=3).fit(X, codes).predict_proba(X)
    for _ in range(3):
        svm = CalibratedLinearSVM(random_state=3).fit(X, gappy)
        np.testing.assert_array_equal(svm.classes_, [0, 2, 5, 7])
        np.testing.assert_array_equal(svm.predict_proba(X), dense)
