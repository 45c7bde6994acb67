"""One frame as a structured-learning problem: what :class:`~..ssvm.StructuredSVM` learns.

The input ``x`` of a frame is a dict ``{"phi1": (I, D1), "phi2": (I, I, K) or None, "mask":
(I, I) or None}`` (the mappings φ₁, φ₂ of its persons and the pairs summed in eq. 2.3); its
output is the labelling A (I,). The joint feature is eq. 2.7's, inference eq. 2.1's and the
loss-augmented inference that of eq. 2.8 (:mod:`~hri_workbench.activity.energy`).
"""

from __future__ import annotations

import numpy as np

from ..energy import infer, joint_feature, potentials

__all__ = ["FrameProblem"]


class FrameProblem:
    """The structured problem of one frame for the structured SVM (eq. 2.7, 2.1, 2.8).

    Parameters
    ----------
    n_labels : int
        M, the activities.
    i_max : int
        Length of φ₃ (the most distinct activities in a frame).
    regulariser : bool
        Whether the energy has the φ₃ term.
    single_activity : bool
        Restrict inference to the M uniform labellings (§2.7.1's prior for dataset B).
    seed : int
        Seed of the approximate inference's random starts.
    """

    def __init__(self, n_labels, i_max, regulariser, single_activity, seed):
        self.n_labels = n_labels
        self.i_max = i_max
        self.regulariser = regulariser
        self.single_activity = single_activity
        self.seed = seed

    def joint_feature(self, x, y):
        """φ(X, Y, A) of eq. 2.7 for the labelling ``y``."""
        return joint_feature(
            x["phi1"], x["phi2"], y, self.n_labels, self.i_max, x["mask"], self.regulariser
        )

    def _infer(self, x, w, truth):
        pots = potentials(
            w, x["phi1"], x["phi2"], self.n_labels, self.i_max, x["mask"], self.regulariser
        )
        return infer(*pots, truth=truth, seed=self.seed, single_activity=self.single_activity)[0]

    def loss_augmented(self, x, y, w):
        """argmax_A w·φ(x, A) + Δ(y, A), the oracle of eq. 2.8."""
        return self._infer(x, w, np.asarray(y))

    def inference(self, x, w):
        """argmax_A w·φ(x, A), eq. 2.1."""
        return self._infer(x, w, None)
