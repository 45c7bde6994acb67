"""Synthetic heads rendered with pybullet: the head-pose and landmark data of thesis §4.5 and §5.4.

>>> data = hw.data.faces.render_heads(2000, pose="biwi")          # doctest: +SKIP
>>> train, val, test = hw.data.faces.identity_split(data)         # doctest: +SKIP

See :mod:`.poses` for the label convention and the samplers, :mod:`.head` for the head model,
:mod:`.renderer` for the camera and the labels' computation.
"""

from .dataset import (
    RENDERER_VERSION,
    HeadPoseData,
    crop_faces,
    identity_split,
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

__all__ = [
    "LANDMARK_NAMES",
    "MIRROR_ORDER",
    "POSE_KINDS",
    "RANGES",
    "RENDERER_VERSION",
    "HeadPoseData",
    "crop_faces",
    "gallery",
    "identity_split",
    "landmark_mirror_targets",
    "mirror_landmarks",
    "mirror_pose",
    "pose_mirror_targets",
    "render_heads",
    "render_poses",
    "rotation_matrices",
    "sample_identities",
    "sample_poses",
    "show_head",
]
