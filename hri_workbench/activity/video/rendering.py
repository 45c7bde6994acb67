"""Drawing the frames of a sequence with pybullet's TinyRenderer.

:func:`render` draws the frames with pybullet's TinyRenderer (``p.ER_TINY_RENDERER``, in a DIRECT
client): a paved ground with a road and kerbs behind the region and a building facade 15.5 m
away (procedural textures drawn from the sequence's seed), no shadows, and one
:class:`~hri_workbench.data.humanoid.Humanoid` per person posed frame by frame. The scenery is
drawn once per sequence and the people over it (exactly the whole scene's image: tested), which
makes a 320 × 240 frame cost about 6–10 ms instead of 35 ms. The projection matrix moves the
principal point by half a pixel, as :meth:`hri_workbench.gaze.nao.robot.NaoRobot.projection_matrix`
does, because the tiny renderer samples pixels at a corner, so that the images agree with the
projected boxes and tracks.
"""

from __future__ import annotations

import dataclasses
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image

from ..._pybullet import pybullet as p
from ...data.humanoid import Humanoid
from ...progress import progress_bar
from .annotation import reproject
from .camera import FAR, NEAR, camera_centre
from .sequence import ActivitySequence, select_frames

__all__ = ["build_scene", "gl_matrices", "render", "snapshot"]

_ROAD = (10.8, 13.8)  # y range of the road behind the region
_FACADE = 15.5  # y of the building facade
_AWAY = (0.0, -200.0)  # where absent people wait (behind the camera, out of the frustum)
_LIGHT = dict(lightDirection=[0.4, -0.6, 1.0], lightAmbientCoeff=0.6, lightDiffuseCoeff=0.45,
              lightSpecularCoeff=0.05)  # fmt: skip


def _ground_texture(rng: np.random.Generator) -> np.ndarray:
    """The ground's texture, RGB (1024, 1024, 3) in [0, 1], of x ∈ [−20, 20], y ∈ [−12, 28].

    Paving slabs, and a road with kerbs and a lane marking behind the region; row 0 is y = 28
    (v = 1).
    """
    n = 1024
    m_per_px = np.float32(40.0 / n)
    ys = (28.0 - (np.arange(n, dtype=np.float32) + 0.5) * m_per_px)[:, None]
    xs = (-20.0 + (np.arange(n, dtype=np.float32) + 0.5) * m_per_px)[None, :]
    slab = np.float32(rng.uniform(0.5, 0.7))
    tone = rng.uniform(-0.06, 0.06, (256, 256)).astype(np.float32)
    ix, iy = np.floor(xs / slab).astype(int) % 256, np.floor(ys / slab).astype(int) % 256
    grey = tone[iy, ix]
    grout = (np.abs(xs / slab - np.round(xs / slab)) < 0.04) | (
        np.abs(ys / slab - np.round(ys / slab)) < 0.04
    )
    grey = np.where(grout, grey - 0.12, grey)
    road = ((ys > _ROAD[0]) & (ys < _ROAD[1])) & np.ones_like(xs, dtype=bool)
    kerb = ((ys > _ROAD[0] - 0.2) & (ys <= _ROAD[0])) | ((ys >= _ROAD[1]) & (ys < _ROAD[1] + 0.2))
    kerb = kerb & np.ones_like(xs, dtype=bool)
    stripe = road & (np.abs(ys - sum(_ROAD) / 2) < 0.06) & (np.mod(xs, 3.0) < 1.5)
    noise = rng.standard_normal((n, n)).astype(np.float32)
    paving = rng.uniform(0.55, 0.72) * np.array(
        [1.0, rng.uniform(0.95, 1.0), rng.uniform(0.88, 1.0)], dtype=np.float32
    )
    img = paving + (grey + 0.025 * noise)[..., None]
    asphalt = np.float32(rng.uniform(0.22, 0.32))
    img[road] = (asphalt + 0.03 * noise[road])[:, None]
    img[kerb] = 0.8
    img[stripe] = 0.9
    return img


