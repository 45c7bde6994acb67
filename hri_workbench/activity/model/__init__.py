r"""Group-activity recognition with single- and two-person descriptors — thesis chapter 2.

:class:`GroupActivityModel` (:mod:`.group_activity`) is the pipeline of Fig. 2.1 on precomputed
features:

1. *Single-person mapping* :math:`\phi_1` (§2.3, §2.6): two linear SVMs, one on HOG and one on
   trajectory features, calibrated into posteriors :math:`P(b_i = \pi_q, a_i = l_m \mid
   \mathbf x_i)` of the joint (pose, activity) classes (:class:`CalibratedLinearSVM`,
   :mod:`.calibrated_svm`); :math:`\phi_1` concatenates the two.
2. *Two-person mapping* :math:`\phi_2` (§2.4): interaction descriptors :math:`\tilde{\mathbf
   p}_{ij}` of the training pairs (ground positions from the boxes, the labelled poses and
   activities) are clustered into pose-activity words :math:`\tilde\xi_{ij}`
   (:class:`~hri_workbench.activity.pairwise.PoseActivityWords`); a calibrated linear SVM on the
   pairwise features :math:`\mathbf y_{ij}` then gives :math:`\phi_2(\mathbf y_{ij}) =
   (P(\xi_{ij} = k \mid \mathbf y_{ij}))_k` (eq. 2.4). Poses are never needed at test time.
3. *Energy and learning* (§2.3, §2.5): :math:`\mathbf w` of eq. 2.7 by a structured SVM (eq. 2.8,
   :class:`~hri_workbench.activity.ssvm.StructuredSVM` on :mod:`.frame_problem`), labels by
   eq. 2.1 (:func:`~hri_workbench.activity.energy.infer`).

Class imbalance (§2.7): the SVMs' training data are oversampled with SMOTE (imbalanced-learn;
the thesis's ref. [20]); the structured examples that contain a minority activity are copied
with Gaussian noise added to their :math:`\phi_1, \phi_2`. Stacking (:mod:`.stacking`): the
structured SVM is trained on held-out (cross-fitted) posteriors. Temporal smoothing
(:mod:`.smoothing`): a causal mode filter of the frame labels.
"""

from __future__ import annotations

from .calibrated_svm import CalibratedLinearSVM
from .group_activity import VARIANTS, GroupActivityModel, static_pair_features
from .smoothing import causal_mode_filter

__all__ = [
    "VARIANTS",
    "CalibratedLinearSVM",
    "GroupActivityModel",
    "causal_mode_filter",
    "static_pair_features",
]
