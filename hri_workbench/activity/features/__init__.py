"""First-level features of the group-activity model (thesis §2.6, Fig. 2.4).

The individual features of a person's box are a HOG descriptor of the box (Dalal & Triggs
[32], :mod:`.hog`) and a trajectory descriptor built from the points tracked across
``[t - Δt, t + Δt]`` (the improved dense trajectories of Wang & Schmid [179], adapted as §2.6
says; :mod:`.trajectories`); the pairwise features ``y_ij`` of two boxes are built the same way
from the trajectories that cross either box (eq. 2.2-2.3 consume them through the mappings φ₁
and φ₂). Each box's (or pair's) set of local descriptors is encoded as an improved Fisher vector
(:mod:`.fisher`). :mod:`.scenes` puts them together frame by frame: :func:`extract` gives the
local descriptor sets of every present person and pair, :class:`SceneEncoder` encodes them
(fitted on the training sequences only).
"""

from __future__ import annotations

from .fisher import FisherVectorEncoder
from .hog import hog_features
from .scenes import SceneEncoder, extract
from .trajectories import (
    HOF_BINS,
    MIN_MOTION,
    N_SPATIAL_CELLS,
    N_TEMPORAL_CELLS,
    Trajectories,
    descriptor_dim,
    descriptor_layout,
    pairwise_trajectory_features,
    select_trajectories,
    trajectory_descriptors,
    trajectory_features,
)

__all__ = [
    "HOF_BINS",
    "MIN_MOTION",
    "N_SPATIAL_CELLS",
    "N_TEMPORAL_CELLS",
    "FisherVectorEncoder",
    "SceneEncoder",
    "Trajectories",
    "descriptor_dim",
    "descriptor_layout",
    "extract",
    "hog_features",
    "pairwise_trajectory_features",
    "select_trajectories",
    "trajectory_descriptors",
    "trajectory_features",
]
