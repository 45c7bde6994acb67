"""Temporal smoothing of §2.7.1 (hri_workbench.activity.model.smoothing)."""

from __future__ import annotations

import numpy as np

from hri_workbench.activity.model.smoothing import causal_mode_filter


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
