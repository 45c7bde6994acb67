"""Rendering synthetic heads with pybullet's TinyRenderer (DIRECT mode, no screen) — thesis §4.5.

A fixed pinhole camera 0.6 m in front of the head (−y), looking at it, 30° field of view; the head
turns. Each image gets its own light direction (from the camera's side of the head), light colour
and ambient/diffuse balance, as the thesis's OpenGL lighting did, and a background: a plain
random colour with a gradient, or clutter (random rectangles and discs).

Labels are computed from the same camera: the five landmarks are projected with pybullet's own
view and projection matrices, and a landmark is *visible* when it lies inside the image and the
depth buffer at its pixel is not nearer than it (self-occlusion by the nose or the far side of the
head at large yaw). The face box is the image extent of points on the forehead, cheeks and chin
that face the camera.

Images of one identity are rendered one after the other (a body is created for it and removed
afterwards), so the scene never holds more than one head; work is split over processes.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass

import numpy as np
from PIL import Image

from ...validation import check_int
from ..render_pool import render_in_chunks
from .head import HeadIdentity, build_mesh, face_points, landmark_points
from .poses import rotation_matrices

__all__ = ["CAMERA", "HeadRenderer", "ImageParams", "render_parallel", "sample_backgrounds"]


@dataclass(frozen=True)
class Camera:
    distance: float = 0.6
    fov_deg: float = 30.0
    near: float = 0.3
    far: float = 1.0


CAMERA = Camera()
_BACKGROUND_DEPTH = 0.99999


@dataclass
class ImageParams:
    """Per-image draws, made by the caller so that results do not depend on the worker count."""

    identity: np.ndarray  # (n,) int
    pose: np.ndarray  # (n, 3) degrees
    offset: np.ndarray  # (n, 3) metres, head translation (crop jitter)
    light_direction: np.ndarray  # (n, 3)
    light_colour: np.ndarray  # (n, 3) in [0, 1]
    light_coeffs: np.ndarray  # (n, 3) ambient, diffuse, specular
    background: np.ndarray  # (n, 2, 3) gradient colours
    clutter: np.ndarray  # (n, MAX_CLUTTER, 8) shapes, see sample_backgrounds

    def __len__(self) -> int:
        return len(self.identity)

    def take(self, idx: np.ndarray) -> ImageParams:
        """The draws of the images ``idx``."""
        return ImageParams(
            self.identity[idx],
            self.pose[idx],
            self.offset[idx],
            self.light_direction[idx],
            self.light_colour[idx],
            self.light_coeffs[idx],
            self.background[idx],
            self.clutter[idx],
        )


MAX_CLUTTER = 8


def sample_backgrounds(
    n: int, rng: np.random.Generator, clutter: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Background draws for ``n`` images: gradient colours (n, 2, 3) and clutter shapes (n, 8, 8).

    A shape row is (kind, r, g, b, cx, cy, rx, ry) in units of the image side; kind 0 is no shape,
    1 a rectangle, 2 a disc. Without clutter every kind is 0.
    """
    colours = rng.uniform(0, 255, size=(n, 2, 3))
    shapes = np.zeros((n, MAX_CLUTTER, 8))
    if clutter:
        count = rng.integers(3, MAX_CLUTTER + 1, size=n)
        kinds = rng.integers(1, 3, size=(n, MAX_CLUTTER)).astype(float)
        kinds[np.arange(MAX_CLUTTER)[None, :] >= count[:, None]] = 0
        shapes[..., 0] = kinds
        shapes[..., 1:4] = rng.uniform(0, 255, size=(n, MAX_CLUTTER, 3))
        shapes[..., 4:6] = rng.uniform(0, 1, size=(n, MAX_CLUTTER, 2))
        shapes[..., 6:8] = rng.uniform(0.05, 0.35, size=(n, MAX_CLUTTER, 2))
    return colours, shapes


def _background(size: int, colours: np.ndarray, shapes: np.ndarray) -> np.ndarray:
    """Paint a background from its draws (see :func:`sample_backgrounds`)."""
    t = np.linspace(0.0, 1.0, size, dtype=np.float32)[:, None]
    column = (colours[0] * (1 - t) + colours[1] * t).astype(np.uint8)  # (size, 3)
    img = np.repeat(column[:, None, :], size, axis=1)
    for kind, r, g, b, cx, cy, rx, ry in shapes:
        if kind == 0:
            continue
        cx, cy, rx, ry = cx * size, cy * size, max(rx * size, 1.0), max(ry * size, 1.0)
        x0, x1 = int(max(cx - rx, 0)), int(min(cx + rx, size))
        y0, y1 = int(max(cy - ry, 0)), int(min(cy + ry, size))
        if x1 <= x0 or y1 <= y0:
            continue
        colour = np.array([r, g, b], dtype=np.uint8)
        if kind == 1:
            img[y0:y1, x0:x1] = colour
        else:
            yy, xx = np.ogrid[y0:y1, x0:x1]
            disc = ((xx + 0.5 - cx) / rx) ** 2 + ((yy + 0.5 - cy) / ry) ** 2 < 1
            img[y0:y1, x0:x1][disc] = colour
    return img


