"""Parse-like full-body pose data (thesis §6.2.2, §6.7): rendered humanoids and 14 LSP joints.

>>> data = hw.data.bodies.render_bodies(305)                                   # doctest: +SKIP
>>> train, val, test = hw.data.bodies.identity_split(data, (0.6, 0.2, 0.2))    # doctest: +SKIP
>>> train = hw.data.bodies.rotate(train, hw.data.bodies.rotation_angles())     # doctest: +SKIP
>>> hw.data.bodies.gallery(data)                                               # doctest: +SKIP

See :mod:`.skeleton` for the joints, the PCP limbs and mirroring, :mod:`.poses` for the people,
poses and cameras drawn, :mod:`.renderer` for the rendering and the labels, :mod:`.dataset` for
the data set, its cache and the rotations, :mod:`.plotting` for the figures, :mod:`.fashion`
for the FLD-like garment landmarks of thesis §5.4.1. Strict PCP by part
(Table 6.12) is :func:`hri_workbench.regression.metrics.strict_pcp_by_part`.
"""

from .dataset import (
    IMAGENET_MEAN_RGB,
    RENDERER_VERSION,
    BodyPoseData,
    identity_split,
    render_bodies,
    rotate,
    rotation_angles,
)
from .fashion import FASHION_LANDMARKS, FASHION_SUBSETS, crowd_noise, fashion_subset
from .plotting import gallery, show_body
from .poses import ARM_GESTURES, LEG_GESTURES, sample_draws, sample_people
from .skeleton import LSP_JOINTS, MIRROR_ORDER, PCP_LIMBS, joint_mirror_targets, mirror_joints

__all__ = [
    "ARM_GESTURES",
    "FASHION_LANDMARKS",
    "FASHION_SUBSETS",
    "IMAGENET_MEAN_RGB",
    "LEG_GESTURES",
    "LSP_JOINTS",
    "MIRROR_ORDER",
    "PCP_LIMBS",
    "RENDERER_VERSION",
    "BodyPoseData",
    "crowd_noise",
    "fashion_subset",
    "gallery",
    "identity_split",
    "joint_mirror_targets",
    "mirror_joints",
    "render_bodies",
    "rotate",
    "rotation_angles",
    "sample_draws",
    "sample_people",
    "show_body",
]
