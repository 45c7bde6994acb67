"""Synthetic data generators (pybullet renderers, scene simulators) and real-data loaders.

Submodules load on first use: ``hw.data.faces`` (the rendered heads of §4.5 and §5.4),
``hw.data.humanoid`` (the articulated people of chapters 2 and 3), ``hw.data.cache`` (keys and
files of the generated sets), ``hw.data.avdiar`` (AVDIAR's layout and loader, and its
synthetic analogue in ``hw.data.avdiar_synth``).
"""

from __future__ import annotations

from .._lazy import lazy_getattr

__getattr__ = lazy_getattr(__name__, {})
