"""Temporal smoothing of §2.7.1: a causal mode filter of the frame-level labels."""

from __future__ import annotations

import numpy as np

__all__ = ["causal_mode_filter"]


def causal_mode_filter(sequences, frames, predictions, window=12):
    """Temporal smoothing of §2.7.1: causal median (mode) filter of frame-level labels.

    Each frame's label is the most frequent of its persons' predicted labels; each frame then
    takes the most frequent frame label among the frames of its sequence in
    ``(frame - window, frame]`` (its past within a ``window``-frame window, itself included; ties
    go to the most recent of the tied labels), for all its persons. The thesis applies it on
    datasets A' and B only, where all the persons of a frame share one activity, since persons
    are not tracked.

    Parameters
    ----------
    sequences : sequence of str
        Sequence of each scene.
    frames : sequence of int
        Frame number of each scene.
    predictions : list of (I,) int arrays
    window : int, default 12

    Returns
    -------
    list of (I,) int arrays
    """
    sequences = np.array([str(s) for s in sequences])
    frames = np.asarray(frames, dtype=int)
    if not len(sequences) == len(frames) == len(predictions):
        raise ValueError(
            f"sequences ({len(sequences)}), frames ({len(frames)}) and predictions "
            f"({len(predictions)}) must have one entry per scene"
        )
    frame_label = np.array([np.bincount(np.asarray(p, int)).argmax() for p in predictions])
    out = list(predictions)
    for seq in np.unique(sequences):
        idx = np.flatnonzero(sequences == seq)
        for k in idx:
            past = idx[(frames[idx] <= frames[k]) & (frames[idx] > frames[k] - window)]
            past = past[np.argsort(frames[past], kind="stable")]
            votes = np.bincount(frame_label[past])
            tied = np.flatnonzero(votes == votes.max())
            recent = next(frame_label[j] for j in past[::-1] if frame_label[j] in tied)
            out[k] = np.full(len(predictions[k]), recent)
    return out
