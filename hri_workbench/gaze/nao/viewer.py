"""A meshcat viewer that mirrors the pybullet NAO scene (thesis Ch. 3, §3.6.2–3.6.3).

The robot with its moving head, the people, the camera's field of view, the gaze ray and a marker on
whoever speaks — live in JupyterLab, or exported as one self-contained HTML animation.

The viewer draws *scene frames*, plain data that any simulation can produce
(:mod:`.scene_frames`; :func:`shapes_from_pybullet` reads them off a pybullet client). Its
parts:

* :class:`Viewer` (here) mirrors frames into a meshcat scene: geometry is sent once per shape,
  then only transforms and visibility changes;
* :mod:`.meshcat_server` starts and ends the viewer's own server, bound to 127.0.0.1, which
  never outlives the Python process that started it;
* :mod:`.recording` turns frames into a meshcat animation (:meth:`Viewer.record`);
* :mod:`.html_export` makes the static page self-contained (:meth:`Viewer.save_html`);
* :mod:`.demo` builds a small demonstration scene (:func:`frames_demo`).
"""

from __future__ import annotations

import contextlib
import os
import weakref
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import zmq

from ...validation import check_int
from ._meshcat import Animation, ViewerWindow, geometry, meshcat, srcdoc_escape
from .demo import CAMERA_IN_HEAD, CAMERA_PITCH, HEAD_HEIGHT, camera_pose_from_head, frames_demo
from .html_export import EXTERNAL_URL, self_contained_html, write_html
from .meshcat_server import ServerProcess, start_server, stop_server
from .recording import ROOT, build_animation, check_frames, moving_shapes
from .scene_frames import (
    CAMERA_FOV_DEG,
    CAMERA_RANGE,
    KINDS,
    check_frame,
    check_point,
    frustum_matrix,
    gaze_matrix,
    shapes_from_pybullet,
)

__all__ = [
    "CAMERA_FOV_DEG",
    "CAMERA_IN_HEAD",
    "CAMERA_PITCH",
    "CAMERA_RANGE",
    "DEFAULT_EYE",
    "DEFAULT_TARGET",
    "EXTERNAL_URL",
    "HEAD_HEIGHT",
    "KINDS",
    "LOOP",
    "ROOT",
    "Viewer",
    "camera_pose_from_head",
    "frames_demo",
    "self_contained_html",
    "shapes_from_pybullet",
]

# where the browser's camera starts (world frame): behind NAO and above its head, so that the
# people, who stand in front of it, never hide the robot (from the side, one did)
DEFAULT_EYE = (-1.9, -0.9, 1.5)
DEFAULT_TARGET = (1.3, 0.0, 0.5)  # and the point it looks at: between NAO and the people
LOOP = 10_000  # repetitions of a recorded animation that plays over and over
_ANSWER_MS = 20_000  # how long a request waits for the server

_RX90 = np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]], dtype=np.float64)
# The unit frustum in the optical frame, as line segments (pairs of points): apex to the four
# corners (±1, ±1, 1), the far rectangle, and a tick above its top edge (−y is up in the image).
# The frustum's transform scales it by (range·tan(h/2), range·tan(v/2), range).
_PYRAMID = np.array(
    [
        (0, 0, 0),
        (-1, -1, 1),
        (0, 0, 0),
        (1, -1, 1),
        (0, 0, 0),
        (1, 1, 1),
        (0, 0, 0),
        (-1, 1, 1),
        (-1, -1, 1),
        (1, -1, 1),
        (1, -1, 1),
        (1, 1, 1),
        (1, 1, 1),
        (-1, 1, 1),
        (-1, 1, 1),
        (-1, -1, 1),
        (-0.3, -1, 1),
        (0, -1.3, 1),
        (0, -1.3, 1),
        (0.3, -1, 1),  # a tick on the image's top edge
    ],
    dtype=np.float32,
)


def _hex(rgba: Sequence[float]) -> int:
    r, g, b = (round(255 * min(max(c, 0.0), 1.0)) for c in rgba[:3])
    return (r << 16) | (g << 8) | b


def _release(holder: dict, server: ServerProcess | None, owner: int) -> None:
    """Close the viewer's ZeroMQ socket and end its server (nothing in a forked child)."""
    if os.getpid() != owner:
        return
    sock = holder.pop("socket", None)
    if sock is not None:
        with contextlib.suppress(Exception):  # a socket that cannot close is closed enough
            sock.close(linger=0)
    stop_server(server)


