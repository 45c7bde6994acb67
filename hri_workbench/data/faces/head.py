"""A parametric head built from ellipsoids: our stand-in for the MakeHuman models of thesis §4.5.

The thesis rendered 50 MakeHuman body models whose age, gender and skin colour were drawn at
random. MakeHuman cannot run here, so each *identity* is a head of about 1 100 triangles made of
ellipsoids — skull, jaw, nose, eyeballs and irises, brows, mouth, ears, hair, neck — whose
proportions, skin, iris and hair colours and hair style are drawn per identity.

Head frame (metres), the same as the world frame at zero pose: x towards the subject's own left,
y backwards (the face looks towards −y, where the camera is), z up. All the parts are merged into
one mesh per identity, coloured through a 16-texel palette texture, because pybullet's
TinyRenderer pays for every shape as well as every triangle (a merged mesh renders about twice as
fast as separate shapes).

This geometry is written by hand: no library generates such heads.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...validation import check_int

__all__ = [
    "LANDMARK_NAMES",
    "MIRROR_ORDER",
    "HeadIdentity",
    "HeadMesh",
    "build_mesh",
    "face_points",
    "landmark_points",
    "sample_identities",
]

#: The five facial landmarks of FLD-style data (§5.4.4), in this order. "Left" and "right" are the
#: subject's own: at zero pose the left eye is on the image's right.
LANDMARK_NAMES = ("left_eye", "right_eye", "nose", "left_mouth", "right_mouth")
#: Where each landmark goes when the image is mirrored (left and right swap).
MIRROR_ORDER = (1, 0, 2, 4, 3)

# palette texels
SKIN, LIPS, EYE_WHITE, IRIS, BROW, HAIR, EAR, NECK = range(8)
PALETTE_SIZE = 16


@dataclass(frozen=True)
class Ellipsoid:
    """One part: centre, semi-axes (head frame), tessellation and palette colour."""

    centre: tuple[float, float, float]
    radii: tuple[float, float, float]
    colour: int
    segments: tuple[int, int] = (10, 6)


@dataclass(frozen=True)
class HeadIdentity:
    """Everything that makes one synthetic person look like themselves.

    Attributes
    ----------
    index : int
    scale : float
        Overall head size (about 0.9–1.1).
    skull, jaw : tuple of float
        Semi-axes (x, y, z) of the skull and jaw ellipsoids, metres.
    eye_spacing, eye_height, eye_size : float
        Eyes' azimuth from the midline (radians), elevation (radians), eyeball radius (m).
    nose_length, nose_width : float
    mouth_width, mouth_height : float
        Elevation of the mouth below the jaw centre (radians) and its half width (m).
    ear_size : float
    hair_style : str
        ``"bald"``, ``"short"`` or ``"long"``.
    palette : numpy.ndarray
        (16, 3) uint8 colours: skin, lips, eye white, iris, brows, hair, ears, neck.
    """

    index: int
    scale: float
    skull: tuple[float, float, float]
    jaw: tuple[float, float, float]
    eye_spacing: float
    eye_height: float
    eye_size: float
    nose_length: float
    nose_width: float
    mouth_width: float
    mouth_height: float
    ear_size: float
    hair_style: str
    palette: np.ndarray


_SKIN_TONES = np.array(
    [
        [255, 224, 196],
        [241, 194, 160],
        [224, 172, 135],
        [198, 134, 96],
        [160, 104, 70],
        [120, 78, 52],
        [88, 56, 38],
    ],
    dtype=float,
)
_HAIR_TONES = np.array(
    [
        [20, 16, 14],
        [60, 40, 28],
        [110, 74, 44],
        [170, 130, 80],
        [220, 190, 130],
        [150, 60, 30],
        [130, 130, 130],
        [235, 235, 230],
    ],
    dtype=float,
)
_IRIS_TONES = np.array(
    [[60, 40, 25], [95, 65, 40], [70, 100, 140], [80, 110, 80], [40, 40, 45]], dtype=float
)


def sample_identities(n: int, seed: int = 0) -> list[HeadIdentity]:
    """Draw ``n`` identities; the same ``seed`` gives the same people."""
    check_int(n, "n_identities", low=1)
    rng = np.random.default_rng(seed)
    people = []
    for i in range(n):
        s = rng.uniform(0.9, 1.1)
        skin = _SKIN_TONES[rng.integers(len(_SKIN_TONES))] * rng.uniform(0.92, 1.05)
        hair = _HAIR_TONES[rng.integers(len(_HAIR_TONES))] * rng.uniform(0.85, 1.1)
        palette = np.zeros((PALETTE_SIZE, 3))
        palette[SKIN] = skin
        palette[LIPS] = skin * np.array([0.85, 0.55, 0.55])
        palette[EYE_WHITE] = [235, 235, 228]
        palette[IRIS] = _IRIS_TONES[rng.integers(len(_IRIS_TONES))]
        palette[BROW] = hair * 0.7
        palette[HAIR] = hair
        palette[EAR] = skin * 0.93
        palette[NECK] = skin * 0.9
        people.append(
            HeadIdentity(
                index=i,
                scale=s,
                skull=(
                    0.072 * rng.uniform(0.92, 1.08),
                    0.088 * rng.uniform(0.94, 1.06),
                    0.092 * rng.uniform(0.94, 1.06),
                ),
                jaw=(
                    0.058 * rng.uniform(0.88, 1.12),
                    0.066 * rng.uniform(0.92, 1.08),
                    0.052 * rng.uniform(0.88, 1.12),
                ),
                eye_spacing=np.deg2rad(rng.uniform(25, 31)),
                eye_height=np.deg2rad(rng.uniform(-2, 6)),
                eye_size=0.0115 * rng.uniform(0.9, 1.1),
                nose_length=0.022 * rng.uniform(0.8, 1.25),
                nose_width=0.012 * rng.uniform(0.85, 1.2),
                mouth_width=0.021 * rng.uniform(0.85, 1.15),
                mouth_height=np.deg2rad(rng.uniform(-42, -32)),
                ear_size=rng.uniform(0.85, 1.15),
                hair_style=("bald", "short", "short", "long", "long")[rng.integers(5)],
                palette=np.clip(palette, 0, 255).astype(np.uint8),
            )
        )
    return people


def _on_surface(centre, radii, azimuth, elevation) -> np.ndarray:
    """The point of an ellipsoid seen from its centre in a direction (azimuth: from −y to +x)."""
    d = np.array(
        [
            np.sin(azimuth) * np.cos(elevation),
            -np.cos(azimuth) * np.cos(elevation),
            np.sin(elevation),
        ]
    )
    t = 1.0 / np.sqrt(np.sum((d / np.asarray(radii)) ** 2))
    return np.asarray(centre) + t * d


def _layout(person: HeadIdentity) -> tuple[list[Ellipsoid], dict[str, np.ndarray]]:
    """The parts of a head and its five landmarks, in the head frame (before ``scale``)."""
    skull_c = (0.0, 0.006, 0.022)
    jaw_c = (0.0, -0.018, -0.036)
    parts = [
        Ellipsoid(skull_c, person.skull, SKIN, (12, 8)),
        Ellipsoid(jaw_c, person.jaw, SKIN, (10, 6)),
        Ellipsoid((0.0, 0.012, -0.105), (0.042, 0.042, 0.055), NECK, (8, 4)),
    ]
    marks: dict[str, np.ndarray] = {}
    for side, sign in (("left", 1.0), ("right", -1.0)):
        az = sign * person.eye_spacing
        surface = _on_surface(skull_c, person.skull, az, person.eye_height)
        r = person.eye_size
        eyeball = surface + np.array([0.0, 0.45 * r, 0.0])  # sunk into the socket
        parts.append(Ellipsoid(tuple(eyeball), (r, r, r), EYE_WHITE, (8, 5)))
        iris = eyeball + np.array([0.0, -0.78 * r, 0.0])
        parts.append(Ellipsoid(tuple(iris), (0.45 * r, 0.3 * r, 0.45 * r), IRIS, (6, 3)))
        marks[f"{side}_eye"] = iris + np.array([0.0, -0.3 * r, 0.0])
        brow = _on_surface(
            skull_c, person.skull, sign * (person.eye_spacing + 0.03), person.eye_height + 0.27
        )
        parts.append(
            Ellipsoid(tuple(brow + np.array([0, 0.002, 0])), (0.017, 0.005, 0.0035), BROW, (6, 3))
        )
        ear = _on_surface(skull_c, person.skull, sign * np.pi / 2, -0.12)
        e = person.ear_size
        parts.append(
            Ellipsoid(
                tuple(ear + np.array([0, 0.006, 0])), (0.008 * e, 0.014 * e, 0.024 * e), EAR, (6, 4)
            )
        )
    # nose: an ellipsoid pushed out of the face along −y, its tip the landmark
    base = _on_surface(skull_c, person.skull, 0.0, -0.16)
    nose_c = base + np.array([0.0, -0.55 * person.nose_length, -0.004])
    parts.append(
        Ellipsoid(tuple(nose_c), (person.nose_width, person.nose_length, 0.018), SKIN, (8, 5))
    )
    marks["nose"] = nose_c + np.array([0.0, -person.nose_length, 0.0])
    # mouth: a flat ellipsoid on the jaw; its corners are the landmarks
    mouth_c = _on_surface(jaw_c, person.jaw, 0.0, person.mouth_height + 0.5)
    parts.append(
        Ellipsoid(
            tuple(mouth_c + np.array([0, 0.002, 0])),
            (person.mouth_width, 0.006, 0.0055),
            LIPS,
            (8, 3),
        )
    )
    for side, sign in (("left", 1.0), ("right", -1.0)):  # the lips' ends
        marks[f"{side}_mouth"] = mouth_c + np.array([sign * 0.95 * person.mouth_width, 0.0, 0.0])
    if person.hair_style != "bald":
        cap = tuple(np.array(person.skull) * np.array([1.07, 1.05, 1.03]))
        parts.append(Ellipsoid((0.0, 0.02, 0.036), cap, HAIR, (12, 8)))
    if person.hair_style == "long":
        parts.append(Ellipsoid((0.0, 0.05, -0.03), (0.07, 0.045, 0.09), HAIR, (8, 5)))
    return parts, marks


@dataclass(frozen=True)
class HeadMesh:
    """One identity's merged mesh: vertices, normals, texture coordinates, triangles, palette."""

    vertices: np.ndarray
    normals: np.ndarray
    uvs: np.ndarray
    indices: np.ndarray
    palette: np.ndarray

    @property
    def n_triangles(self) -> int:
        """The mesh's triangle count."""
        return len(self.indices) // 3


