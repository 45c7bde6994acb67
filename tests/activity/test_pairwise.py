"""Two-person mapping of thesis §2.4 (hri_workbench.activity.pairwise): eq. 2.5-2.6, words."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.utils.estimator_checks import parametrize_with_checks

from hri_workbench.activity import labels
from hri_workbench.activity.pairwise import (
    PoseActivityWords,
    f,
    f_matrix,
    ground_positions,
    interaction_descriptor,
    mu,
    pose_heading,
)


def random_descriptors(rng, n):
    return np.c_[
        rng.uniform(0, 5, n),
        rng.uniform(-np.pi, np.pi, (n, 2)),
        rng.integers(0, 3, (n, 2)),
    ]


def swapped(p):
    return p[..., [0, 2, 1, 4, 3]]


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


def test_ground_positions_recover_known_ground_points(look_at_camera, boxes_of):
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


def test_pose_heading_follows_the_label_convention_of_labels_py(look_at_camera):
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


# scikit-learn's checks feed arrays of 1 to 10 columns: the ones that fit on such data cannot
# apply to descriptors (d, θ_i, θ_j, a_i, a_j), which have five
_NEEDS_OTHER_WIDTHS = (
    "check_dict_unchanged",
    "check_dont_overwrite_parameters",
    "check_dtype_object",
    "check_estimators_fit_returns_self",
    "check_estimators_nan_inf",
    "check_estimators_overwrite_params",
    "check_estimators_pickle",
    "check_f_contiguous_array_estimator",
    "check_fit2d_1feature",
    "check_fit2d_1sample",
    "check_fit2d_predict1d",
    "check_fit_check_is_fitted",
    "check_fit_idempotent",
    "check_fit_score_takes_y",
    "check_methods_sample_order_invariance",
    "check_methods_subset_invariance",
    "check_n_features_in",
    "check_n_features_in_after_fitting",
    "check_pipeline_consistency",
    "check_positive_only_tag_during_fit",
    "check_readonly_memmap_input",
)


def _expected_failures(estimator):
    return {name: "the check's data does not have the descriptors' 5 columns" for name in
            _NEEDS_OTHER_WIDTHS}  # fmt: skip


@parametrize_with_checks(
    [PoseActivityWords(n_words=2, random_state=0)], expected_failed_checks=_expected_failures
)
def test_scikit_learn_estimator_checks(estimator, check):
    check(estimator)


def test_words_need_five_column_finite_descriptors_and_more_of_them_than_words():
    rng = np.random.default_rng(4)
    words = PoseActivityWords(n_words=3, random_state=0)
    with pytest.raises(ValueError, match=r"descriptors must have shape \(N, 5\); got \(10, 4\)"):
        words.fit(np.zeros((10, 4)))
    bad = random_descriptors(rng, 10)
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match="NaN or inf"):
        words.fit(bad)
    with pytest.raises(ValueError, match="need more than n_words=3 descriptors; got 3"):
        words.fit(random_descriptors(rng, 3))
    fitted = words.fit(random_descriptors(rng, 20))
    assert fitted.n_features_in_ == 5 and fitted.labels_.shape == (20,)
    assert fitted.affinity_.shape == (20, 20) and np.allclose(np.diag(fitted.affinity_), 1.0)
