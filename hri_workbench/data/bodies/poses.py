"""Draws of the people, their poses and the cameras of the Parse-like body images (§6.2.2).

Parse's 305 images show people standing, walking, playing sports, mostly upright and filling
the frame. The synthetic analogue poses a :class:`hri_workbench.data.humanoid.Humanoid` with
angles drawn from the documented ranges below, per image; nothing here touches pybullet.

People (one per identity): a :data:`~hri_workbench.data.humanoid.BODY_SHAPES` preset drawn
uniformly, its height times U(0.94, 1.06) and its build times U(0.9, 1.1) (continuous heights
and builds around the presets), a shirt colour uniform in [0.1, 0.9]³, skin and trousers drawn
by the humanoid from the identity's seed.

Poses (degrees; U(a, b) uniform; each arm and the legs pick a gesture independently):

=============  =====  ======================  =====================  =================
arm gesture    prob.  shoulder flexion        shoulder abduction     elbow flexion
=============  =====  ======================  =====================  =================
rest           0.30   U(−15, 25)              U(3, 20)               U(0, 30)
raised         0.15   U(140, 175)             U(0, 40)               U(0, 40)
sideways       0.20   U(−10, 30)              U(60, 110)             U(0, 60)
pointing       0.15   U(60, 110)              U(0, 60)               U(0, 20)
bent (front)   0.20   U(10, 70)               U(−10, 20)             U(60, 140)
=============  =====  ======================  =====================  =================

=============  =====  ==========================================================
leg gesture    prob.  hip flexion (+ forward) and knee flexion, per leg
=============  =====  ==========================================================
stand          0.35   hips U(−5, 8), knees U(0, 10)
step           0.30   front hip U(15, 35), knee U(0, 25); back hip U(−25, −8), knee U(5, 40)
knee bent      0.15   lifted hip U(25, 80), knee U(40, 100); other hip U(−5, 5), knee U(0, 10)
walk           0.20   the humanoid's gait (``set_pose``) at phase U(0, 360), stride U(0.5, 1.3)
=============  =====  ==========================================================

The side of a step or a lifted knee is a coin toss. Head yaw U(−45, 45); the whole body tilts
forwards U(−6, 6) and sideways U(−6, 6) (the humanoid has no waist joint: a tilt of the body is
the nearest it comes to a lean). View: the person's heading relative to the camera U(−100,
100) (0: facing the camera; ±90: side views; three-quarter views in between); camera
distance U(2.5, 6) m and height U(0.5, 1.9) m above the floor; the skeleton (joints and head
top) fills U(0.72, 0.88) of the frame's side, its centre shifted by U(−0.05, 0.05) of the side
in x and y (Parse's people are cropped loosely, not centred to the pixel).

The humanoid's arm joints cannot rotate the upper arm about its axis, so arms are not crossed
over the chest ("bent" brings the hands in front of it), and its hips have no abduction, so the
legs do not spread sideways: both are limits of :mod:`hri_workbench.data.humanoid` kept as they
are.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from ..humanoid import BODY_SHAPES, HIP_SWING, KNEE_SWING

__all__ = ["ARM_GESTURES", "LEG_GESTURES", "BodyDraws", "People", "sample_draws", "sample_people"]

#: Arm gestures: name → (probability, flexion range, abduction range, elbow range), degrees.
ARM_GESTURES = {
    "rest": (0.30, (-15, 25), (3, 20), (0, 30)),
    "raised": (0.15, (140, 175), (0, 40), (0, 40)),
    "sideways": (0.20, (-10, 30), (60, 110), (0, 60)),
    "pointing": (0.15, (60, 110), (0, 60), (0, 20)),
    "bent": (0.20, (10, 70), (-10, 20), (60, 140)),
}
#: Leg gestures and their probabilities (ranges in the module docstring).
LEG_GESTURES = {"stand": 0.35, "step": 0.30, "knee_bent": 0.15, "walk": 0.20}


@dataclass
class People:
    """One row per identity: ``height`` (m), ``build``, ``shirt`` RGB in [0, 1], ``seed``."""

    height: np.ndarray
    build: np.ndarray
    shirt: np.ndarray
    seed: np.ndarray

    def __len__(self) -> int:
        return len(self.height)


def sample_people(n_identities: int, seed: int) -> People:
    """Draw ``n_identities`` people (shapes and clothes; see the module docstring)."""
    rng = np.random.default_rng([seed, 2])
    shapes = list(BODY_SHAPES.values())
    pick = rng.integers(len(shapes), size=n_identities)
    height = np.array([shapes[k].height for k in pick]) * rng.uniform(0.94, 1.06, n_identities)
    build = np.array([shapes[k].build for k in pick]) * rng.uniform(0.9, 1.1, n_identities)
    return People(
        height=height,
        build=build,
        shirt=rng.uniform(0.1, 0.9, size=(n_identities, 3)),
        seed=rng.integers(2**31, size=n_identities),
    )


@dataclass
class BodyDraws:
    """Per-image draws (angles in radians).

    Made before rendering, so that the images do not depend on the number of processes.
    """

    identity: np.ndarray  # (n,) int
    heading: np.ndarray  # (n,) the person's yaw; 0 faces the camera
    arms: np.ndarray  # (n, 6) flexion L, R, elbow L, R, abduction L, R (set_pose's order)
    legs: np.ndarray  # (n, 4) hip flexion L, R, knee flexion L, R
    head_yaw: np.ndarray  # (n,)
    tilt: np.ndarray  # (n, 2) forwards, to the person's left (set_pose's tilt)
    camera: np.ndarray  # (n, 5) distance (m), height (m), fill, x and y shift
    light: np.ndarray  # (n, 6) direction (3), ambient, diffuse, specular
    background: np.ndarray  # (n, 2, 3) gradient colours (faces.renderer.sample_backgrounds)
    clutter: np.ndarray  # (n, 8, 8) clutter shapes

    def __len__(self) -> int:
        return len(self.identity)

    def take(self, idx) -> BodyDraws:
        """The draws of the images ``idx``."""
        return BodyDraws(**{f.name: getattr(self, f.name)[idx] for f in fields(self)})


def _uniform(rng, ranges, size) -> np.ndarray:
    lo, hi = np.radians(np.asarray(ranges, dtype=float)).T
    return rng.uniform(lo, hi, size=(size, len(lo)))


def sample_arms(rng: np.random.Generator, n: int) -> np.ndarray:
    """(n, 6) arm angles in ``set_pose``'s order, each arm's gesture drawn from the table."""
    names = list(ARM_GESTURES)
    probs = np.array([ARM_GESTURES[k][0] for k in names])
    kind = rng.choice(len(names), p=probs / probs.sum(), size=(n, 2))
    out = np.empty((n, 6))
    angles = np.empty((n, 2, 3))
    for k, name in enumerate(names):
        ranges = ARM_GESTURES[name][1:]
        angles[kind == k] = _uniform(rng, ranges, int((kind == k).sum()))
    out[:, 0:2] = angles[..., 0]  # flexion (left, right)
    out[:, 2:4] = angles[..., 2]  # elbow
    out[:, 4:6] = angles[..., 1]  # abduction
    return out


def sample_legs(rng: np.random.Generator, n: int) -> np.ndarray:
    """(n, 4) hip flexions (left, right) and knee flexions (left, right), from the table."""
    names = list(LEG_GESTURES)
    probs = np.array(list(LEG_GESTURES.values()))
    kind = rng.choice(len(names), p=probs / probs.sum(), size=n)
    # (hip, knee) of leg A and leg B per gesture; A is the left leg or the right one by a coin
    table = {
        "stand": ((-5, 8), (0, 10), (-5, 8), (0, 10)),
        "step": ((15, 35), (0, 25), (-25, -8), (5, 40)),
        "knee_bent": ((25, 80), (40, 100), (-5, 5), (0, 10)),
        "walk": ((0, 360), (0.5, 1.3), (0, 0), (0, 0)),
    }
    raw = np.empty((n, 4))
    for k, name in enumerate(names):
        rows = kind == k
        lo, hi = np.asarray(table[name], dtype=float).T
        raw[rows] = rng.uniform(lo, hi, size=(int(rows.sum()), 4))
    legs = np.radians(raw[:, [0, 2, 1, 3]])  # hip A, hip B, knee A, knee B
    walk = kind == names.index("walk")
    phase, stride = np.radians(raw[walk, 0]), raw[walk, 1]
    s = np.sin(phase)
    legs[walk, 0:2] = stride[:, None] * HIP_SWING * np.stack([s, -s], 1)
    legs[walk, 2:4] = stride[:, None] * KNEE_SWING * np.maximum(0, np.stack([-s, s], 1))
    swap = rng.random(n) < 0.5
    legs[swap] = legs[swap][:, [1, 0, 3, 2]]
    return legs


def sample_draws(
    n_images: int, n_identities: int, seed: int, clutter_share: float = 0.5
) -> BodyDraws:
    """Every per-image draw of a data set (the ranges of the module docstring).

    Identities are dealt evenly over the images and shuffled. The background of each image is a
    gradient (faces' ``sample_backgrounds``), with clutter on a ``clutter_share`` of them.
    """
    # the faces' background painter: one idea of background for every rendered data set
    from ..faces.renderer import sample_backgrounds

    rng = np.random.default_rng([seed, 1])
    n = n_images
    identity = rng.permutation(np.resize(np.arange(n_identities), n))
    light = rng.normal(size=(n, 3))
    light[:, 0] = np.abs(light[:, 0]) + 0.5  # from the camera's side (+x)
    light[:, 2] = np.abs(light[:, 2]) + 0.3  # and from above
    light /= np.linalg.norm(light, axis=1, keepdims=True)
    colours, _ = sample_backgrounds(n, rng, clutter=False)
    _, shapes = sample_backgrounds(n, rng, clutter=True)
    shapes[rng.random(n) >= clutter_share] = 0.0
    return BodyDraws(
        identity=identity,
        heading=np.radians(rng.uniform(-100, 100, n)),
        arms=sample_arms(rng, n),
        legs=sample_legs(rng, n),
        head_yaw=np.radians(rng.uniform(-45, 45, n)),
        tilt=np.radians(rng.uniform(-6, 6, (n, 2))),
        camera=np.stack(
            [
                rng.uniform(2.5, 6.0, n),
                rng.uniform(0.5, 1.9, n),
                rng.uniform(0.72, 0.88, n),
                rng.uniform(-0.05, 0.05, n),
                rng.uniform(-0.05, 0.05, n),
            ],
            1,
        ),
        light=np.concatenate(
            [
                light,
                rng.uniform(0.3, 0.6, (n, 1)),
                rng.uniform(0.4, 0.8, (n, 1)),
                rng.uniform(0.0, 0.1, (n, 1)),
            ],
            1,
        ),
        background=colours,
        clutter=shapes,
    )