def _ellipsoid_mesh(part: Ellipsoid, offset: int):
    nu, nv = part.segments
    u = np.linspace(0, 2 * np.pi, nu, endpoint=False)
    v = np.linspace(0, np.pi, nv + 1)
    uu, vv = np.meshgrid(u, v)
    unit = np.stack([np.sin(vv) * np.cos(uu), np.sin(vv) * np.sin(uu), np.cos(vv)], -1).reshape(
        -1, 3
    )
    radii = np.asarray(part.radii)
    verts = unit * radii + np.asarray(part.centre)
    normals = unit / radii
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    i, j = np.meshgrid(np.arange(nv), np.arange(nu), indexing="ij")
    a = i * nu + j
    b = i * nu + (j + 1) % nu
    c = (i + 1) * nu + j
    d = (i + 1) * nu + (j + 1) % nu
    tris = np.stack([a, c, b, b, c, d], -1).reshape(-1) + offset
    uv = np.tile([(part.colour + 0.5) / PALETTE_SIZE, 0.5], (len(verts), 1))
    return verts, normals, uv, tris


def build_mesh(person: HeadIdentity) -> HeadMesh:
    """Merge an identity's parts into one mesh (head frame, metres, ``scale`` applied)."""
    parts, _ = _layout(person)
    pieces, offset = [], 0
    for part in parts:
        piece = _ellipsoid_mesh(part, offset)
        pieces.append(piece)
        offset += len(piece[0])
    verts, normals, uvs, tris = (np.concatenate(x) for x in zip(*pieces, strict=True))
    return HeadMesh(
        vertices=verts * person.scale,
        normals=normals,
        uvs=uvs,
        indices=tris.astype(np.int32),
        palette=person.palette,
    )


def landmark_points(person: HeadIdentity) -> np.ndarray:
    """The five landmarks (in :data:`LANDMARK_NAMES` order) in the head frame, shape (5, 3)."""
    _, marks = _layout(person)
    return np.stack([marks[name] for name in LANDMARK_NAMES]) * person.scale


def face_points(person: HeadIdentity, n_az: int = 9, n_el: int = 7) -> np.ndarray:
    """Points on the face (forehead to chin, cheek to cheek) whose image extent is the face box."""
    skull_c = np.array((0.0, 0.006, 0.022))
    jaw_c = np.array((0.0, -0.018, -0.036))
    pts = [
        _on_surface(skull_c, person.skull, az, el)
        for az in np.linspace(-1.1, 1.1, n_az)
        for el in np.linspace(-0.1, 0.75, n_el)
    ]
    pts += [
        _on_surface(jaw_c, person.jaw, az, el)
        for az in np.linspace(-1.1, 1.1, n_az)
        for el in np.linspace(-1.0, 0.2, n_el)
    ]
    return np.asarray(pts) * person.scale
