"""Articulated humanoid people for pybullet scenes, posed kinematically.

A :class:`Humanoid` is one pybullet multibody (``p.createMultiBody``) made of capsules and spheres
— a pelvis base; torso, neck and head sphere; upper arms, forearms and hands; thighs, shins and
feet — with revolute joints at the neck (yaw), shoulders (flexion and abduction), elbows, hips and
knees. It has no mass and feels no gravity: :meth:`Humanoid.set_pose` puts it standing on the floor
at a floor position, facing a heading, legs swinging with a walking phase (or at given hip and knee
angles), arms and head turned as asked, optionally leaning. :meth:`Humanoid.landmarks` gives the
world positions of the 18 OpenPose / COCO landmarks (thesis §3.3, ref. [18]) in the order of
:data:`hri_workbench.gaze.geometry.LANDMARKS`, as points on the links: the joints' centres for the
neck, shoulders, elbows, wrists, hips, knees and ankles, and points on the head sphere's surface
for the nose, eyes and ears, so that the head itself hides the eyes seen from behind, and the far
ear and eye seen from the side (:func:`visible_from` tests this with rays).

Proportions (fractions of the height H, heights above the floor; Winter, *Biomechanics and Motor
Control of Human Movement*, 4th ed., 2009, Fig. 4.1, after Drillis & Contini 1966, whose segment
lengths these are):

==========================  =========  ================================================
point / segment             fraction   note
==========================  =========  ================================================
top of the head             1.000 H    head sphere of radius 0.060 H centred at 0.940 H
eyes, ears                  0.936 H    Winter's eye height; eyes ±18° from the front
nose                        0.930 H    on the sphere, straight ahead
shoulder joints, neck       0.800 H    1.8 % of H below the acromion (0.818 H)
upper arm, forearm          0.186 H,   shoulder–elbow, elbow–wrist (hand 0.108 H)
                            0.146 H
hip joints (pelvis base)    0.530 H    standing; the base drops when the legs swing
thigh, shin                 0.245 H,   hip–knee, knee–ankle
                            0.246 H
ankles                      0.039 H    feet: capsules of length 0.14 H on the floor
==========================  =========  ================================================

Widths are fractions of H times ``build``: shoulder joints ±0.115 H from the midline (the
shoulders, bar included, are 0.29 H wide: Winter's biacromial 0.259 H plus the deltoids), hip
joints ±0.055 H, chest two capsules of radius 0.060 H (0.21 H wide, 0.12 H deep), upper arm,
forearm, thigh and shin radii 0.026, 0.022, 0.042 and 0.030 H. The head and the feet scale with H
only (their size varies little with build, and the soles then stay on the floor).
:data:`BODY_SHAPES` are a few (height, build) presets. All proportions are adult ones: a child is
a short, slim adult here (a simplification; children's heads are relatively larger).

Frames: the world's z is up; a person's own body frame has x forward (along ``heading``), y to
their left, z up. Joint angles are in radians; positive flexion moves a limb forward (the knee:
backwards), positive abduction moves an arm out sideways, positive head yaw turns the head to the
person's left.

This geometry is written by hand: no library at hand builds articulated humanoids for pybullet.
It is one module of some 600 lines on purpose: the proportions, the body built from them, its
pose and its landmark queries are one skeleton, which chapter 2's numpy kinematics
(:mod:`hri_workbench.activity.video.kinematics`, tested against this module) mirror name for
name.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._pybullet import pybullet as p
from ..validation import check_real

__all__ = [
    "BODY_SHAPES",
    "LANDMARK_LINKS",
    "LANDMARK_ORDER",
    "LINK_NAMES",
    "BodyShape",
    "Humanoid",
    "visible_from",
]

#: The 18 landmarks, in the order of :data:`hri_workbench.gaze.geometry.LANDMARKS` (repeated here
#: so that this module does not import the gaze package; a test checks they agree).
LANDMARK_ORDER = (
    "nose", "neck",
    "right_shoulder", "right_elbow", "right_wrist",
    "left_shoulder", "left_elbow", "left_wrist",
    "right_hip", "right_knee", "right_ankle",
    "left_hip", "left_knee", "left_ankle",
    "right_eye", "left_eye", "right_ear", "left_ear",
)  # fmt: skip


@dataclass(frozen=True)
class BodyShape:
    """A preset body: ``height`` in metres and ``build`` (the factor on every width)."""

    height: float
    build: float


#: Body presets (metres; build 1 = average widths). Adult heights around the adult mean of about
#: 1.7 m; a 1.2 m child (about 7 years old) and a 1.55 m teenager.
BODY_SHAPES: dict[str, BodyShape] = {
    "child": BodyShape(1.20, 0.80),
    "teen": BodyShape(1.55, 0.88),
    "slim": BodyShape(1.76, 0.85),
    "average": BodyShape(1.72, 1.00),
    "short": BodyShape(1.60, 1.05),
    "broad": BodyShape(1.82, 1.22),
}

# heights above the floor, fractions of H
_HEAD_CENTRE = 0.940
_HEAD_RADIUS = 0.060
_NOSE = 0.930
_EYES = 0.936
_SHOULDER = 0.800
_HIP = 0.530
_UPPER_ARM, _FOREARM = 0.186, 0.146
_THIGH, _SHIN = 0.245, 0.246
_ANKLE = _HIP - _THIGH - _SHIN  # 0.039
_EYE_AZIMUTH = np.radians(18.0)  # interpupillary distance about 0.037 H on the sphere
# widths, fractions of H (times build)
_SHOULDER_Y = 0.115
_HIP_Y = 0.055
# how deep a joint-centre landmark lies inside the shapes around it (fractions of H times build):
# the largest distance from the joint centre to the surface of the thickest shape enclosing it
_DEPTH = {
    "neck": 0.045,  # the shoulder bar
    "shoulder": 0.060,  # the bar's end cap, centred 0.015 H inside the joint
    "elbow": 0.026,
    "wrist": 0.022,
    "hip": 0.070,  # the pelvis capsule's end cap
    "knee": 0.042,
}

#: Limits the pose is clipped to (radians): head yaw, shoulder flexion, abduction, elbow flexion.
HEAD_YAW_LIMIT = 1.4  # about 80°, the neck's comfortable rotation
SHOULDER_FLEXION_RANGE = (-1.0, 3.1)
SHOULDER_ABDUCTION_RANGE = (-0.2, 3.0)
ELBOW_RANGE = (0.0, 2.6)
#: Abduction of the arms when ``set_pose`` is given four arm angles (keeps them off the chest).
REST_ABDUCTION = 0.08
#: Leg swing of a walking stride of ``stride = 1`` (radians): hip flexion/extension and the peak
#: knee flexion of the trailing leg (a normal gait swings the hips by about ±20° and flexes the
#: knees up to about 60°; we use a gentler knee at three frames a second).
HIP_SWING = 0.35
KNEE_SWING = 0.6
#: Knee flexion range (radians) of ``set_pose``'s ``legs``: straight to a deep bend.
KNEE_RANGE = (0.0, 2.4)

LINK_NAMES = (
    "torso", "neck", "head",
    "left_shoulder", "left_upper_arm", "left_forearm", "left_hand",
    "right_shoulder", "right_upper_arm", "right_forearm", "right_hand",
    "left_thigh", "left_shin", "left_foot",
    "right_thigh", "right_shin", "right_foot",
)  # fmt: skip
_L = {name: i for i, name in enumerate(LINK_NAMES)}
# revolute joints set by set_pose, by link index (a link's index is its joint's)
_J_NECK = _L["neck"]
_J_ARMS = (
    _L["left_shoulder"],  # flexion
    _L["left_upper_arm"],  # abduction
    _L["left_forearm"],  # elbow
    _L["right_shoulder"],
    _L["right_upper_arm"],
    _L["right_forearm"],
)
_J_LEGS = (_L["left_thigh"], _L["left_shin"], _L["right_thigh"], _L["right_shin"])
_POSED_JOINTS = (_J_NECK, *_J_ARMS, *_J_LEGS)

_SKIN_TONES = np.array(
    [[255, 224, 196], [241, 194, 160], [224, 172, 135], [198, 134, 96], [160, 104, 70],
     [120, 78, 52], [88, 56, 38]],
) / 255.0  # fmt: skip
_TROUSER_TONES = np.array(
    [[0.15, 0.17, 0.25], [0.2, 0.2, 0.2], [0.35, 0.3, 0.22], [0.1, 0.1, 0.12], [0.3, 0.35, 0.45]]
)

#: The link each landmark lies on.
_LANDMARK_LINK = {
    "nose": "head", "neck": "neck",
    "right_shoulder": "right_upper_arm", "right_elbow": "right_forearm",
    "right_wrist": "right_forearm",
    "left_shoulder": "left_upper_arm", "left_elbow": "left_forearm", "left_wrist": "left_forearm",
    "right_hip": "right_thigh", "right_knee": "right_shin", "right_ankle": "right_shin",
    "left_hip": "left_thigh", "left_knee": "left_shin", "left_ankle": "left_shin",
    "right_eye": "head", "left_eye": "head", "right_ear": "head", "left_ear": "head",
}  # fmt: skip
#: (18,) index of the link each landmark lies on, in :data:`LANDMARK_ORDER` (the base would be −1).
LANDMARK_LINKS = np.array([_L[_LANDMARK_LINK[name]] for name in LANDMARK_ORDER], dtype=np.int64)
LANDMARK_LINKS.setflags(write=False)

_Q_ALONG_Y = p.getQuaternionFromEuler((np.pi / 2, 0.0, 0.0))  # a capsule's axis z → y
_Q_ALONG_X = p.getQuaternionFromEuler((0.0, np.pi / 2, 0.0))  # z → x
_Q_ID = (0.0, 0.0, 0.0, 1.0)


def _sphere_point(radius: float, azimuth: float, elevation: float) -> np.ndarray:
    """The point of a sphere (centred at the origin of the head frame) in a direction.

    The azimuth turns from the face's +x towards the person's left (+y), the elevation upwards.
    """
    return radius * np.array(
        [
            np.cos(elevation) * np.cos(azimuth),
            np.cos(elevation) * np.sin(azimuth),
            np.sin(elevation),
        ]
    )


def _quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of pybullet quaternions (..., 4) in (x, y, z, w) order."""
    x, y, z, w = np.moveaxis(np.asarray(q, dtype=np.float64), -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


class Humanoid:
    """An articulated person in a pybullet scene (see the module docstring for its skeleton).

    Parameters
    ----------
    client_id : int
        The pybullet physics client to build it in.
    height : float, default 1.7
        Standing height H, metres; every length is a fraction of it.
    build : float, default 1.0
        Factor on every width (0.8 slim … 1.25 broad).
    colour : (float, float, float), optional
        RGB (0–1) of the shirt (torso and arms); drawn from ``seed`` if not given. The trousers'
        and the skin's colours are drawn from ``seed``.
    seed : int or numpy.random.Generator, optional

    Attributes
    ----------
    body_id : int
        The multibody's unique id in ``client_id``.
    height, build : float
    """

    def __init__(
        self,
        client_id: int,
        height: float = 1.7,
        build: float = 1.0,
        colour: tuple[float, float, float] | None = None,
        seed: int | np.random.Generator | None = None,
    ) -> None:
        check_real(height, "height", low=0.5, high=2.5)  # metres
        check_real(build, "build", low=0.5, high=2.0)
        rng = np.random.default_rng(seed)
        if colour is None:
            colour = tuple(rng.uniform(0.1, 0.9, size=3))
        colour = tuple(float(c) for c in colour)
        if len(colour) != 3 or not all(0.0 <= c <= 1.0 for c in colour):
            raise ValueError(f"colour must be three numbers in [0, 1], got {colour}")
        self.client_id = int(client_id)
        self.height = float(height)
        self.build = float(build)
        self.colour = colour
        self.skin = tuple(_SKIN_TONES[rng.integers(len(_SKIN_TONES))])
        self.trousers = tuple(_TROUSER_TONES[rng.integers(len(_TROUSER_TONES))])
        self.body_id = self._build()
        self._landmark_setup()
        self.set_pose(0.0, 0.0, 0.0)

    @classmethod
    def from_shape(cls, client_id: int, shape: str, **kwargs) -> Humanoid:
        """A humanoid of one of the :data:`BODY_SHAPES` presets (``kwargs``: colour, seed)."""
        if shape not in BODY_SHAPES:
            raise ValueError(f"shape must be one of {tuple(BODY_SHAPES)}, got {shape!r}")
        s = BODY_SHAPES[shape]
        return cls(client_id, height=s.height, build=s.build, **kwargs)

    # ----------------------------------------------------------------------------------------
    # construction

    def _build(self) -> int:
        H, b, cid = self.height, self.build, self.client_id
        shirt, trousers, skin = (*self.colour, 1.0), (*self.trousers, 1.0), (*self.skin, 1.0)
        shoes = (0.12, 0.1, 0.09, 1.0)

        def capsule(radius, length, centre=(0.0, 0.0, 0.0), orientation=_Q_ID, rgba=shirt):
            col = p.createCollisionShape(
                p.GEOM_CAPSULE,
                radius=radius,
                height=length,
                collisionFramePosition=centre,
                collisionFrameOrientation=orientation,
                physicsClientId=cid,
            )
            vis = p.createVisualShape(
                p.GEOM_CAPSULE,
                radius=radius,
                length=length,
                visualFramePosition=centre,
                visualFrameOrientation=orientation,
                rgbaColor=rgba,
                physicsClientId=cid,
            )
            return col, vis

        def compound(parts, rgba):
            kw = {
                "shapeTypes": [p.GEOM_CAPSULE] * len(parts),
                "radii": [r for r, _, _, _ in parts],
                "collisionFramePositions": [c for _, _, c, _ in parts],
                "collisionFrameOrientations": [o for _, _, _, o in parts],
            }
            col = p.createCollisionShapeArray(
                **kw, lengths=[length for _, length, _, _ in parts], physicsClientId=cid
            )
            vis = p.createVisualShapeArray(
                shapeTypes=kw["shapeTypes"],
                radii=kw["radii"],
                lengths=[length for _, length, _, _ in parts],
                visualFramePositions=kw["collisionFramePositions"],
                visualFrameOrientations=kw["collisionFrameOrientations"],
                physicsClientId=cid,
            )
            return col, vis, rgba

        shoulder_rel = (_SHOULDER - _HIP) * H
        chest_lo, chest_hi = 0.03 * H, 0.23 * H
        torso = compound(
            [
                (0.060 * H * b, chest_hi - chest_lo, (0.0, s * 0.045 * H * b, 0.13 * H), _Q_ID)
                for s in (1.0, -1.0)
            ]
            + [(0.045 * H * b, 0.20 * H * b, (0.0, 0.0, shoulder_rel), _Q_ALONG_Y)],
            shirt,
        )
        head_col = p.createCollisionShape(
            p.GEOM_SPHERE, radius=_HEAD_RADIUS * H, physicsClientId=cid
        )
        head_vis = p.createVisualShape(
            p.GEOM_SPHERE, radius=_HEAD_RADIUS * H, rgbaColor=skin, physicsClientId=cid
        )
        none = (-1, -1)
        lu, lf, lt, ls = _UPPER_ARM * H, _FOREARM * H, _THIGH * H, _SHIN * H
        foot_r = 0.022 * H
        links = []  # (name, parent link name or None, joint type, axis, joint position, shapes)
        links.append(("torso", None, p.JOINT_FIXED, (0, 0, 1), (0, 0, 0), torso))
        neck = capsule(0.028 * H * b, 0.05 * H, (0, 0, 0.04 * H), rgba=skin)
        links.append(("neck", "torso", p.JOINT_REVOLUTE, (0, 0, 1), (0, 0, shoulder_rel), neck))
        head_pos = (0, 0, (_HEAD_CENTRE - _SHOULDER) * H)
        links.append(("head", "neck", p.JOINT_FIXED, (0, 0, 1), head_pos, (head_col, head_vis)))
        for side, s in (("left", 1.0), ("right", -1.0)):
            links.append(
                (
                    f"{side}_shoulder",
                    "torso",
                    p.JOINT_REVOLUTE,
                    (0, -1, 0),
                    (0, s * _SHOULDER_Y * H * b, shoulder_rel),
                    none,
                )
            )
            upper = capsule(0.026 * H * b, lu, (0, 0, -lu / 2))
            links.append(
                (f"{side}_upper_arm", f"{side}_shoulder", p.JOINT_REVOLUTE, (s, 0, 0), (0, 0, 0),
                 upper)
            )  # fmt: skip
            fore = capsule(0.022 * H * b, lf, (0, 0, -lf / 2))
            links.append(
                (f"{side}_forearm", f"{side}_upper_arm", p.JOINT_REVOLUTE, (0, -1, 0),
                 (0, 0, -lu), fore)
            )  # fmt: skip
            hand = capsule(0.020 * H * b, 0.04 * H, (0, 0, -0.045 * H), rgba=skin)
            links.append(
                (f"{side}_hand", f"{side}_forearm", p.JOINT_FIXED, (0, 0, 1), (0, 0, -lf), hand)
            )
        for side, s in (("left", 1.0), ("right", -1.0)):
            thigh = capsule(0.042 * H * b, lt, (0, 0, -lt / 2), rgba=trousers)
            links.append(
                (f"{side}_thigh", None, p.JOINT_REVOLUTE, (0, -1, 0), (0, s * _HIP_Y * H * b, 0),
                 thigh)
            )  # fmt: skip
            shin = capsule(0.030 * H * b, ls, (0, 0, -ls / 2), rgba=trousers)
            links.append(
                (f"{side}_shin", f"{side}_thigh", p.JOINT_REVOLUTE, (0, 1, 0), (0, 0, -lt), shin)
            )
            foot = capsule(
                foot_r, 0.10 * H, (0.035 * H, 0, foot_r - _ANKLE * H), _Q_ALONG_X, rgba=shoes
            )
            links.append(
                (f"{side}_foot", f"{side}_shin", p.JOINT_FIXED, (0, 0, 1), (0, 0, -ls), foot)
            )
        assert tuple(name for name, *_ in links) == LINK_NAMES
        colours = {}
        cols, viss = [], []
        for i, (_, _, _, _, _, shapes) in enumerate(links):
            if len(shapes) == 3:  # compound: coloured after creation
                colours[i] = shapes[2]
            cols.append(shapes[0])
            viss.append(shapes[1])
        n = len(links)
        pelvis = capsule(0.060 * H * b, 0.09 * H * b, orientation=_Q_ALONG_Y, rgba=trousers)
        body = p.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=pelvis[0],
            baseVisualShapeIndex=pelvis[1],
            basePosition=(0.0, 0.0, _HIP * H),
            linkMasses=[0.0] * n,
            linkCollisionShapeIndices=cols,
            linkVisualShapeIndices=viss,
            linkPositions=[pos for *_, pos, _ in links],
            linkOrientations=[_Q_ID] * n,
            linkInertialFramePositions=[(0.0, 0.0, 0.0)] * n,
            linkInertialFrameOrientations=[_Q_ID] * n,
            linkParentIndices=[0 if par is None else _L[par] + 1 for _, par, *_ in links],
            linkJointTypes=[jt for _, _, jt, *_ in links],
            linkJointAxis=[axis for _, _, _, axis, *_ in links],
            physicsClientId=cid,
        )
        if body < 0:
            raise RuntimeError("pybullet could not create the humanoid")
        for i, rgba in colours.items():
            p.changeVisualShape(body, i, rgbaColor=rgba, physicsClientId=cid)
        return body

    def _landmark_setup(self) -> None:
        H, r = self.height, _HEAD_RADIUS * self.height
        nose_el = np.arcsin((_NOSE - _HEAD_CENTRE) / _HEAD_RADIUS)
        eye_el = np.arcsin((_EYES - _HEAD_CENTRE) / _HEAD_RADIUS)
        zero = np.zeros(3)
        wrist, ankle = np.array([0, 0, -_FOREARM * H]), np.array([0, 0, -_SHIN * H])
        table = {
            "nose": ("head", _sphere_point(r, 0.0, nose_el)),
            "neck": ("neck", zero),
            "right_shoulder": ("right_upper_arm", zero),
            "right_elbow": ("right_forearm", zero),
            "right_wrist": ("right_forearm", wrist),
            "left_shoulder": ("left_upper_arm", zero),
            "left_elbow": ("left_forearm", zero),
            "left_wrist": ("left_forearm", wrist),
            "right_hip": ("right_thigh", zero),
            "right_knee": ("right_shin", zero),
            "right_ankle": ("right_shin", ankle),
            "left_hip": ("left_thigh", zero),
            "left_knee": ("left_shin", zero),
            "left_ankle": ("left_shin", ankle),
            "right_eye": ("head", _sphere_point(r, -_EYE_AZIMUTH, eye_el)),
            "left_eye": ("head", _sphere_point(r, _EYE_AZIMUTH, eye_el)),
            "right_ear": ("head", _sphere_point(r, -np.pi / 2, eye_el)),
            "left_ear": ("head", _sphere_point(r, np.pi / 2, eye_el)),
        }
        assert all(table[name][0] == _LANDMARK_LINK[name] for name in LANDMARK_ORDER)
        links = LANDMARK_LINKS
        self._links = links
        self._queried = np.unique(np.append(links, _L["head"]))
        self._row = np.searchsorted(self._queried, links)
        self._head_row = int(np.searchsorted(self._queried, _L["head"]))
        self._offsets = np.array([table[name][1] for name in LANDMARK_ORDER], dtype=np.float64)
        depth = {name: frac * H * self.build for name, frac in _DEPTH.items()}
        depth["ankle"] = 0.04 * H * max(self.build, 1.0)  # inside the foot, which scales with H
        self._depths = np.array(
            [depth.get(name.split("_")[-1], 0.0) for name in LANDMARK_ORDER], dtype=np.float64
        )

    # ----------------------------------------------------------------------------------------
    # pose

    def set_pose(
        self,
        x: float,
        y: float,
        heading: float,
        walk_phase: float = 0.0,
        arms=(0.0, 0.0, 0.0, 0.0),
        head_yaw: float = 0.0,
        stride: float = 1.0,
        legs=None,
        tilt=(0.0, 0.0),
    ) -> None:
        """Stand on the floor at (``x``, ``y``) facing ``heading`` (world yaw, radians).

        Parameters
        ----------
        x, y, heading : float
        walk_phase : float, default 0
            Phase φ of the gait cycle (radians; 2π per two steps). The left hip flexes by
            ``stride`` × :data:`HIP_SWING` × sin φ, the right one by the opposite, and the
            trailing leg's knee bends by ``stride`` × :data:`KNEE_SWING` × max(0, −sin φ_leg).
            φ = 0 (or a multiple of π) stands straight. The pelvis is lowered so that the lower
            ankle stays at its standing height (the stance foot on the floor).
        arms : sequence of 4 or 6 floats
            (left shoulder, right shoulder, left elbow, right elbow) flexion, optionally followed
            by (left, right) shoulder abduction (:data:`REST_ABDUCTION` when not given).
            Shoulder flexion raises the arm forwards (π/2: horizontal, pointing ahead), elbow
            flexion bends the forearm forwards/up, abduction raises the arm sideways. Clipped
            to :data:`SHOULDER_FLEXION_RANGE`, :data:`ELBOW_RANGE`,
            :data:`SHOULDER_ABDUCTION_RANGE`.
        head_yaw : float, default 0
            The head's turn relative to the body, positive to the person's left; clipped to
            ±:data:`HEAD_YAW_LIMIT`.
        stride : float, default 1
            Amplitude of the leg swing (0: legs straight whatever the phase; 1: a walk).
        legs : sequence of 4 floats, optional
            (left, right) hip flexion and (left, right) knee flexion, instead of the gait's
            (``walk_phase`` and ``stride`` are then ignored): a step, a knee lifted. Knees are
            clipped to :data:`KNEE_RANGE`; the pelvis is lowered by the same rule.
        tilt : (float, float), default (0, 0)
            The whole body's lean forwards and to the person's left, about the pelvis (the
            humanoid has no waist joint; the feet leave the floor a little).
        """
        a = np.asarray(arms, dtype=np.float64).ravel()
        if a.shape not in ((4,), (6,)):
            raise ValueError(f"arms must have 4 or 6 angles, got shape {a.shape}")
        values = np.array([x, y, heading, walk_phase, head_yaw, stride], dtype=np.float64)
        lean = np.asarray(tilt, dtype=np.float64).ravel()
        if lean.shape != (2,):
            raise ValueError(f"tilt must have 2 angles, got shape {lean.shape}")
        chosen = None if legs is None else np.asarray(legs, dtype=np.float64).ravel()
        if chosen is not None and chosen.shape != (4,):
            raise ValueError(f"legs must have 4 angles, got shape {chosen.shape}")
        extra = [lean] if chosen is None else [lean, chosen]
        if not (np.isfinite(values).all() and all(np.isfinite(v).all() for v in [a, *extra])):
            raise ValueError("set_pose's arguments must be finite")
        abd = a[4:6] if len(a) == 6 else np.full(2, REST_ABDUCTION)
        flex = np.clip(a[0:2], *SHOULDER_FLEXION_RANGE)
        elbow = np.clip(a[2:4], *ELBOW_RANGE)
        abd = np.clip(abd, *SHOULDER_ABDUCTION_RANGE)
        if chosen is None:
            s = np.sin(walk_phase)
            hips = float(stride) * HIP_SWING * np.array([s, -s])
            knees = float(stride) * KNEE_SWING * np.maximum(0.0, np.array([-s, s]))
        else:
            hips, knees = chosen[:2], np.clip(chosen[2:], *KNEE_RANGE)
        H = self.height
        drop = _THIGH * H * np.cos(hips) + _SHIN * H * np.cos(hips - knees)
        z = float(drop.max()) + _ANKLE * H
        cid = self.client_id
        p.resetBasePositionAndOrientation(
            self.body_id,
            (float(x), float(y), z),
            # 0.0 − lean: a zero tilt gives +0.0, the quaternion of the heading alone
            p.getQuaternionFromEuler((0.0 - float(lean[1]), float(lean[0]), float(heading))),
            physicsClientId=cid,
        )
        angles = [
            float(np.clip(head_yaw, -HEAD_YAW_LIMIT, HEAD_YAW_LIMIT)),
            flex[0], abd[0], elbow[0], flex[1], abd[1], elbow[1],
            hips[0], knees[0], hips[1], knees[1],
        ]  # fmt: skip
        p.resetJointStatesMultiDof(
            self.body_id,
            list(_POSED_JOINTS),
            [[float(v)] for v in angles],
            physicsClientId=cid,
        )

    # ----------------------------------------------------------------------------------------
    # queries

    def _link_frames(self) -> tuple[np.ndarray, np.ndarray]:
        states = p.getLinkStates(
            self.body_id,
            [int(i) for i in self._queried],
            computeForwardKinematics=True,
            physicsClientId=self.client_id,
        )
        pos = np.array([s[4] for s in states], dtype=np.float64)
        rot = _quat_to_matrix(np.array([s[5] for s in states], dtype=np.float64))
        return pos, rot

    def landmarks(self) -> np.ndarray:
        """World positions (18, 3) of the landmarks, in :data:`LANDMARK_ORDER`."""
        pos, rot = self._link_frames()
        return pos[self._row] + np.einsum("jab,jb->ja", rot[self._row], self._offsets)

    def landmark_links(self) -> np.ndarray:
        """(18,) index of the link each landmark lies on (−1 would be the base)."""
        return self._links.copy()

    def landmark_depths(self) -> np.ndarray:
        """(18,) how deep (metres) each landmark lies below the surface of its link.

        0 for the nose, eyes and ears (on the head sphere), at most the enclosing shape's
        thickness for the joint centres. A ray from a viewpoint to an unhidden landmark first
        hits the body at most this far before it (see :meth:`visibility`).
        """
        return self._depths.copy()

    def visibility(self, origin, tolerance: float = 0.02) -> np.ndarray:
        """(18,) whether each landmark is seen from ``origin`` (3,) (world, metres).

        Seen: the first thing the ray to it hits is this body, within :meth:`landmark_depths` +
        ``tolerance`` of the landmark (:func:`visible_from`). Other bodies of the scene occlude
        too.
        """
        return visible_from(
            self.client_id,
            origin,
            self.landmarks(),
            tolerance=self._depths + float(tolerance),
            body_id=self.body_id,
        )

    def head(self) -> np.ndarray:
        """World position (3,) of the head sphere's centre."""
        state = p.getLinkState(
            self.body_id, _L["head"], computeForwardKinematics=True, physicsClientId=self.client_id
        )
        return np.array(state[4], dtype=np.float64)

    @property
    def head_radius(self) -> float:
        """Radius (m) of the head sphere, 0.06 H."""
        return _HEAD_RADIUS * self.height

    def remove(self) -> None:
        """Remove the body from the scene (idempotent)."""
        if self.body_id is not None:
            p.removeBody(self.body_id, physicsClientId=self.client_id)
            self.body_id = None


