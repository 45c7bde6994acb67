"""The 14-joint Parse / LSP skeleton: joint names, the limbs strict PCP scores, mirroring.

Parse (Ramanan 2006, thesis ref. [138]) and the Leeds Sports Pose set (LSP) label 14 joints in
one order (thesis §6.2.2: "each image is annotated with the pixel coordinates of 14 joints"):
:data:`LSP_JOINTS`. Joint positions are (x, y) pixels, x right, y down, pixel i spanning
[i, i + 1) — the convention of :mod:`hri_workbench.data.faces`.

:data:`PCP_LIMBS` groups the ten stick-man limbs of Ferrari et al. (2008) into the parts of
Table 6.12 (Head, Torso, Upper Legs, Lower Legs, Upper Arms, Lower Arms); a limb is a pair of
endpoints, an endpoint a joint index or a tuple of joint indices standing for their midpoint.
LSP has no pelvis joint, so the torso runs from the midpoint of the two hips ``(2, 3)`` to the
neck ``12`` — Ferrari's stick-man torso, and the convention of
:data:`hri_workbench.regression.metrics.PARSE_LIMBS` (a test checks that the two agree).

Mirroring (horizontal flip of the image, §6.5's data augmentation): x → width − x, and the left
and right joints swap names (:data:`MIRROR_ORDER`).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "HUMANOID_LANDMARKS",
    "LSP_JOINTS",
    "MIRROR_ORDER",
    "PCP_LIMBS",
    "joint_mirror_targets",
    "mirror_joints",
]

#: The 14 Parse / LSP joints, in their order.
LSP_JOINTS = (
    "right_ankle", "right_knee", "right_hip",
    "left_hip", "left_knee", "left_ankle",
    "right_wrist", "right_elbow", "right_shoulder",
    "left_shoulder", "left_elbow", "left_wrist",
    "neck", "head_top",
)  # fmt: skip

#: For each LSP joint but the head top, the index of the same point among the 18 landmarks of
#: :data:`hri_workbench.data.humanoid.LANDMARK_ORDER` (joint centres of the humanoid's links).
#: The head top is not one of them: it is the top of the head sphere (see :mod:`.renderer`).
HUMANOID_LANDMARKS = (10, 9, 8, 11, 12, 13, 4, 3, 2, 5, 6, 7, 1)

#: Table 6.12's parts, each a list of limbs (pairs of endpoints: joint indices, or tuples of
#: joint indices for their midpoint). Ten limbs in all; "full body" pools them.
PCP_LIMBS: dict[str, list[tuple[int | tuple[int, ...], int]]] = {
    "head": [(12, 13)],
    "torso": [((2, 3), 12)],
    "upper_legs": [(2, 1), (3, 4)],
    "lower_legs": [(1, 0), (4, 5)],
    "upper_arms": [(8, 7), (9, 10)],
    "lower_arms": [(7, 6), (10, 11)],
}

#: ``joints[..., MIRROR_ORDER, :]`` renames the joints of a horizontally flipped image: each
#: left joint takes its right twin's place and back; the neck and head top stay.
MIRROR_ORDER = (5, 4, 3, 2, 1, 0, 11, 10, 9, 8, 7, 6, 12, 13)


def mirror_joints(joints, width: float):
    """Joints of the horizontally mirrored images: x → width − x, left and right swap.

    Parameters
    ----------
    joints : array or tensor, shape (..., 14, 2) or flattened (..., 28)
        Pixel (x, y) positions (numpy or torch; the result has the same type and shape).
    width : float
        Image width in pixels.
    """
    n = len(LSP_JOINTS)
    flat = joints.shape[-1] == 2 * n
    pts = joints.reshape(*joints.shape[:-1], n, 2) if flat else joints
    if tuple(pts.shape[-2:]) != (n, 2):
        raise ValueError(
            f"joints must have shape (..., 14, 2) or (..., 28), got {tuple(joints.shape)}"
        )
    out = pts[..., list(MIRROR_ORDER), :]
    sign = out.new_tensor([-1.0, 1.0]) if hasattr(out, "new_tensor") else np.array([-1.0, 1.0])
    out = out * sign
    out[..., 0] += width
    return out.reshape(joints.shape) if flat else out


def joint_mirror_targets(image_size: float):
    """``mirror_targets`` for :func:`hri_workbench.regression.training.fit` on joint targets.

    The targets are the joints flattened to (N, 28) (x₁, y₁, …, x₁₄, y₁₄) of images
    ``image_size`` pixels wide; see :func:`hri_workbench.data.faces.landmark_mirror_targets`.
    """

    def mirror(targets):
        return mirror_joints(targets, image_size)

    return mirror
