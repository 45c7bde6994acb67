"""A synthetic analogue of AVDIAR (§3.6.1), written in AVDIAR's layout (:mod:`.avdiar`).

AVDIAR itself (ref. [56]) needs a licence and a download; this generator stages sequences with
the properties §3.6.1 lists: 2–6 people (about 4 on average, §3.6.5), mostly seated or standing
and talking, moving little, in a few rooms (the thesis: two), filmed by one static wide camera,
faces mostly near the image centre. Each person is the articulated humanoid of
:mod:`.humanoid`, posed with chapter 2's numpy kinematics
(:func:`hri_workbench.activity.video.kinematics.body_frames`, no pybullet needed) and projected
through a pinhole camera onto 1024 × 640 frames (§3.6.3); per frame it writes:

* the 18 landmarks and whether a pose estimator detects them: inside the image, the head's
  landmarks (nose, eyes, ears) facing the camera (the head sphere hides the far side), and
  not missed (probability ``miss`` per landmark and frame); people do not occlude each other
  (a simplification: a seated row seldom does);
* face boxes around the projected head of every person whose nose or an eye is detected;
* who speaks: a conversation's turns (exponential turns of mean ``turn_seconds``, short
  pauses, a second speaker overlapping in the ``S1`` sequences);
* the speech directions a 4-microphone array gives: each speaker's head with 𝒩(0, 3°) in
  azimuth and a coarse elevation (𝒩(0, 8°)), missed with probability 0.1, plus a false source
  anywhere with probability 0.05 per frame (A.1's rates, :class:`~hri_workbench.gaze.config.
  PerceptionConfig`).

Sequence names follow AVDIAR's ``SeqNN-kP-SxMy`` (k persons; S1: overlapping speech; M1: some
people walk). Everything is drawn from one seed; the root is cached under
``HRI_CACHE_DIR/avdiar_synth/<key>/`` keyed by every parameter and the generator's version.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..io import write_atomic
from ..paths import cache_root
from . import avdiar
from .cache import cache_key

__all__ = ["ROOMS", "make_synthetic", "stage_sequence"]

VERSION = 1
#: Rooms: camera height (m), horizontal field of view (deg), the group's distance (m) and
#: lateral spread (m). The camera looks horizontally.
ROOMS = (
    {"camera_height": 1.25, "hfov": 100.0, "distance": (2.2, 3.6), "spread": 1.6},
    {"camera_height": 1.40, "hfov": 95.0, "distance": (2.6, 4.2), "spread": 2.0},
    {"camera_height": 1.30, "hfov": 105.0, "distance": (2.0, 3.2), "spread": 1.4},
)
_HEAD = 0.940  # the head centre, fraction of the height (humanoid's _HEAD_CENTRE)
_HEAD_RADIUS = 0.060


def _project(points, room, size):
    """Pinhole projection (x right, y forward, z up) → pixels (x right, y down), and depth."""
    w, h = size
    f = (w / 2) / np.tan(np.radians(room["hfov"]) / 2)
    depth = points[..., 1]
    u = w / 2 + f * points[..., 0] / depth
    v = h / 2 - f * (points[..., 2] - room["camera_height"]) / depth
    return np.stack([u, v], -1), depth, f


def stage_sequence(rng, n_persons, n_frames, room, size=avdiar.SIZE, fps=25.0, moving=False,
                   overlap=False, miss=0.05, turn_seconds=3.0):  # fmt: skip
    """Stage one sequence; returns the arrays :func:`.avdiar.write_sequence` writes.

    Parameters
    ----------
    rng : numpy.random.Generator
    n_persons, n_frames : int
    room : dict
        One of :data:`ROOMS`.
    moving : bool
        One person walks slowly across (AVDIAR's ``M1``).
    overlap : bool
        A second speaker sometimes overlaps (``S1``).
    """
    from ..activity.video.kinematics import (
        _LM_FRAMES,
        _LM_OFFSETS,
        FRAME,
        body_frames,
        points_in_frames,
    )

    T, P = int(n_frames), int(n_persons)
    t = np.arange(T) / fps
    # the group: an arc facing the camera
    lateral = np.sort(rng.uniform(-room["spread"], room["spread"], P))
    depth0 = rng.uniform(*room["distance"], P)
    seated = rng.random(P) < 0.6
    height = rng.uniform(1.55, 1.88, P)
    build = rng.uniform(0.85, 1.15, P)
    # little motion: slow sways of a few centimetres, one walker in the M1 sequences
    x = lateral[None] + 0.05 * np.sin(2 * np.pi * t[:, None] / rng.uniform(4, 9, P) + rng.uniform(0, 6, P))  # fmt: skip # noqa: E501
    y = depth0[None] + 0.04 * np.sin(2 * np.pi * t[:, None] / rng.uniform(5, 11, P))
    walk_phase = np.zeros((T, P))
    stride = np.zeros((T, P))
    if moving:
        k = int(rng.integers(P))
        seated[k] = False
        speed = rng.choice([-1, 1]) * rng.uniform(0.2, 0.4)
        x[:, k] = np.clip(lateral[k] + speed * t, -room["spread"] * 1.4, room["spread"] * 1.4)
        walking = np.abs(np.gradient(x[:, k])) > 1e-6
        stride[:, k] = walking * 0.8
        walk_phase[:, k] = np.cumsum(walking) * 2 * np.pi * 1.6 / fps
    centre = np.array([0.0, depth0.mean() + 0.5])  # people face the group's centre and camera
    face_dir = np.arctan2(-depth0, -lateral)  # towards the camera
    to_centre = np.arctan2(centre[1] - depth0, centre[0] - lateral)
    heading = 0.7 * face_dir + 0.3 * to_centre + rng.normal(0, 0.25, P)
    heading = np.broadcast_to(heading, (T, P)).copy()

    speaking = _conversation(rng, T, P, fps, overlap, turn_seconds)
    # heads turn towards the current speaker; arms gesture when speaking
    spk = np.where(speaking.any(1), speaking.argmax(1), -1)  # (T,)
    tx = np.where(spk >= 0, np.take_along_axis(x, np.maximum(spk, 0)[:, None], 1)[:, 0], 0.0)
    ty = np.where(spk >= 0, np.take_along_axis(y, np.maximum(spk, 0)[:, None], 1)[:, 0], 0.0)
    me = np.arange(P)[None] == spk[:, None]  # a speaker looks at the camera, the others at them
    look = np.where(me, np.arctan2(-y, -x), np.arctan2(ty[:, None] - y, tx[:, None] - x))
    head_yaw = np.clip((look - heading + np.pi) % (2 * np.pi) - np.pi, -1.2, 1.2)
    head_yaw = _smooth(head_yaw, int(0.6 * fps))
    arms = np.zeros((T, P, 6))
    gesture = _smooth(speaking.astype(float), int(0.5 * fps))
    phase = rng.uniform(0, 6, P)
    arms[..., 0:2] = (0.25 + 0.6 * gesture * (0.5 + 0.5 * np.sin(3 * t[:, None] + phase)))[
        ..., None
    ]
    arms[..., 2:4] = np.where(seated, 1.2, 0.3)[None, :, None] + 0.8 * gesture[..., None]
    arms[..., 4:6] = 0.08

    pos, rot = body_frames(height[None], build[None], x, y, heading, walk_phase, stride, arms,
                           head_yaw)  # fmt: skip
    world = points_in_frames(pos, rot, _LM_FRAMES, _LM_OFFSETS * height[None, :, None, None])
    head = pos[..., FRAME["head"], :]
    world, head = _seat(world, head, seated, heading, height)
    px, dep, f = _project(world, room, size)
    w, h = size
    inside = (px[..., 0] >= 0) & (px[..., 0] < w) & (px[..., 1] >= 0) & (px[..., 1] < h)
    inside &= dep > 0.2
    facing = _facing(world, head, room)
    detected = inside & facing & (rng.random(inside.shape) >= miss)
    landmarks = np.where(detected[..., None], px, np.nan).astype(np.float32)

    hp, hd, _ = _project(head, room, size)
    side = 2.6 * _HEAD_RADIUS * height[None] * f / hd
    has_face = detected[..., [0, 14, 15]].any(-1)
    faces = np.stack([hp[..., 0] - side / 2, hp[..., 1] - 0.6 * side, side, 1.2 * side], -1)
    faces = np.where(has_face[..., None], faces, np.nan).astype(np.float32)

    sources = _microphones(rng, hp, speaking, f, size)
    return {
        "landmarks": landmarks,
        "detected": detected,
        "faces": faces,
        "speaking": speaking,
        "sources": sources,
        "seated": seated,
        "world": world,
    }


def _seat(world, head, seated, heading, height):
    """Seated people: the body drops by a thigh, thighs point forward, shins down."""
    if not seated.any():
        return world, head
    world, head = world.copy(), head.copy()
    thigh = 0.245 * height
    drop = np.where(seated, thigh, 0.0)[None, :, None]
    world[..., 2] -= drop
    head = head.copy()
    head[..., 2] -= drop[..., 0]
    fwd = np.stack([np.cos(heading), np.sin(heading)], -1)  # (T, P, 2)
    for hip, knee, ankle in ((8, 9, 10), (11, 12, 13)):
        s = seated
        k = world[:, s, hip].copy()
        k[..., :2] += fwd[:, s] * thigh[s][None, :, None]
        world[:, s, knee] = k
        a = k.copy()
        a[..., 2] = 0.04 * height[s]
        world[:, s, ankle] = a
    return world, head


def _facing(world, head, room) -> np.ndarray:
    """Whether each landmark faces the camera: the head's have their outward normal towards it."""
    facing = np.ones(world.shape[:-1], dtype=bool)
    head_j = [0, 14, 15, 16, 17]
    normal = world[:, :, head_j] - head[:, :, None]
    to_cam = np.array([0.0, 0.0, room["camera_height"]]) - world[:, :, head_j]
    facing[:, :, head_j] = (normal * to_cam).sum(-1) > 0.0
    return facing


def _conversation(rng, T, P, fps, overlap, turn_seconds) -> np.ndarray:
    """Who speaks (T, P): a conversation's turns, short pauses, overlaps in ``S1`` sequences."""
    speaking = np.zeros((T, P), dtype=bool)
    frame = 0
    while frame < T:
        turn = max(int(rng.exponential(turn_seconds) * fps), int(0.5 * fps))
        if rng.random() < 0.8:
            who = int(rng.integers(P))
            speaking[frame : frame + turn, who] = True
            if overlap and P > 1 and rng.random() < 0.3:
                other = int(rng.choice([q for q in range(P) if q != who]))
                a = frame + int(rng.integers(0, max(turn // 2, 1)))
                speaking[a : a + turn // 3, other] = True
        frame += turn
    return speaking


def _microphones(rng, head_px, speaking, f, size) -> np.ndarray:
    """Speech directions (T, P + 1, 2) of a 4-microphone array: azimuth precise, elevation coarse.

    Each speaker's head with 𝒩(0, 3°) in azimuth and 𝒩(0, 8°) in elevation, missed with
    probability 0.1; a false source with probability 0.05 per frame.
    """
    T, P = speaking.shape
    w, h = size
    hp = head_px
    az_noise = np.tan(np.radians(rng.normal(0, 3.0, (T, P)))) * f
    el_noise = np.tan(np.radians(rng.normal(0, 8.0, (T, P)))) * f
    heard = speaking & (rng.random((T, P)) >= 0.1)
    src = hp + np.stack([az_noise, el_noise], -1)
    false = rng.random(T) < 0.05
    fake = np.stack([rng.uniform(0, w, T), rng.uniform(0.25 * h, 0.75 * h, T)], -1)
    people = np.where(heard[..., None], src, np.nan)
    sources = np.concatenate([people, np.where(false[:, None, None], fake[:, None], np.nan)], 1)
    sources[..., 0] = np.clip(sources[..., 0], 0, w - 1)
    sources[..., 1] = np.clip(sources[..., 1], 0, h - 1)
    return sources.astype(np.float32)


def _smooth(a, width):
    if width <= 1:
        return a
    k = np.ones(width) / width
    pad = np.concatenate([np.repeat(a[:1], width - 1, 0), a], 0)
    out = np.apply_along_axis(lambda c: np.convolve(c, k, mode="valid"), 0, pad)
    return out


def make_synthetic(
    root=None,
    *,
    n_train: int = 16,
    n_test: int = 10,
    seconds: float = 20.2,
    persons: tuple[int, int] = (2, 6),
    fps: float = 25.0,
    seed: int = 0,
) -> Path:
    """Generate the synthetic AVDIAR analogue in AVDIAR's layout; returns its root.

    Parameters
    ----------
    root : path, optional
        Where to write; by default ``HRI_CACHE_DIR/avdiar_synth/<key>/``, reused when it is
        complete (a ``done.json`` marks it).
    n_train, n_test : int
        Sequences of each split (the thesis: 16 and 10, §3.6.3).
    seconds : float
        Length of each sequence (20.2 s: 101 decisions every 5 frames).
    persons : (int, int)
        Persons per sequence, uniform in this range (§3.6.1: 2–6 in our analogue).
    fps : float
    seed : int
    """
    params = {
        "version": VERSION,
        "n_train": int(n_train),
        "n_test": int(n_test),
        "seconds": float(seconds),
        "persons": [int(v) for v in persons],
        "fps": float(fps),
        "seed": int(seed),
        "size": list(avdiar.SIZE),
    }
    if root is None:
        root = cache_root() / "avdiar_synth" / cache_key(params)
    root = Path(root)
    done = root / "done.json"
    if done.exists() and json.loads(done.read_text()) == params:
        return root
    rng = np.random.default_rng(seed)
    n_frames = round(seconds * fps)
    names = {"train": [], "test": []}
    for i in range(n_train + n_test):
        n = int(rng.integers(persons[0], persons[1] + 1))
        overlap, moving = bool(rng.random() < 0.5), bool(rng.random() < 0.3)
        name = f"Seq{i + 1:02d}-{n}P-S{int(overlap)}M{int(moving)}"
        room = ROOMS[i % len(ROOMS)]
        arrays = stage_sequence(rng, n, n_frames, room, fps=fps, moving=moving, overlap=overlap)
        avdiar.write_sequence(root / name, fps=fps, **{
            k: arrays[k] for k in ("landmarks", "detected", "faces", "speaking", "sources")
        })  # fmt: skip
        names["train" if i < n_train else "test"].append(name)
    info = {"width": avdiar.SIZE[0], "height": avdiar.SIZE[1], "fps": fps}
    write_atomic(root / "info.json", lambda p: Path(p).write_text(json.dumps(info)))
    write_atomic(root / "splits.json", lambda p: Path(p).write_text(json.dumps(names, indent=1)))
    write_atomic(done, lambda p: Path(p).write_text(json.dumps(params)))
    return root
