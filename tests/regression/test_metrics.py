"""Known answers of hri_workbench.regression.metrics on hand-computed tiny cases."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from hri_workbench.regression.metrics import (
    PARSE_LIMBS,
    PCP_PARTS,
    landmark_errors,
    landmark_failure_rate,
    landmark_failure_rate_per_landmark,
    mae_per_angle,
    outlier_precision_recall,
    strict_pcp,
    strict_pcp_by_part,
    strict_pcp_per_limb,
)

# --- mae_per_angle ---------------------------------------------------------------------------


def test_mae_per_angle_known_answer():
    true = np.zeros((2, 3))
    pred = np.array([[1.0, -2.0, 0.0], [3.0, 2.0, -6.0]])
    mae = mae_per_angle(pred, true)
    assert isinstance(mae, pd.Series)
    assert list(mae.index) == ["pitch", "yaw", "roll", "mean"]
    np.testing.assert_allclose(mae.to_numpy(), [2.0, 2.0, 3.0, 7.0 / 3.0])


def test_mae_per_angle_custom_names_and_errors():
    mae = mae_per_angle([[1.0], [3.0]], [[0.0], [0.0]], names=("age",))
    assert mae["age"] == 2.0 and mae["mean"] == 2.0
    with pytest.raises(ValueError, match=r"\(2, 3\).*\(2, 2\)"):
        mae_per_angle(np.zeros((2, 3)), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="names has 3 entries"):
        mae_per_angle(np.zeros((2, 2)), np.zeros((2, 2)))


# --- landmarks -------------------------------------------------------------------------------


def test_landmark_errors_known_answer():
    true = np.zeros((1, 2, 2))
    pred = np.array([[[3.0, 4.0], [0.0, -1.0]]])
    np.testing.assert_allclose(landmark_errors(pred, true), [[5.0, 1.0]])
    with pytest.raises(ValueError, match=r"\(1, 2, 2\).*\(1, 3, 2\)"):
        landmark_errors(pred, np.zeros((1, 3, 2)))
    with pytest.raises(ValueError, match=r"\(N, L, 2\)"):
        landmark_errors(np.zeros((1, 4)), np.zeros((1, 4)))


def test_failure_rate_uses_each_images_face_width():
    # errors: image 0 → [4, 6], image 1 → [4, 6]; widths 100 and 200, 5% → 5 and 10 pixels
    true = np.zeros((2, 2, 2))
    pred = np.array([[[4.0, 0.0], [0.0, 6.0]], [[4.0, 0.0], [0.0, 6.0]]])
    width = np.array([100.0, 200.0])
    assert landmark_failure_rate(pred, true, width) == pytest.approx(1 / 4)
    np.testing.assert_allclose(landmark_failure_rate_per_landmark(pred, true, width), [0.0, 0.5])
    assert landmark_failure_rate(pred, true, width, threshold=0.025) == pytest.approx(3 / 4)
    # an error of exactly 5% is not "larger than 5%"
    assert landmark_failure_rate(pred, true, np.array([80.0, 80.0])) == pytest.approx(1 / 2)


def test_failure_rate_with_visibility_mask():
    true = np.zeros((2, 2, 2))
    pred = np.array([[[4.0, 0.0], [0.0, 6.0]], [[4.0, 0.0], [0.0, 6.0]]])
    width = np.array([100.0, 200.0])
    visible = np.array([[True, True], [True, False]])  # hide image 1's landmark 1 (no failure)
    assert landmark_failure_rate(pred, true, width, visible=visible) == pytest.approx(1 / 3)
    per = landmark_failure_rate_per_landmark(pred, true, width, visible=visible)
    np.testing.assert_allclose(per, [0.0, 1.0])
    hidden = np.array([[True, False], [True, False]])
    per = landmark_failure_rate_per_landmark(pred, true, width, visible=hidden)
    assert per[0] == 0.0 and math.isnan(per[1])
    with pytest.raises(ValueError, match="selects no landmark"):
        landmark_failure_rate(pred, true, width, visible=np.zeros((2, 2), bool))


def test_failure_rate_rejects_bad_inputs():
    z = np.zeros((2, 3, 2))
    with pytest.raises(ValueError, match=r"face_width.*\(2,\).*\(3,\)"):
        landmark_failure_rate(z, z, np.ones(3))
    with pytest.raises(ValueError, match="positive"):
        landmark_failure_rate(z, z, np.array([1.0, 0.0]))
    with pytest.raises(ValueError, match=r"visible.*\(2, 3\).*\(2, 2\)"):
        landmark_failure_rate(z, z, np.ones(2), visible=np.ones((2, 2), bool))
    with pytest.raises(ValueError, match="boolean"):
        landmark_failure_rate(z, z, np.ones(2), visible=np.ones((2, 3)))


# --- strict PCP ------------------------------------------------------------------------------


def test_strict_pcp_endpoint_just_inside_and_just_outside():
    true = np.array([[[0.0, 0.0], [10.0, 0.0]]])  # one limb of length 10: tolerance 5
    limbs = [(0, 1)]
    inside = np.array([[[0.0, 4.999], [10.0, 0.0]]])
    outside = np.array([[[0.0, 5.001], [10.0, 0.0]]])
    other_end_out = np.array([[[0.0, 0.0], [15.001, 0.0]]])
    assert strict_pcp(inside, true, limbs) == 1.0
    assert strict_pcp(outside, true, limbs) == 0.0
    assert strict_pcp(other_end_out, true, limbs) == 0.0  # strict: both endpoints must be right
    assert strict_pcp(outside, true, limbs, threshold=0.6) == 1.0


def test_strict_pcp_counts_over_images_and_limbs():
    true = np.array([[[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]] * 2)
    pred = true.copy()
    pred[1, 2] += [0.0, 6.0]  # image 1: the limb (1, 2) fails, (0, 1) does not
    limbs = {"a": (0, 1), "b": (1, 2)}
    assert strict_pcp(pred, true, limbs) == pytest.approx(3 / 4)
    per = strict_pcp_per_limb(pred, true, limbs)
    assert per.to_dict() == {"a": 1.0, "b": 0.5}


def test_parse_limbs_and_midpoint_torso():
    assert len(PARSE_LIMBS) == 10
    assert PARSE_LIMBS["head"] == (12, 13) and PARSE_LIMBS["torso"] == ((2, 3), 12)
    rng = np.random.default_rng(0)
    true = rng.uniform(0, 100, size=(3, 14, 2))
    assert strict_pcp(true, true) == 1.0
    pred = true.copy()
    pred[:, [2, 3]] += 1000.0  # both hips wrong: legs touching them and the torso fail
    per = strict_pcp_per_limb(pred, true)
    assert per["torso"] == 0.0 and per["right upper leg"] == 0.0 and per["head"] == 1.0
    shifted = true.copy()
    shifted[:, 2] += [5.0, 0.0]  # hips' midpoint moves by 2.5, inside half of any torso ≥ 5
    shifted[:, 3] -= [5.0, 0.0]
    torso_len = np.linalg.norm(true[:, [2, 3]].mean(axis=1) - true[:, 12], axis=1)
    assert strict_pcp_per_limb(shifted, true)["torso"] == np.mean(torso_len >= 5.0)


def test_strict_pcp_errors():
    with pytest.raises(ValueError, match=r"\(1, 14, 2\).*\(1, 13, 2\)"):
        strict_pcp(np.zeros((1, 14, 2)), np.zeros((1, 13, 2)))
    with pytest.raises(ValueError, match="joint ind"):
        strict_pcp(np.zeros((1, 3, 2)), np.zeros((1, 3, 2)), [(0, 5)])


# --- outlier precision / recall --------------------------------------------------------------


def test_outlier_precision_recall_known_answer():
    truth = np.array([[True, False], [True, False], [False, False]])
    predicted = np.array([[True, True], [False, False], [False, False]])
    assert outlier_precision_recall(predicted, truth) == (0.5, 0.5)


def test_no_predicted_outliers_gives_zero_without_warning():
    truth = np.array([True, False, False])
    with np.errstate(all="raise"):
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("error")
            assert outlier_precision_recall(np.zeros(3, bool), truth) == (0.0, 0.0)
            assert outlier_precision_recall(np.zeros(3, bool), np.zeros(3, bool)) == (0.0, 0.0)


def test_outlier_precision_recall_errors():
    with pytest.raises(ValueError, match=r"\(3,\).*\(4,\)"):
        outlier_precision_recall(np.zeros(3, bool), np.zeros(4, bool))
    with pytest.raises(ValueError, match="boolean"):
        outlier_precision_recall(np.zeros(3), np.zeros(3, bool))


# --- strict PCP by Table 6.12 part -----------------------------------------------------------


def _standing_skeleton() -> np.ndarray:
    """One hand-made 14-joint LSP skeleton (pixels): upright, arms down, limbs 20 px long."""
    return np.array(
        [
            [[45, 100], [45, 80], [45, 60], [55, 60], [55, 80], [55, 100],  # legs
             [30, 60], [30, 40], [30, 20], [70, 20], [70, 40], [70, 60],  # arms
             [50, 20], [50, 0]]  # neck, head top
        ],
        dtype=float,
    )  # fmt: skip


def test_strict_pcp_by_part_49_vs_51_percent_of_the_limb_length():
    true = _standing_skeleton()
    assert strict_pcp_by_part(true, true) == {
        "head": 100.0, "torso": 100.0, "upper_legs": 100.0, "lower_legs": 100.0,
        "upper_arms": 100.0, "lower_arms": 100.0, "full_body": 100.0,
    }  # fmt: skip
    # the right wrist (6) off by 49 % of the right lower arm's 20 px: still correct
    near = true.copy()
    near[0, 6, 0] += 0.49 * 20
    assert strict_pcp_by_part(near, true)["lower_arms"] == 100.0
    # off by 51 %: the right lower arm fails, the left one does not; 9 of 10 limbs are right
    far = true.copy()
    far[0, 6, 0] += 0.51 * 20
    scores = strict_pcp_by_part(far, true)
    assert scores["lower_arms"] == 50.0 and scores["upper_arms"] == 100.0
    assert scores["full_body"] == pytest.approx(90.0)
    assert list(scores) == [*PCP_PARTS, "full_body"]
    # full body is strict_pcp over the same ten limbs, in percent
    assert scores["full_body"] == pytest.approx(100 * strict_pcp(far, true))


def test_strict_pcp_by_part_pools_images_and_names_bad_parts():
    true = np.repeat(_standing_skeleton(), 2, axis=0)
    pred = true.copy()
    pred[1, 13, 1] -= 11.0  # image 1's head top off by 55 % of the 20 px head
    scores = strict_pcp_by_part(pred, true, parts={"head": [(12, 13)], "legs": [(2, 1), (1, 0)]})
    assert scores == {"head": 50.0, "legs": 100.0, "full_body": pytest.approx(100 * 5 / 6)}
    with pytest.raises(ValueError, match="part 'arms' of parts has no limb"):
        strict_pcp_by_part(pred, true, parts={"arms": []})
    with pytest.raises(ValueError, match="full_body"):
        strict_pcp_by_part(pred, true, parts={"full_body": [(12, 13)]})
    with pytest.raises(ValueError, match="non-empty mapping"):
        strict_pcp_by_part(pred, true, parts=[(12, 13)])