class Viewer:
    """A meshcat scene that mirrors the NAO scene frames, live or as a recorded animation.

    Parameters
    ----------
    zmq_url : str, optional
        ZeroMQ address of a running meshcat server to draw into (the viewer then neither starts
        nor ends a server). By default the viewer starts its own on 127.0.0.1 (module notes).
    open : bool
        Open the scene in the system's web browser.
    start_timeout : float
        Seconds to wait for the server to announce its URLs.
    eye, target : (x, y, z)
        Where the browser's camera starts and the point it looks at and orbits (world frame,
        :meth:`set_view`).

    Examples
    --------
    >>> with Viewer() as viewer:                      # doctest: +SKIP
    ...     frames = frames_demo()
    ...     viewer.record(frames)
    ...     viewer.save_html("nao.html")
    """

    def __init__(
        self,
        zmq_url: str | None = None,
        open: bool = False,
        *,
        start_timeout: float = 30.0,
        eye: Sequence[float] = DEFAULT_EYE,
        target: Sequence[float] = DEFAULT_TARGET,
    ):
        self._holder: dict[str, Any] = {}
        web_url = None
        if zmq_url is None:
            self._server = start_server(float(start_timeout))
            zmq_url, web_url = self._server.zmq_url, self._server.web_url
        else:
            self._server = None
        self._finalizer = weakref.finalize(self, _release, self._holder, self._server, os.getpid())
        try:
            window = ViewerWindow.__new__(ViewerWindow)  # its __init__ prints and cannot time out
            window.server_proc, window.zmq_url = None, zmq_url
            self._window = window
            self._connect()
            if web_url is None:
                web_url = self._request(lambda: window.request_web_url())
                self._connect()  # meshcat reconnects after asking for the URL (visualizer.py)
            window.web_url = web_url
            self._vis = meshcat.Visualizer(window=window)
            self._drawn: dict[str, tuple] = {}  # shape name -> what its geometry was built from
            self._overlays: set[str] = set()  # "camera", "gaze" once drawn
            self._visible: dict[str, bool] = {}  # last visibility sent, per node path
            self._markers = 0
            self._animation = None
            self.set_view(eye, target)
            if open:
                window.open()
        except BaseException:
            self._finalizer()
            raise

    # -- connection --------------------------------------------------------------------------

    def _connect(self) -> None:
        old = self._holder.pop("socket", None)
        if old is not None:
            old.close(linger=0)
        self._window.connect_zmq()
        sock = self._window.zmq_socket
        sock.setsockopt(zmq.LINGER, 0)
        sock.setsockopt(zmq.RCVTIMEO, _ANSWER_MS)
        sock.setsockopt(zmq.SNDTIMEO, _ANSWER_MS)
        self._holder["socket"] = sock

    def _request(self, call):
        if not self._finalizer.alive:
            raise RuntimeError("the viewer is closed")
        try:
            return call()
        except zmq.Again as exc:
            self._connect()  # a REQ socket that timed out cannot be reused
            wait = _ANSWER_MS // 1000
            raise RuntimeError(
                f"the meshcat server at {self._window.zmq_url} did not answer in {wait} s"
            ) from exc

    def _set_object(self, path: str, geometry, material=None) -> None:
        self._request(lambda: self._vis[path].set_object(geometry, material))

    def _set_transform(self, path: str, matrix: np.ndarray) -> None:
        self._request(lambda: self._vis[path].set_transform(np.asarray(matrix, dtype=np.float64)))

    def _set_property(self, path: str, key: str, value) -> None:
        self._request(lambda: self._vis[path].set_property(key, value))

    def _set_visible(self, path: str, visible: bool) -> None:
        # only changes are sent: the server appends every property it gets to the node and
        # replays them all in the static HTML
        if self._visible.get(path, True) != bool(visible):
            self._set_property(path, "visible", bool(visible))
            self._visible[path] = bool(visible)

    # -- public API --------------------------------------------------------------------------

    @property
    def server_pid(self) -> int | None:
        """PID of the meshcat server this viewer started (None when it uses another's)."""
        return None if self._server is None else self._server.pid

    @property
    def zmq_url(self) -> str:
        """ZeroMQ address of the server (another :class:`Viewer` may draw into it)."""
        return self._window.zmq_url

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` was called."""
        return not self._finalizer.alive

    def url(self) -> str:
        """The meshcat page, to open in a browser on this machine."""
        return self._window.web_url

    def set_view(
        self, eye: Sequence[float] = DEFAULT_EYE, target: Sequence[float] = DEFAULT_TARGET
    ) -> None:
        """Place the browser's camera at ``eye``, looking at and orbiting ``target``.

        Both in the world frame, metres.

        meshcat 0.3.2's orbit controls always look at the origin of the three.js scene and their
        target cannot be set from Python; so the scene (``/meshcat``, meshcat's ``/Grid`` and
        ``/Axes``) is shifted by ``-target`` and the camera placed at ``eye - target``.
        """
        e = check_point(eye, "eye")
        t = check_point(target, "target")
        if np.allclose(e, t):
            raise ValueError(f"eye {tuple(e)} and target {tuple(t)} must differ")
        shift = np.eye(4)
        shift[:3, 3] = -t
        for path in ("/meshcat", "/Grid", "/Axes"):
            self._set_transform(path, shift)
        x, y, z = (float(c) for c in e - t)
        # the camera sits in /Cameras/default/rotated, turned by +90° about x (three.js's y up)
        self._set_property("/Cameras/default/rotated/<object>", "position", [x, z, -y])

    def clear(self) -> None:
        """Delete everything the viewer drew (the recorded animation included)."""
        self._request(lambda: self._vis[ROOT].delete())
        self._request(lambda: self._vis.set_animation(Animation(), play=False))
        self._drawn.clear()
        self._overlays.clear()
        self._visible.clear()
        self._markers = 0
        self._animation = None

    def _ensure_shape(self, shape: dict) -> None:
        name, kind = shape["name"], shape["kind"]
        key = (kind, tuple(round(s, 9) for s in shape["size"]), tuple(shape["rgba"]))
        if self._drawn.get(name) == key:
            return
        base = f"{ROOT}/shapes/{name}"
        if name in self._drawn:
            self._request(lambda: self._vis[base].delete())
            self._visible.pop(base, None)
        self._drawn[name] = key
        if kind == "mesh-skip":
            return
        rgba = shape["rgba"]
        material = geometry.MeshLambertMaterial(color=_hex(rgba), opacity=rgba[3])
        size = shape["size"]
        if kind == "box":
            self._set_object(f"{base}/box", geometry.Box(size), material)
        elif kind == "sphere":
            self._set_object(f"{base}/sphere", geometry.Sphere(size[0]), material)
        else:
            radius, length = size
            self._set_object(f"{base}/cylinder", geometry.Cylinder(length, radius), material)
            self._set_transform(f"{base}/cylinder", _RX90)  # meshcat's y axis onto the shape's z
            if kind == "capsule":  # meshcat 0.3.2 has no capsule: a cylinder and two spheres
                for end, z in (("top", length / 2), ("bottom", -length / 2)):
                    self._set_object(f"{base}/{end}", geometry.Sphere(radius), material)
                    offset = np.eye(4)
                    offset[2, 3] = z
                    self._set_transform(f"{base}/{end}", offset)

    def _ensure_overlays(self, n_speakers: int) -> None:
        if "camera" not in self._overlays:
            self._overlays.add("camera")
            lines = geometry.LineSegments(
                geometry.PointsGeometry(_PYRAMID.T.copy()),
                geometry.LineBasicMaterial(color=0xFF9900),
            )
            self._set_object(f"{ROOT}/camera/frustum", lines)
            self._set_visible(f"{ROOT}/camera", False)
        if "gaze" not in self._overlays:
            self._overlays.add("gaze")
            ray = np.array([[0, 0, 0], [1, 0, 0]], dtype=np.float32).T.copy()
            line = geometry.LineSegments(
                geometry.PointsGeometry(ray), geometry.LineBasicMaterial(color=0xFF0000)
            )
            self._set_object(f"{ROOT}/gaze/ray", line)
            self._set_visible(f"{ROOT}/gaze", False)
        while self._markers < n_speakers:
            path = f"{ROOT}/speakers/{self._markers}"
            material = geometry.MeshLambertMaterial(color=0xFFD400, opacity=0.55)
            self._set_object(f"{path}/marker", geometry.Sphere(0.14), material)
            self._set_visible(path, False)
            self._markers += 1

    def show(self, frame: dict) -> None:
        """Draw one scene frame: geometry is sent once per shape name, then only transforms.

        Shapes of earlier frames missing from this one are hidden, as are the frustum, the gaze
        ray and the speaker markers that the frame does not have.
        """
        f = check_frame(frame)
        for shape in f["shapes"]:
            self._ensure_shape(shape)
        self._ensure_overlays(len(f["speakers"]))
        present = {s["name"] for s in f["shapes"]}
        for shape in f["shapes"]:
            if shape["kind"] == "mesh-skip":
                continue
            path = f"{ROOT}/shapes/{shape['name']}"
            self._set_transform(path, shape["pose"])
            self._set_visible(path, True)
        for name, key in self._drawn.items():
            if name not in present and key[0] != "mesh-skip":
                self._set_visible(f"{ROOT}/shapes/{name}", False)
        if f["camera"] is not None:
            self._set_transform(f"{ROOT}/camera", frustum_matrix(f["camera"]))
        self._set_visible(f"{ROOT}/camera", f["camera"] is not None)
        gaze = None if f["gaze"] is None else gaze_matrix(*f["gaze"])
        if gaze is not None:
            self._set_transform(f"{ROOT}/gaze", gaze)
        self._set_visible(f"{ROOT}/gaze", gaze is not None)
        for k in range(self._markers):
            path = f"{ROOT}/speakers/{k}"
            if k < len(f["speakers"]):
                m = np.eye(4)
                m[:3, 3] = f["speakers"][k]
                self._set_transform(path, m)
            self._set_visible(path, k < len(f["speakers"]))

    def record(self, frames: Sequence[dict], *, play: bool = True, repetitions: int = 1):
        """Record ``frames`` as a meshcat animation (one keyframe per frame) and send it.

        How keyframes are made: :mod:`.recording`. The first frame is also drawn, so that the
        page shows it before the animation plays.

        Parameters
        ----------
        frames : sequence of dict
            Scene frames with strictly increasing ``"time"``.
        play : bool
            Start playing when the page opens.
        repetitions : int
            How many times the animation plays.

        Returns
        -------
        meshcat.animation.Animation
        """
        checked, shapes = check_frames(frames)
        repetitions = check_int(repetitions, "repetitions", low=1)
        for s in shapes.values():
            self._ensure_shape(s)
        self._ensure_overlays(max(len(fr["speakers"]) for fr in checked))
        self.show(frames[0])
        anim = build_animation(self._vis, checked, moving_shapes(checked, shapes), self._markers)
        self._request(lambda: self._vis.set_animation(anim, play=play, repetitions=repetitions))
        self._animation = anim
        return anim

    @property
    def animation(self):
        """The last animation :meth:`record` built (None before)."""
        return self._animation

    def static_html(self) -> str:
        """The whole scene (animation included) as one self-contained HTML page."""
        return self_contained_html(self._request(lambda: self._vis.static_html()))

    def save_html(self, path: str | os.PathLike) -> Path:
        """Write :meth:`static_html` to ``path``.

        Through a temporary file and ``os.replace`` (:func:`~.html_export.write_html`).

        Returns
        -------
        pathlib.Path
            The absolute path written.
        """
        return write_html(path, self.static_html())

    def render_static(self, height: int = 400):
        """A notebook cell's snapshot of the scene, which needs no server once rendered.

        IPython HTML, the page in an iframe ``srcdoc``: still interactive and animated.
        """
        # IPython only here, on demand: the package imports no IPython at module level (DESIGN §2)
        from IPython.display import HTML

        return HTML(
            f'<div style="height: {int(height)}px; width: 100%; overflow: hidden; resize: both">'
            f'<iframe srcdoc="{srcdoc_escape(self.static_html())}" '
            'style="width: 100%; height: 100%; border: none"></iframe></div>'
        )

    def jupyter_cell(self, height: int = 400):
        """A live notebook view (IPython HTML, an iframe on :meth:`url`).

        It needs a front end on this machine, since the server listens on 127.0.0.1 only.
        """
        if self.closed:
            raise RuntimeError("the viewer is closed")
        return self._vis.jupyter_cell(height=int(height))

    def close(self) -> None:
        """Close the connection and end the server this viewer started.

        (:func:`~.meshcat_server.stop_server`). Safe to call more than once.
        """
        self._finalizer()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self.closed else self.url()
        return f"<Viewer {state} pid={self.server_pid}>"
