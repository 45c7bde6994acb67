"""The group-activity model in the variants of Table 2.1 (hri_workbench.activity.model)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from sklearn.exceptions import NotFittedError

from hri_workbench.activity.model import VARIANTS, GroupActivityModel, causal_mode_filter


def per_class_recall(scenes, predictions, m=3):
    truth = np.concatenate([s["activity"] for s in scenes])
    pred = np.concatenate(predictions)
    return np.array([np.mean(pred[truth == k] == k) for k in range(m)])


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


_KW = {"n_words": 4, "ssvm_max_iter": 3, "random_state": 0}


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_every_variant_fits_and_predicts_labels_per_person(model_data, variant):
    train, test = model_data
    model = GroupActivityModel(variant=variant, **_KW)
    predictions = model.fit(train[:24]).predict(test[:12])
    assert [p.shape for p in predictions] == [(3,)] * 12
    assert all(p.min() >= 0 and p.max() < 3 for p in predictions)
    # w = (w1 per activity over both posterior blocks, w2 per activity, w3): eq. 2.7's blocks
    n_pair_block = 0 if variant == "single" else 3 * 4
    n_reg = 0 if variant == "no_regularisation" else 3
    assert model.w_.shape == (3 * 2 * 8 * 3 + n_pair_block + n_reg,)
    assert (model.words_ is None) == (variant == "single")
    assert (model.pose_svm_ is None) == (variant != "static_pairwise")


def test_the_distance_threshold_decides_which_pairs_count(model_data):
    train, test = model_data
    full = GroupActivityModel(variant="full", **_KW).fit(train[:24])
    # every pair closer than 100 m: the full model
    far = GroupActivityModel(variant="threshold_4m", distance_threshold=100.0, **_KW)
    far.fit(train[:24])
    np.testing.assert_allclose(far.w_, full.w_)
    for a, b in zip(far.predict(test[:12]), full.predict(test[:12]), strict=True):
        np.testing.assert_array_equal(a, b)
    # no pair closer than 0 m: the pairwise weights never move from zero
    near = GroupActivityModel(variant="threshold_4m", distance_threshold=0.0, **_KW)
    near.fit(train[:24])
    assert not any(x["mask"].any() for x in near.frame_inputs(test[:12]))
    pair_block = slice(3 * 2 * 8 * 3, 3 * 2 * 8 * 3 + 3 * 4)
    np.testing.assert_array_equal(near.w_[pair_block], 0.0)
    assert np.abs(full.w_[pair_block]).max() > 0


def test_temporal_smoothing_filters_the_full_models_labels(model_data):
    train, test = model_data
    full = GroupActivityModel(variant="full", **_KW).fit(train[:24])
    smooth = GroupActivityModel(variant="temporal_smoothing", smoothing_window=25, **_KW)
    smooth.fit(train[:24])
    np.testing.assert_allclose(smooth.w_, full.w_)
    scenes = test[:16]
    want = causal_mode_filter(
        [s["sequence"] for s in scenes], [s["frame"] for s in scenes], full.predict(scenes), 25
    )
    got = smooth.predict(scenes)
    for a, b in zip(got, want, strict=True):
        np.testing.assert_array_equal(a, b)
    assert all(len(set(p.tolist())) == 1 for p in got)  # one label per frame


def test_static_pairwise_words_come_from_hog_estimated_poses(model_data):
    train, test = model_data
    model = GroupActivityModel(variant="static_pairwise", **_KW).fit(train[:24])
    poses = model.pose_svm_.predict(test[0]["x_hog"])
    assert poses.shape == (3,) and set(poses.tolist()) <= set(range(8))
    assert model.pair_svm_.standardize  # metres and cosines
    assert model.pair_svm_.n_features_in_ == 9  # static_pair_features: d and 8 Fourier terms


def test_model_errors_name_the_bad_scene(synthetic_scenes):
    scenes = synthetic_scenes(2, n_sequences=2, frames_per_sequence=2)
    scenes[1] = dict(scenes[1], y=None)
    with pytest.raises(ValueError, match="scene 1: variant 'full' needs y"):
        GroupActivityModel().fit(scenes)
    with pytest.raises(ValueError, match="variant must be one of"):
        GroupActivityModel(variant="pairwise").fit(scenes)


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
    assert len(_cached_calls(tmp_path, "fit_single_mapping")) == 1
    assert len(_cached_calls(tmp_path, "fit_pair_mapping")) == 1
    # another variant on the same scenes reuses phi_1 and phi_2 instead of refitting them
    GroupActivityModel(variant="threshold_4m", memory=str(tmp_path), **kw).fit(train[:24])
    assert len(_cached_calls(tmp_path, "fit_single_mapping")) == 1
    assert len(_cached_calls(tmp_path, "fit_pair_mapping")) == 1
    # other scenes are other inputs: a new entry
    GroupActivityModel(variant="single", memory=str(tmp_path), **kw).fit(train[:18])
    assert len(_cached_calls(tmp_path, "fit_single_mapping")) == 2
    assert set(plain.seconds_) == {"single", "pairwise", "ssvm"}


def test_follows_the_estimator_api(check_estimator_api):
    # fit takes scenes (dicts of per-person features, boxes and a camera), not an array X, so
    # scikit-learn's checks that fit on arrays cannot apply: the data-free ones do
    check_estimator_api(GroupActivityModel())
    check_estimator_api(GroupActivityModel(variant="threshold_4m", memory="unused"))


def test_predicting_before_fitting_says_so(model_data):
    with pytest.raises(NotFittedError):
        GroupActivityModel().predict(model_data[1])
