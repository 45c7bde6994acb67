"""Rendering posed humanoids with pybullet's TinyRenderer, and their 14 joints' labels (§6.2.2).

One pybullet DIRECT client per rendering process holds one
:class:`~hri_workbench.data.humanoid.Humanoid` at a time (the images of an identity are
rendered one after the other). For each image the humanoid is posed with
:meth:`~hri_workbench.data.humanoid.Humanoid.set_pose`: heading, arms, head yaw, hip and knee
angles (its ``legs`` option; the pelvis lowered so that the lower ankle keeps its standing
height) and the whole body's tilt (its ``tilt`` option), as drawn by :mod:`.poses`.

Camera: on the line the person is seen along, ``distance`` metres from the skeleton's centre,
at ``height`` metres above the floor, looking at that centre. Its projection is an off-axis
pinhole (the OpenGL frustum) fitted so that the skeleton's image extent — the 14 joints — fills
the drawn share of the square frame, shifted by the drawn offsets (fractions of the side, x
right, y down); near and far planes 1.5 m either side of the skeleton. The same 4×4 matrices
render the image and project the labels, so pixels and joints agree.

Labels: the 13 joint centres are the humanoid's landmarks (:data:`.skeleton.HUMANOID_LANDMARKS`);
the head top is the top of the head sphere along the head's own up axis. A joint is *visible*
when it projects inside the image and the humanoid's ray test
(:meth:`~hri_workbench.data.humanoid.Humanoid.visibility`) sees it from the camera — the head
top counts as seen when the first hit on the way to it lies on the head (within its diameter),
the neck when the throat above it is (0.07 H up the neck capsule, above the shoulder bar:
the neck joint itself lies on the bar's axis, hidden from every oblique view).

Background pixels (depth at the far plane) are painted by the faces' background painter
(:mod:`hri_workbench.data.faces.renderer`), a gradient with or without clutter.
"""

from __future__ import annotations

import numpy as np

from ..._pybullet import pybullet
from ..faces.renderer import _background  # the faces' painter: one background idea for all
from ..humanoid import LINK_NAMES, Humanoid, visible_from
from ..render_pool import render_in_chunks
from .poses import BodyDraws, People
from .skeleton import HUMANOID_LANDMARKS, LSP_JOINTS

__all__ = ["BodyRenderer", "render_parallel"]

_BACKGROUND_DEPTH = 0.99999
_HEAD_LINK = LINK_NAMES.index("head")
_NECK_PROBE = 0.07  # the throat: on the neck capsule, under the head (fractions of H)
_N = len(LSP_JOINTS)


def _frustum(points_cam: np.ndarray, fill: float, shift, near: float, far: float) -> np.ndarray:
    """Off-axis perspective matrix (4, 4) framing camera-frame points (n, 3) (OpenGL: −z ahead).

    x_ndc = (x/−z − c_x) / half + shift_x, likewise for y, where c is the centre of the points'
    extent on the image plane and half their larger half-extent divided by ``fill``.
    """
    w = -points_cam[:, 2]
    tx, ty = points_cam[:, 0] / w, points_cam[:, 1] / w
    cx, cy = (tx.min() + tx.max()) / 2, (ty.min() + ty.max()) / 2
    half = max(np.ptp(tx), np.ptp(ty)) / 2 / fill
    return np.array(
        [
            [1 / half, 0, cx / half - shift[0], 0],
            [0, 1 / half, cy / half - shift[1], 0],
            [0, 0, -(far + near) / (far - near), -2 * far * near / (far - near)],
            [0, 0, -1, 0],
        ]
    )