def _facade_texture(rng: np.random.Generator) -> np.ndarray:
    """RGB (256, 256, 3) in [0, 1] of one 4 × 4 m module of the facade (a framed window)."""
    k = 256
    wall = rng.uniform(0.45, 0.8) * np.array([1.0, rng.uniform(0.8, 1.0), rng.uniform(0.65, 0.95)])
    f = np.ones((k, k, 3)) * wall
    u = (np.arange(k) + 0.5) / k
    U, V = np.meshgrid(u, u)
    win = (np.abs(U - 0.5) < 0.22) & (np.abs(V - 0.45) < 0.25)
    f[(np.abs(U - 0.5) < 0.24) & (np.abs(V - 0.45) < 0.27)] = 0.9  # frames
    f[win] = np.array([0.18, 0.22, 0.3]) + rng.uniform(0, 0.1)
    f[V > 0.96] *= 0.7
    return f


def _save_png(image: np.ndarray, path: Path) -> Path:
    Image.fromarray((np.clip(image, 0, 1) * 255).astype(np.uint8)).save(path, compress_level=1)
    return path


def _quad(cid, corners, uvs, normal, texture):
    vs = p.createVisualShape(
        p.GEOM_MESH, vertices=[list(map(float, c)) for c in corners], indices=[0, 1, 2, 0, 2, 3],
        uvs=uvs, normals=[list(map(float, normal))] * 4, physicsClientId=cid,
    )  # fmt: skip
    body = p.createMultiBody(0, -1, vs, physicsClientId=cid)
    p.changeVisualShape(body, -1, textureUniqueId=texture, rgbaColor=[1, 1, 1, 1],
                        physicsClientId=cid)  # fmt: skip
    return body


def build_scene(cid: int, rng: np.random.Generator, folder: Path) -> list[int]:
    """The ground and the facade in pybullet client ``cid`` (textures written to ``folder``).

    Returns their body ids.
    """
    ground = _save_png(_ground_texture(rng), folder / "ground.png")
    facade = _save_png(_facade_texture(rng), folder / "facade.png")
    tg = p.loadTexture(str(ground), physicsClientId=cid)
    tf = p.loadTexture(str(facade), physicsClientId=cid)
    y = _FACADE
    return [
        _quad(cid, [(-20, -12, 0), (20, -12, 0), (20, 28, 0), (-20, 28, 0)],
              [[0, 0], [1, 0], [1, 1], [0, 1]], (0, 0, 1), tg),
        _quad(cid, [(-30, y, 0), (30, y, 0), (30, y, 12), (-30, y, 12)],
              [[0, 1], [15, 1], [15, -2], [0, -2]], (0, -1, 0), tf),
    ]  # fmt: skip


def gl_matrices(camera) -> tuple[list[float], list[float]]:
    """OpenGL view and projection matrices (column-major) of the camera.

    The principal point is shifted half a pixel for the tiny renderer (module docstring).
    """
    K = np.asarray(camera["K"], dtype=float)
    R = np.asarray(camera["R"], dtype=float)
    W, H = (int(v) for v in camera["size"])
    C = camera_centre(camera)
    gl = np.column_stack([R[0], -R[1], -R[2]])  # right, up, backwards
    view = np.eye(4)
    view[:3, :3] = gl.T
    view[:3, 3] = -gl.T @ C
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2] - 0.5, K[1, 2] + 0.5
    n, f = NEAR, FAR
    proj = np.array(
        [
            [2 * fx / W, 0.0, 1 - 2 * cx / W, 0.0],
            [0.0, 2 * fy / H, 2 * cy / H - 1, 0.0],
            [0.0, 0.0, -(f + n) / (f - n), -2 * f * n / (f - n)],
            [0.0, 0.0, -1.0, 0.0],
        ]
    )
    return view.flatten(order="F").tolist(), proj.flatten(order="F").tolist()


def snapshot(cid, W, H, view, proj) -> tuple[np.ndarray, np.ndarray]:
    """The RGB image (H, W, 3) and depth buffer (H, W) of client ``cid``'s scene."""
    img = p.getCameraImage(
        W, H, viewMatrix=view, projectionMatrix=proj, renderer=p.ER_TINY_RENDERER,
        flags=p.ER_NO_SEGMENTATION_MASK, shadow=0, physicsClientId=cid, **_LIGHT,
    )  # fmt: skip
    rgb = np.asarray(img[2], dtype=np.uint8).reshape(H, W, 4)[..., :3]
    depth = np.asarray(img[3], dtype=np.float32).reshape(H, W)
    return rgb, depth


