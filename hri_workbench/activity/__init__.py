"""Chapter 2: group activity recognition from single- and two-person descriptors.

:mod:`.labels` (activities and the 8 poses), :mod:`.video` (synthetic collective-activity
video rendered with pybullet), :mod:`.features` (HOG, trajectory sets, Fisher vectors; §2.6),
:mod:`.pairwise` (the interaction descriptor and pose-activity words; §2.4), :mod:`.energy`
(eq. 2.3 and its inference), :mod:`.ssvm` (the structured SVM of eq. 2.8), :mod:`.model`
(``GroupActivityModel`` and the variants of Table 2.1), :mod:`.loaders` (the real Collective
Activity annotations), :mod:`.experiments` (the notebook's experiments; sizes in :mod:`.sizes`),
:mod:`.thesis` (the thesis's numbers and the claims checked against a run) and :mod:`.plots`
(the figures). Submodules load on first use.
"""

from __future__ import annotations

from .._lazy import lazy_getattr
from . import sizes as sizes  # registers hw.profile().activity

_EXPORTS = {
    "GroupActivityModel": "model",
    "StructuredSVM": "ssvm",
    "ActivitySequence": "video",
    "ACTIVITIES": "labels",
    "POSES": "labels",
}

__getattr__ = lazy_getattr(__name__, _EXPORTS)
