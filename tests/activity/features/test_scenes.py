"""Scenes and their encoding (hri_workbench.activity.features.scenes)."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.exceptions import NotFittedError

from hri_workbench.activity.features import scenes as F
from hri_workbench.activity.features.fisher import FisherVectorEncoder
from hri_workbench.activity.features.trajectories import descriptor_dim

D = descriptor_dim(7)


def test_encoded_pairwise_features_are_symmetric(make_sequence):
    seq = make_sequence(n_frames=50)
    seq.annotated[:] = False
    seq.annotated[[10, 15, 20, 25, 30, 35]] = True
    scenes = F.extract(seq, hog=False)
    enc = F.SceneEncoder(n_components=3, random_state=0).fit(scenes)
    scene = enc.transform(scenes)[2]
    y = scene["y"]
    assert y.shape == (3, 3, 2 * 3 * (D // 2))
    np.testing.assert_array_equal(y, y.transpose(1, 0, 2))
    np.testing.assert_array_equal(y[[0, 1, 2], [0, 1, 2]], 0.0)
    assert np.abs(y[0, 1] - y[0, 2]).max() > 1e-3


def test_extract_and_encode_scenes(make_sequence):
    train = [make_sequence(seed=s, name=f"train{s}") for s in range(2)]
    test = make_sequence(seed=5, name="test")
    test.boxes[20, 1] = np.nan  # person 1 absent at frame 20
    raw = F.extract(train)
    # annotated frames 0, 10, 20, 30 of 40: the window of frame 0 leaves the sequence (Δt = 7)
    assert [(s["sequence"], s["frame"]) for s in raw] == [
        ("train0", 10), ("train0", 20), ("train0", 30),
        ("train1", 10), ("train1", 20), ("train1", 30),
    ]  # fmt: skip
    s = raw[0]
    assert s["x_hog"].shape == (3, 756) and s["boxes"].shape == (3, 4)
    assert s["x_traj"] is None and s["y"] is None
    assert [x.shape[1] for x in s["x_traj_sets"]] == [D] * 3
    np.testing.assert_array_equal(s["activity"], [0, 1, 2])
    np.testing.assert_array_equal(s["pose"], [0, 1, 2])
    np.testing.assert_array_equal(s["person"], [0, 1, 2])
    assert s["camera"] is train[0].camera and s["dataset"] == "A"

    enc = F.SceneEncoder(n_components=4, random_state=0)
    with pytest.raises(NotFittedError):
        enc.transform(raw)
    enc.fit(raw)  # training sequences only
    dt = 2 * 4 * (D // 2)
    encoded = enc.transform(raw)
    assert encoded[0]["x_traj"].shape == (3, dt) and encoded[0]["y"].shape == (3, 3, dt)
    assert encoded[0]["x_traj_sets"] is None and raw[0]["x_traj_sets"] is not None
    # the static person's box and the moving ones' are encoded differently
    x = encoded[1]["x_traj"]
    np.testing.assert_allclose(np.linalg.norm(x, axis=1), 1.0)
    assert x[0] @ x[1] < 0.9 and x[0] @ x[2] < 0.9

    scenes = F.extract(test, encoder=enc)
    assert [s["frame"] for s in scenes] == [10, 20, 30]
    np.testing.assert_array_equal(scenes[1]["person"], [0, 2])
    assert scenes[1]["x_traj"].shape == (2, dt) and scenes[1]["y"].shape == (2, 2, dt)
    again = enc.transform(F.extract(test))
    np.testing.assert_allclose(again[1]["x_traj"], scenes[1]["x_traj"], atol=1e-8)
    np.testing.assert_allclose(again[1]["y"], scenes[1]["y"], atol=1e-8)
    with pytest.raises(ValueError, match="already encoded"):
        enc.transform(encoded)


def test_extract_frame_selection_and_missing_frames(make_sequence):
    seq = make_sequence()
    assert [s["frame"] for s in F.extract(seq, "all", hog=False)] == list(range(7, 33))
    mask = np.zeros(40, bool)
    mask[[3, 12]] = True
    assert [s["frame"] for s in F.extract([seq], [mask], hog=False)] == [12]
    assert [s["frame"] for s in F.extract([seq], [mask], hog=False, edge="hold")] == [3, 12]
    seq.frames = None
    with pytest.raises(ValueError, match="'s0' has no rendered frames"):
        F.extract(seq)
    with pytest.raises(ValueError, match="frames_mask"):
        F.extract([seq], "odd", hog=False)


def test_the_encoders_follow_the_estimator_api(check_estimator_api):
    # they fit on sets of descriptors (lists of arrays) and scenes, not one array X: the
    # data-free checks of scikit-learn apply
    check_estimator_api(F.SceneEncoder(n_components=3, random_state=0))
    check_estimator_api(FisherVectorEncoder(n_components=3))
