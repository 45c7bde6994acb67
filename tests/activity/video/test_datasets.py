"""Synthetic data sets cached on disk (hri_workbench.activity.video.datasets)."""

from __future__ import annotations

import numpy as np
import pytest

from hri_workbench.activity import video as vid
from hri_workbench.activity.video.datasets import make_dataset


def test_make_dataset_caches_the_sequences(tmp_path, monkeypatch):
    monkeypatch.setenv("HRI_CACHE_DIR", str(tmp_path))
    seqs = make_dataset("B", 2, 12, seed=4, render=True, size=(48, 36))
    files = list((tmp_path / "activity").glob("activity-*.npz"))
    assert len(files) == 1
    assert [s.name for s in seqs] == ["B000", "B001"]
    assert seqs[0].frames.shape == (12, 36, 48, 3)
    again = make_dataset("B", 2, 12, seed=4, render=True, size=(48, 36))
    for a, b in zip(seqs, again, strict=True):
        np.testing.assert_array_equal(a.frames, b.frames)
        np.testing.assert_array_equal(a.boxes, b.boxes)
    files[0].unlink()  # the second call read the file: without it the result is the same
    fresh = make_dataset("B", 2, 12, seed=4, render=False, size=(48, 36), use_cache=False)
    np.testing.assert_array_equal(fresh[1].tracks, seqs[1].tracks)
    assert fresh[1].frames is None
    assert not list((tmp_path / "activity").glob("activity-*.npz"))  # use_cache=False


def test_sequence_k_is_simulated_from_its_own_seed(tmp_path, monkeypatch):
    monkeypatch.setenv("HRI_CACHE_DIR", str(tmp_path))
    seqs = make_dataset("A'", 2, 15, seed=3, render=False, size=(64, 48))
    s1 = int(np.random.SeedSequence([3, 1]).generate_state(1)[0])
    alone = vid.simulate("A'", 15, seed=s1, size=(64, 48), name="Ap001")
    assert seqs[1].name == "Ap001" and seqs[1].dataset == "A'"
    np.testing.assert_array_equal(seqs[1].activity, alone.activity)
    np.testing.assert_array_equal(seqs[1].tracks, alone.tracks)
    with pytest.raises(ValueError, match=r"n_sequences must be an integer in \[1, inf\)"):
        make_dataset("A", 0, 15)