def visible_from(client_id: int, origin, points, tolerance=0.02, body_id=None) -> np.ndarray:
    """Whether each point (n, 3) is seen from ``origin`` (3,).

    Seen: the ray from ``origin`` to the point hits nothing, or first hits (``body_id``, when
    given) within ``tolerance`` metres of the point. ``tolerance`` is a float or one per point
    (n,): landmarks on a surface need only a small margin, joint centres inside a limb need the
    limb's thickness (:meth:`Humanoid.landmark_depths`). A hidden landmark's ray stops on
    whatever hides it — the back of the head for the eyes of a person seen from behind. One
    ``rayTestBatch`` call (at most 16384 rays).
    """
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ValueError(f"points must have shape (n, 3), got {pts.shape}")
    o = np.asarray(origin, dtype=np.float64).reshape(3)
    tol = np.broadcast_to(np.asarray(tolerance, dtype=np.float64), (len(pts),))
    if len(pts) == 0:
        return np.zeros(0, dtype=bool)
    hits = p.rayTestBatch([tuple(o)] * len(pts), [tuple(q) for q in pts], physicsClientId=client_id)
    body = np.array([h[0] for h in hits])
    where = np.array([h[3] for h in hits], dtype=np.float64)
    close = np.linalg.norm(where - pts, axis=1) <= tol
    if body_id is not None:
        close &= body == np.broadcast_to(np.asarray(body_id), (len(pts),))
    return (body < 0) | close
