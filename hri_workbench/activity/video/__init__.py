"""Synthetic collective-activity videos — the data sets of thesis §2.7, made up.

The Collective Activity data sets (dataset *A*, Choi et al. [25]; dataset *B*, Choi and Savarese
[22]; *A'*, *A* with one dominant activity per frame) cannot be fetched here, so this package
stages their activities with the articulated people of :mod:`hri_workbench.data.humanoid` in
front of a static camera, and annotates them as the real sets are annotated: a box, an activity,
a discrete pose and a group per person, on every 10th frame for *A* and every 3rd for *A'* and
*B*. It also gives what the thesis measures from the images: ground positions (the
"projection-free 3D positions" of Fig. 2.2, exact here) and point trajectories (the dense tracks
of §2.6, Fig. 2.4: points fixed on the bodies' surfaces, projected every frame).

A sequence is made in these steps, one module each:

====================  ==========================================================================
:mod:`.sequence`      the format, :class:`ActivitySequence`; frame selection; dataset *A'*
:mod:`.camera`        the static pinhole camera and projection
:mod:`.staging`       the ground region; plans of standing, talking and queueing groups
:mod:`.paths`         paths, formations and passes of moving groups
:mod:`.groups_a`      dataset *A*'s groups
:mod:`.segments_b`    dataset *B*'s activities and their changes
:mod:`.motion`        steering, headings, the walking animation and the arms
:mod:`.kinematics`    the humanoid's forward kinematics in numpy
:mod:`.shapes`        the body's capsules and spheres: tracked points, bounding spheres
:mod:`.annotation`    boxes, poses and tracks seen by a camera
:mod:`.simulation`    :func:`simulate`: one sequence staged and annotated
:mod:`.rendering`     :func:`render`: the frames, with pybullet's TinyRenderer
:mod:`.datasets`      :func:`make_dataset`: many sequences, cached on disk
====================  ==========================================================================

The kinematics are computed in numpy (:func:`body_frames` repeats the humanoid's forward
kinematics, tested against pybullet), so :func:`simulate` needs no pybullet client; :func:`render`
does. Everything here — choreography, kinematics, annotation — is written by hand: no library
stages group activities.
"""

from __future__ import annotations

from .annotation import MIN_VISIBLE, reproject
from .camera import make_camera, project
from .datasets import GENERATOR_VERSION, make_dataset
from .kinematics import body_frames, body_landmarks
from .rendering import render
from .sequence import ANNOTATION_EVERY, FPS, ActivitySequence, dominant_sequence
from .simulation import N_TRACK_POINTS, simulate
from .staging import GROUND_REGION

__all__ = [
    "ANNOTATION_EVERY",
    "FPS",
    "GENERATOR_VERSION",
    "GROUND_REGION",
    "MIN_VISIBLE",
    "N_TRACK_POINTS",
    "ActivitySequence",
    "body_frames",
    "body_landmarks",
    "dominant_sequence",
    "make_camera",
    "make_dataset",
    "project",
    "render",
    "reproject",
    "simulate",
]
