"""The replay memory of DQN (hri_workbench.gaze.replay): packed transitions, read back exactly."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from hri_workbench.gaze.replay import ReplayBuffer

K, L, J = 7, 5, 18


def test_replay_buffer_round_trips_windows_exactly(random_windows):
    w = 5
    buf = ReplayBuffer(capacity=20, window=w)
    seqs = [random_windows(8, w + 1, seed=s) for s in range(3)]  # 24 transitions: wraps
    for s, seq in enumerate(seqs):
        buf.add(seq, np.arange(8) % 5, np.arange(8) + 10.0 * s, np.arange(8) % 3 == 0)
    assert len(buf) == 20
    # the newest 20 of the 24: transitions 4..23, stored at slots (4..23) % 20
    for s, seq in enumerate(seqs):
        for i in range(8):
            g = s * 8 + i
            if g < 4:
                continue
            got = buf.get(np.array([g % 20]))
            for k in ("motor", "visual", "audio"):
                np.testing.assert_array_equal(got[k][0], seq[k][i])
            assert got["actions"][0] == i % 5
            assert got["rewards"][0] == i + 10.0 * s
            assert got["terminated"][0] == (i % 3 == 0)
    batch = buf.sample(16, np.random.default_rng(0))
    assert batch["visual"].shape == (16, w + 1, K, L, J)
    assert batch["visual"].dtype == torch.float32
    assert batch["audio"].shape == (16, w + 1, K, L)
    assert set(torch.unique(batch["visual"]).tolist()) <= {0.0, 1.0}


def test_a_transition_takes_561_bytes_with_the_default_sizes():
    buf = ReplayBuffer(capacity=1000, window=5)
    assert buf.nbytes == 561 * 1000


def test_an_empty_or_overfilled_memory_is_refused(random_windows):
    buf = ReplayBuffer(capacity=4, window=2)
    with pytest.raises(ValueError, match="empty"):
        buf.sample(2, np.random.default_rng(0))
    with pytest.raises(ValueError, match="cannot add 8 transitions to a memory of 4"):
        buf.add(random_windows(8, 3), np.zeros(8, int), np.zeros(8), np.zeros(8, bool))