def _scenery(cid, seq: ActivitySequence, view, proj) -> tuple[np.ndarray, float]:
    """The image of the scenery alone, and the depth buffer's value where nothing is drawn.

    The scenery is removed from the client afterwards.
    """
    W, H = (int(v) for v in seq.camera["size"])
    with tempfile.TemporaryDirectory(prefix="hri-activity-") as tmp:
        scenery = build_scene(cid, np.random.default_rng([int(seq.seed), 5]), Path(tmp))
        background, _ = snapshot(cid, W, H, view, proj)
        for body in scenery:
            p.removeBody(body, physicsClientId=cid)
    _, empty = snapshot(cid, W, H, view, proj)
    return background, float(empty.min())


def _humanoids(cid, seq: ActivitySequence) -> list[Humanoid]:
    """One humanoid per person, waiting out of view."""
    humans = []
    for j in range(seq.n_people):
        h, b = seq.body[j]
        hu = Humanoid(cid, height=float(h), build=float(b), colour=tuple(seq.colour[j]),
                      seed=int(seq.person_seed[j]))  # fmt: skip
        hu.set_pose(*_AWAY, 0.0)
        humans.append(hu)
    return humans


def _pose_people(humans, seq: ActivitySequence, t: int, away: np.ndarray) -> None:
    """Pose everyone present in frame ``t``; send the others away (``away`` in place)."""
    for j, hu in enumerate(humans):
        if seq.present[t, j]:
            x, y = seq.position[t, j]
            hu.set_pose(x, y, seq.heading[t, j], walk_phase=seq.walk_phase[t, j],
                        arms=seq.arms[t, j], head_yaw=seq.head_yaw[t, j],
                        stride=seq.stride[t, j])  # fmt: skip
            away[j] = False
        elif not away[j]:
            hu.set_pose(*_AWAY, 0.0)
            away[j] = True


def _draw_people(cid, seq: ActivitySequence, out, view, proj, cleared, progress) -> None:
    """Lay the people of every frame over the scenery images ``out`` (T, H, W, 3), in place."""
    W, H = (int(v) for v in seq.camera["size"])
    humans = _humanoids(cid, seq)
    away = np.ones(seq.n_people, dtype=bool)
    frames = progress_bar(
        range(seq.n_frames), desc=f"rendering {seq.name}", unit="frame", disable=not progress
    )
    for t in frames:
        _pose_people(humans, seq, t, away)
        if away.all():
            continue
        rgb, depth = snapshot(cid, W, H, view, proj)
        body = depth < cleared
        out[t][body] = rgb[body]


def render(
    seq: ActivitySequence,
    size=None,
    frames=None,
    people: bool = True,
    progress: bool = False,
) -> ActivitySequence:
    """Draw the frames of a sequence with pybullet's TinyRenderer (module docstring).

    The camera and the scenery are static, so the scenery is drawn once and each frame draws
    the people alone (the tiny renderer's cost grows with the pixels covered: a full-frame
    ground costs 30 ms at 320 × 240, the people a few) and lays them over it where its depth
    buffer holds something. Nothing of the scenery can hide a person (the ground is under them,
    the facade behind) and there are no shadows, so this is the image of the whole scene.

    Parameters
    ----------
    seq : ActivitySequence
    size : (int, int), optional
        Image size (W, H); a size other than the sequence's re-projects its annotations
        (:func:`~.annotation.reproject`). Default: the sequence's.
    frames : sequence of int, optional
        Render only these frames (the returned sequence keeps only them, annotations included).
    people : bool
        False draws the empty scene (for background comparisons).
    progress : bool
        A ``tqdm`` progress bar.

    Returns
    -------
    ActivitySequence
        A copy with ``frames`` (T, H, W, 3) uint8.
    """
    if size is not None and tuple(int(v) for v in size) != tuple(seq.camera["size"]):
        seq = reproject(seq, size)
    if frames is not None:
        seq = select_frames(seq, frames)
    W, H = (int(v) for v in seq.camera["size"])
    view, proj = gl_matrices(seq.camera)
    cid = p.connect(p.DIRECT)
    try:
        background, cleared = _scenery(cid, seq, view, proj)
        out = np.broadcast_to(background, (seq.n_frames, H, W, 3)).copy()
        if people:
            _draw_people(cid, seq, out, view, proj, cleared, progress)
    finally:
        p.disconnect(cid)
    return dataclasses.replace(seq, frames=out)