def _import_pybullet():
    """pybullet, silenced (:mod:`hri_workbench._pybullet`), loaded by the rendering workers only.

    Imported here, not at the top, so that importing :mod:`hri_workbench.data.faces` does not
    load pybullet.
    """
    from ..._pybullet import pybullet  # local: hw.data.faces stays quick to import

    return pybullet


class HeadRenderer:
    """A pybullet DIRECT client that renders the heads of a list of identities.

    Parameters
    ----------
    identities : list of HeadIdentity
    image_size : int
        Square images, 32–224 pixels.
    """

    def __init__(self, identities: list[HeadIdentity], image_size: int = 64):
        p = _import_pybullet()

        check_int(image_size, "image_size", low=16, high=512)
        self._p = p
        self.identities = identities
        self.size = image_size
        self.client = p.connect(p.DIRECT)
        self._tmp = tempfile.TemporaryDirectory(prefix="hri-heads-")
        cam = CAMERA
        self.view = p.computeViewMatrix(
            [0, -cam.distance, 0], [0, 0, 0], [0, 0, 1], physicsClientId=self.client
        )
        self.proj = p.computeProjectionMatrixFOV(
            cam.fov_deg, 1.0, cam.near, cam.far, physicsClientId=self.client
        )
        # pybullet gives column-major 4×4 matrices
        self._vp = np.array(self.proj).reshape(4, 4).T @ np.array(self.view).reshape(4, 4).T
        self._shapes: dict[int, tuple[int, int]] = {}
        self._landmarks = {h.index: landmark_points(h) for h in identities}
        self._face = {h.index: face_points(h) for h in identities}

    def close(self) -> None:
        """Disconnect from pybullet and remove the palette textures (idempotent)."""
        if self.client is not None:
            self._p.disconnect(physicsClientId=self.client)
            self.client = None
            self._tmp.cleanup()

    def __del__(self):  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass

    def _shape(self, person: HeadIdentity) -> tuple[int, int]:
        """Visual shape and texture of an identity, made once per renderer."""
        if person.index not in self._shapes:
            p, c = self._p, self.client
            mesh = build_mesh(person)
            path = os.path.join(self._tmp.name, f"palette-{person.index}.png")
            Image.fromarray(mesh.palette[None]).save(path)
            texture = p.loadTexture(path, physicsClientId=c)
            shape = p.createVisualShape(
                p.GEOM_MESH,
                vertices=mesh.vertices.tolist(),
                indices=mesh.indices.tolist(),
                uvs=mesh.uvs.tolist(),
                normals=mesh.normals.tolist(),
                physicsClientId=c,
            )
            self._shapes[person.index] = (shape, texture)
        return self._shapes[person.index]

    def project(self, points_world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixel coordinates (..., 2) and depth-buffer values (...) of world points (..., 3)."""
        homo = np.concatenate([points_world, np.ones((*points_world.shape[:-1], 1))], -1)
        clip = homo @ self._vp.T
        ndc = clip[..., :3] / clip[..., 3:4]
        pixels = np.stack(
            [(ndc[..., 0] + 1) * 0.5 * self.size, (1 - ndc[..., 1]) * 0.5 * self.size], -1
        )
        return pixels, (ndc[..., 2] + 1) * 0.5

    def _linear_depth(self, buffer_value: np.ndarray) -> np.ndarray:
        n, f = CAMERA.near, CAMERA.far
        return f * n / (f - (f - n) * buffer_value)

    def render(self, params: ImageParams) -> dict[str, np.ndarray]:
        """Render the images described by ``params``; returns images, landmarks, visible, bbox."""
        p, c, size = self._p, self.client, self.size
        n = len(params)
        rot = rotation_matrices(params.pose)
        by_index = {h.index: h for h in self.identities}
        lm_head = np.stack([self._landmarks[i] for i in params.identity])
        face_head = np.stack([self._face[i] for i in params.identity])
        lm_world = np.einsum("nij,nkj->nki", rot, lm_head) + params.offset[:, None]
        face_world = np.einsum("nij,nkj->nki", rot, face_head) + params.offset[:, None]
        lm_px, lm_depth = self.project(lm_world)
        face_px, _ = self.project(face_world)
        # face points whose surface faces the camera bound the face box
        to_camera = np.array([0.0, -CAMERA.distance, 0.0]) - face_world
        centre = params.offset[:, None]
        facing = np.einsum("nkj,nkj->nk", face_world - centre, to_camera) > 0
        masked = np.where(facing[..., None], face_px, np.nan)
        bbox = np.concatenate([np.nanmin(masked, axis=1), np.nanmax(masked, axis=1)], 1)

        images = np.empty((n, size, size, 3), dtype=np.uint8)
        visible = np.zeros((n, lm_px.shape[1]), dtype=bool)
        quats = _quaternions(rot)
        order = np.argsort(params.identity, kind="stable")
        body, current = None, None
        for i in order:
            ident = int(params.identity[i])
            if ident != current:
                if body is not None:
                    p.removeBody(body, physicsClientId=c)
                shape, texture = self._shape(by_index[ident])
                body = p.createMultiBody(baseMass=0, baseVisualShapeIndex=shape, physicsClientId=c)
                p.changeVisualShape(
                    body, -1, textureUniqueId=texture, rgbaColor=[1, 1, 1, 1], physicsClientId=c
                )
                current = ident
            p.resetBasePositionAndOrientation(
                body, params.offset[i].tolist(), quats[i].tolist(), physicsClientId=c
            )
            amb, dif, spec = params.light_coeffs[i]
            _, _, rgba, depth, _ = p.getCameraImage(
                size,
                size,
                self.view,
                self.proj,
                lightDirection=params.light_direction[i].tolist(),
                lightColor=params.light_colour[i].tolist(),
                lightDistance=2.0,
                shadow=0,
                lightAmbientCoeff=float(amb),
                lightDiffuseCoeff=float(dif),
                lightSpecularCoeff=float(spec),
                renderer=p.ER_TINY_RENDERER,
                flags=p.ER_NO_SEGMENTATION_MASK,
                physicsClientId=c,
            )
            rgb = np.asarray(rgba, dtype=np.uint8).reshape(size, size, 4)[..., :3]
            depth = np.asarray(depth, dtype=np.float32).reshape(size, size)
            bg = depth >= _BACKGROUND_DEPTH
            images[i] = rgb
            images[i][bg] = _background(size, params.background[i], params.clutter[i])[bg]
            # visibility: inside the image and not behind the rendered surface at its pixel
            px = lm_px[i]
            inside = np.all((px >= 0) & (px < size), axis=1)
            col = np.clip(px[:, 0].astype(int), 0, size - 1)
            row = np.clip(px[:, 1].astype(int), 0, size - 1)
            surface = self._linear_depth(depth[row, col])
            mark = self._linear_depth(lm_depth[i])
            visible[i] = inside & (mark <= surface + 0.006)
        if body is not None:
            p.removeBody(body, physicsClientId=c)
        # the box holds the visible landmarks too (a nose seen in profile sticks out of the face)
        seen = np.where(visible[..., None], lm_px, np.nan)
        bbox[:, :2] = np.fmin(bbox[:, :2], np.nanmin(seen, axis=1))
        bbox[:, 2:] = np.fmax(bbox[:, 2:], np.nanmax(seen, axis=1))
        return {
            "images": images,
            "landmarks": lm_px.astype(np.float32),
            "visible": visible,
            "bbox": bbox.astype(np.float32),
        }


def _quaternions(rot: np.ndarray) -> np.ndarray:
    """(x, y, z, w) quaternions of rotation matrices (n, 3, 3), as pybullet wants them."""
    # scipy.spatial takes ~0.4 s to import: loaded by the rendering workers only
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(rot).as_quat()


def render_parallel(
    identities: list[HeadIdentity],
    params: ImageParams,
    image_size: int,
    n_workers: int = 1,
    chunk: int = 256,
    progress=None,
) -> dict[str, np.ndarray]:
    """Render every image of ``params`` over ``n_workers`` processes; same result for any count.

    ``progress`` is an optional callable given the number of images finished after each chunk.
    """
    n = len(params)
    out = {
        "images": np.empty((n, image_size, image_size, 3), dtype=np.uint8),
        "landmarks": np.empty((n, 5, 2), dtype=np.float32),
        "visible": np.empty((n, 5), dtype=bool),
        "bbox": np.empty((n, 4), dtype=np.float32),
    }
    return render_in_chunks(
        HeadRenderer,
        (identities, image_size),
        params,
        params.identity,
        out,
        n_workers,
        chunk,
        progress,
    )
