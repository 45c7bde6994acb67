"""What the rendered data sets share: a dataclass of arrays, one row per image.

:class:`~hri_workbench.data.faces.HeadPoseData` and :class:`~hri_workbench.data.bodies.BodyPoseData`
hold their images and labels as numpy arrays with one row per image; :class:`ImageRows` gives
them the same row checks, length, indexing and image size.
"""

from __future__ import annotations

from dataclasses import fields

import numpy as np

__all__ = ["ImageRows"]


class ImageRows:
    """Mixin for a dataclass whose fields are arrays with one row per image of ``images``."""

    images: np.ndarray

    def _check_rows(self) -> None:
        """Every field has as many rows as ``images``; ``images`` is uint8 (N, S, S, 3)."""
        n = len(self.images)
        for f in fields(self):
            value = getattr(self, f.name)
            if len(value) != n:
                raise ValueError(f"{f.name} has {len(value)} rows but images has {n}")
        if self.images.ndim != 4 or self.images.shape[3] != 3 or self.images.dtype != np.uint8:
            raise ValueError(
                f"images must be uint8 (N, S, S, 3), got {self.images.dtype} {self.images.shape}"
            )

    def __len__(self) -> int:
        return len(self.images)

    def __getitem__(self, index):
        index = np.arange(len(self))[index] if not isinstance(index, np.ndarray) else index
        return type(self)(**{f.name: getattr(self, f.name)[index] for f in fields(self)})

    @property
    def image_size(self) -> int:
        """Side S of the square images, in pixels."""
        return self.images.shape[1]
