"""Synthetic data generators (pybullet renderers, scene simulators) and real-data loaders.

Submodules load on first use: ``hw.data.faces`` (the rendered heads of §4.5 and §5.4),
``hw.data.humanoid`` (the articulated people of chapters 2 and 3), ``hw.data.cache`` (keys and
files of the generated sets).

Real data sets (DESIGN §4): ``hw.data.registry`` (the manifests of ``data_manifests/`` and the
registered sets under ``$HRI_DATA``; the ``hri-workbench data`` command), ``hw.data.archives``
(safe unpacking), and one loader per data set, each returning the object of the synthetic set it
stands in for: ``biwi``, ``lfw_net``, ``mcgill`` (:class:`~.faces.HeadPoseData`), ``parse``
(:class:`~.bodies.BodyPoseData`), ``fld`` (DeepFashion), ``cacd``, ``collective_activity_b``
(dataset A's is :mod:`hri_workbench.activity.loaders`), ``avdiar`` (AVDIAR's layout and loader;
its synthetic analogue is ``hw.data.avdiar_synth``). ``hw.data.choose`` picks the data set a
notebook runs on.
"""

from __future__ import annotations

from .._lazy import lazy_getattr

__getattr__ = lazy_getattr(__name__, {"choose": "choice"})