def _look_at(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """OpenGL view matrix (4, 4) of a camera at ``eye`` looking at ``target``, z up."""
    forward = target - eye
    forward /= np.linalg.norm(forward)
    side = np.cross(forward, [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    up = np.cross(side, forward)
    view = np.eye(4)
    view[0, :3], view[1, :3], view[2, :3] = side, up, -forward
    view[:3, 3] = -view[:3, :3] @ eye
    return view


class BodyRenderer:
    """A pybullet DIRECT client rendering posed people (see the module docstring).

    Parameters
    ----------
    people : People
        Every identity of the data set (:func:`.poses.sample_people`).
    image_size : int
        Side of the square images in pixels.
    """

    def __init__(self, people: People, image_size: int):
        p = pybullet
        self._p = p
        self.people = people
        self.size = int(image_size)
        self.client = p.connect(p.DIRECT)

    def close(self) -> None:
        """Disconnect from pybullet (idempotent)."""
        if self.client is not None:
            self._p.disconnect(physicsClientId=self.client)
            self.client = None

    def __del__(self):  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass

    def _person(self, k: int) -> Humanoid:
        pp = self.people
        return Humanoid(
            self.client,
            height=float(np.clip(pp.height[k], 0.5, 2.5)),
            build=float(np.clip(pp.build[k], 0.5, 2.0)),
            colour=tuple(float(c) for c in pp.shirt[k]),
            seed=int(pp.seed[k]),
        )

    def pose(self, person: Humanoid, draws: BodyDraws, i: int) -> None:
        """Put ``person`` in the pose of image ``i`` of ``draws``, standing at the origin."""
        person.set_pose(
            0.0, 0.0, float(draws.heading[i]), arms=draws.arms[i],
            head_yaw=float(draws.head_yaw[i]), legs=draws.legs[i], tilt=draws.tilt[i],
        )  # fmt: skip

    def joints_3d(self, person: Humanoid) -> np.ndarray:
        """World positions (14, 3) of the LSP joints of the posed ``person``."""
        state = self._p.getLinkState(
            person.body_id, _HEAD_LINK, computeForwardKinematics=True, physicsClientId=self.client
        )
        up = np.array(self._p.getMatrixFromQuaternion(state[5])).reshape(3, 3)[:, 2]
        top = np.asarray(state[4]) + person.head_radius * up
        return np.vstack([person.landmarks()[list(HUMANOID_LANDMARKS)], top])

    def _camera(self, joints: np.ndarray, draws: BodyDraws, i: int):
        distance, height, fill, sx, sy = draws.camera[i]
        centre = (joints.min(axis=0) + joints.max(axis=0)) / 2
        eye = np.array([centre[0] + distance, centre[1], height])
        # keep the distance along the line of sight when the camera is high or low
        eye[0] = centre[0] + np.sqrt(max(distance**2 - (height - centre[2]) ** 2, 0.25))
        view = _look_at(eye, centre)
        cam = (np.c_[joints, np.ones(len(joints))] @ view.T)[:, :3]
        near = max(0.1, float(-cam[:, 2].min()) - 1.5)
        far = float(-cam[:, 2].max()) + 1.5
        proj = _frustum(cam, fill, (2 * sx, -2 * sy), near, far)  # NDC spans 2, y up
        return eye, view, proj

    def project(self, points: np.ndarray, view: np.ndarray, proj: np.ndarray) -> np.ndarray:
        """Pixel (x, y) (n, 2) of world points (n, 3): x right, y down, pixel i spans [i, i+1)."""
        clip = np.c_[points, np.ones(len(points))] @ (proj @ view).T
        ndc = clip[:, :2] / clip[:, 3:4]
        return np.stack([(ndc[:, 0] + 1) / 2 * self.size, (1 - ndc[:, 1]) / 2 * self.size], 1)

    def _image(self, view, proj, draws: BodyDraws, i: int) -> np.ndarray:
        p, size = self._p, self.size
        light = draws.light[i]
        _, _, rgba, depth, _ = p.getCameraImage(
            size,
            size,
            view.T.ravel().tolist(),  # pybullet's matrices are column-major
            proj.T.ravel().tolist(),
            lightDirection=light[:3].tolist(),
            lightColor=[1.0, 1.0, 1.0],
            lightDistance=4.0,
            shadow=0,
            lightAmbientCoeff=float(light[3]),
            lightDiffuseCoeff=float(light[4]),
            lightSpecularCoeff=float(light[5]),
            renderer=p.ER_TINY_RENDERER,
            flags=p.ER_NO_SEGMENTATION_MASK,
            physicsClientId=self.client,
        )
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(size, size, 4)[..., :3].copy()
        bg = np.asarray(depth, dtype=np.float32).reshape(size, size) >= _BACKGROUND_DEPTH
        rgb[bg] = _background(size, draws.background[i], draws.clutter[i])[bg]
        return rgb

    def _visible(self, person: Humanoid, eye, joints, pixels) -> np.ndarray:
        seen = person.visibility(eye)[list(HUMANOID_LANDMARKS)]
        # the neck joint lies on the axis of the shoulder bar, which hides it from any oblique
        # view: the neck counts as seen when the throat above it is
        up = (joints[13] - person.head()) / person.head_radius
        H, b = person.height, person.build
        probes = np.stack([joints[12] + _NECK_PROBE * H * up, joints[13]])
        neck, top = visible_from(
            self.client, eye, probes,
            tolerance=[0.028 * H * b + 0.02, 2.2 * person.head_radius], body_id=person.body_id,
        )  # fmt: skip
        seen[12] = neck
        inside = np.all((pixels >= 0) & (pixels < self.size), axis=1)
        return np.append(seen, top) & inside

    def render(self, draws: BodyDraws) -> dict[str, np.ndarray]:
        """Render the images of ``draws``; returns ``images``, ``joints``, ``visible``."""
        n, size = len(draws), self.size
        out = {
            "images": np.empty((n, size, size, 3), dtype=np.uint8),
            "joints": np.empty((n, _N, 2), dtype=np.float32),
            "visible": np.empty((n, _N), dtype=bool),
        }
        person, current = None, None
        try:
            for i in np.argsort(draws.identity, kind="stable"):
                if draws.identity[i] != current:
                    if person is not None:
                        person.remove()
                    current = int(draws.identity[i])
                    person = self._person(current)
                self.pose(person, draws, i)
                joints = self.joints_3d(person)
                eye, view, proj = self._camera(joints, draws, i)
                pixels = self.project(joints, view, proj)
                out["images"][i] = self._image(view, proj, draws, i)
                out["joints"][i] = pixels
                out["visible"][i] = self._visible(person, eye, joints, pixels)
        finally:
            if person is not None:
                person.remove()
        return out


def render_parallel(
    people: People,
    draws: BodyDraws,
    image_size: int,
    n_workers: int = 1,
    chunk: int = 128,
    progress=None,
) -> dict[str, np.ndarray]:
    """Render every image of ``draws`` over ``n_workers`` processes; the same for any count.

    ``progress`` is an optional callable given the number of images finished after each chunk.
    """
    n = len(draws)
    out = {
        "images": np.empty((n, image_size, image_size, 3), dtype=np.uint8),
        "joints": np.empty((n, _N, 2), dtype=np.float32),
        "visible": np.empty((n, _N), dtype=bool),
    }
    return render_in_chunks(
        BodyRenderer, (people, image_size), draws, draws.identity, out, n_workers, chunk, progress
    )
