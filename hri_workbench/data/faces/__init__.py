"""Synthetic heads rendered with pybullet: the head-pose and landmark data of thesis §4.5 and §5.4.

>>> data = hw.data.faces.render_heads(2000, pose="biwi")          # doctest: +SKIP
>>> train, val, test = hw.data.faces.identity_split(data)         # doctest: +SKIP
>>> folds = hw.data.faces.identity_folds(data, 8)                 # doctest: +SKIP

See :mod:`.poses` for the label convention and the samplers, :mod:`.head` for the head model,
:mod:`.renderer` for the camera and the labels' computation, :mod:`.splits` for the
identity-disjoint splits and folds.
"""

from .ages import AGE_RANGE, render_aged_heads
from .dataset import (
    RENDERER_VERSION,
    HeadPoseData,
    crop_faces,
    landmark_mirror_targets,
    mirror_landmarks,
    mirror_pose,
    pose_mirror_targets,
    render_heads,
    render_poses,
)
from .head import LANDMARK_NAMES, MIRROR_ORDER, sample_identities
from .plotting import gallery, show_head
from .poses import POSE_KINDS, RANGES, rotation_matrices, sample_poses
from .splits import fold_indices, identity_folds, identity_split

__all__ = [
    "AGE_RANGE",
    "LANDMARK_NAMES",
    "MIRROR_ORDER",
    "POSE_KINDS",
    "RANGES",
    "RENDERER_VERSION",
    "HeadPoseData",
    "crop_faces",
    "fold_indices",
    "gallery",
    "identity_folds",
    "identity_split",
    "landmark_mirror_targets",
    "mirror_landmarks",
    "mirror_pose",
    "pose_mirror_targets",
    "render_aged_heads",
    "render_heads",
    "render_poses",
    "rotation_matrices",
    "sample_identities",
    "sample_poses",
    "show_head",
]
