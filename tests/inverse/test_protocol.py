"""How chapter 4 splits its heads (hri_workbench.inverse.protocol): §4.5's fold protocol."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.inverse import protocol


def test_a_run_splits_the_people_60_20_20(heads):
    parts = protocol.split_train_val_test(heads, seed=0)
    people = [set(np.unique(p.identity)) for p in parts]
    assert [len(p) for p in people] == [6, 2, 2]  # of 10
    assert not (people[0] & people[1] or people[0] & people[2] or people[1] & people[2])


def test_fold_protocol_ranks_folds_and_keeps_best_and_median(heads):
    scores = iter([5.0, 1.0, 3.0, 4.0, 2.0])
    seen = []

    def score(train, val, test):
        # the parts of a fold are disjoint in people, validation is 20 % of the training people
        parts = [set(np.unique(p.identity)) for p in (train, val, test)]
        assert not (parts[0] & parts[1] or parts[0] & parts[2] or parts[1] & parts[2])
        assert len(parts[1]) == max(1, round(0.2 * (len(parts[0]) + len(parts[1]))))
        seen.append(len(test))
        return next(scores)

    p = protocol.fold_protocol(heads, 5, score=score, progress=False)
    assert p["order"] == [1, 4, 2, 3, 0]
    assert p["hog"] == 1 and p["cnn"] == 2  # best fold, median fold
    assert p["mse"] == [5.0, 1.0, 3.0, 4.0, 2.0]
    assert sum(seen) == len(heads)  # every image is tested once over the folds


def test_fold_protocol_scores_with_hog_svr_by_default(heads, monkeypatch):
    calls = []

    class FakeSVR:
        def fit(self, images, pose):
            calls.append(len(images))
            return self

        def predict(self, images):
            return np.zeros((len(images), 3))

    monkeypatch.setattr(protocol, "make_hog_svr", FakeSVR)
    p = protocol.fold_protocol(heads, 2, progress=False)
    # trained on training + validation images of each fold, scored by the test MSE
    assert calls == [len(tr) + len(va) for tr, va, _ in p["folds"]]
    for (_, _, test), mse in zip(p["folds"], p["mse"], strict=True):
        assert mse == pytest.approx(float(np.mean(test.pose.astype(np.float64) ** 2)), rel=1e-6)


def test_subsample_draws_the_fraction_without_repeats(heads):
    part = protocol.subsample(heads, 0.25, seed=1)
    assert len(part) == 30 and len(np.unique(part.pose, axis=0)) == 30
    assert protocol.subsample(heads, 1.0) is heads
    with pytest.raises(ValueError, match="fraction"):
        protocol.subsample(heads, 0.0)
