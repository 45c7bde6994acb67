"""A meshcat viewer that mirrors the pybullet NAO scene (thesis Ch. 3, §3.6.2–3.6.3): the robot
with its moving head, the people, the camera's field of view, the gaze ray and a marker on whoever
speaks — live in JupyterLab, or exported as one self-contained HTML animation.

The viewer knows nothing of the robot or the people: it draws *scene frames*, plain data that
any simulation can produce (:func:`shapes_from_pybullet` reads them off a pybullet client)::

    frame = {
        "shapes": [{"name": "body0/link-1/0", "kind": "box", "size": [0.2, 0.3, 0.4],
                    "rgba": [0.8, 0.8, 0.8, 1.0], "pose": <4x4 world matrix>}, ...],
        "camera": {"pose": <4x4>, "fov_deg": (60.9, 47.6), "range": 3.5},   # or None
        "gaze": ((x0, y0, z0), (x1, y1, z1)),                                # or None
        "speakers": [(x, y, z), ...],          # heads of the people who speak
        "time": 0.3,                           # seconds (needed by :meth:`Viewer.record`)
    }

Conventions
-----------
World frame of the NAO contract: metres, z up, the robot at the origin facing +x. A shape's
``pose`` maps its *geometry frame* to the world: a box is centred on it with its extents along
the local axes, a capsule or cylinder is centred on it with its axis along the local **z** axis
(pybullet's convention, which the viewer turns into meshcat's y-axis cylinders). The camera
``pose`` maps the *optical frame* to the world, with OpenCV's axes: **+z forward** along the
optical axis, +x to the image's right, +y to the image's bottom. ``fov_deg`` is the (horizontal,
vertical) field of view, 60.9° × 47.6° for NAO's camera (Aldebaran, NAO documentation: video
camera); the frustum is drawn as a line pyramid ``range`` metres deep.

The meshcat server
------------------
:class:`Viewer` starts its own ``meshcat.servers.zmqserver`` in a subprocess (a new session, so
that it can be ended with its children). meshcat 0.3.2's own launcher binds the ZeroMQ socket to
127.0.0.1 but its web server (tornado's ``listen(port)``) to every interface; ours binds both to
127.0.0.1. The server watches its parent and exits within a second of the parent's death, so that
no server outlives the Python process even when that process is killed; :meth:`Viewer.close`
(also run by the context manager, a ``weakref`` finalizer and at interpreter exit) ends it.
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import select
import signal
import subprocess
import sys
import tempfile
import time
import warnings
import weakref
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "CAMERA_FOV_DEG",
    "CAMERA_RANGE",
    "EXTERNAL_URL",
    "KINDS",
    "Viewer",
    "frames_demo",
    "self_contained_html",
    "shapes_from_pybullet",
]

CAMERA_FOV_DEG = (60.9, 47.6)  # Aldebaran, NAO documentation: video camera (horizontal, vertical)
CAMERA_RANGE = 3.5  # metres of frustum drawn (people stand 1–3 m from NAO, §3.6.3)
KINDS = ("box", "sphere", "capsule", "cylinder", "mesh-skip")

# pybullet's geometry types (pybullet.GEOM_*), kept here so that importing the viewer does not
# need pybullet
_GEOM_KIND = {2: "sphere", 3: "box", 4: "cylinder", 7: "capsule"}  # anything else: "mesh-skip"

ROOT = "nao"  # every object the viewer draws lives under /meshcat/nao
DEFAULT_EYE = (-1.3, -2.9, 2.1)  # where the browser's camera starts (world frame)
DEFAULT_TARGET = (1.0, 0.0, 0.6)  # and the point it looks at: between NAO and the people

# A URL that a browser would fetch: scheme://..., a protocol-relative src/href/url(//...), a CDN.
# meshcat's `ws://${location.host}` (Viewer.connect, the page's own server; never called by the
# static page) is not external.
EXTERNAL_URL = re.compile(
    r"(?i)(?:https?|ftp)://|wss?://(?!\$\{location\.host\})|(?:src|href|url)\s*[=(]\s*[\"']?//|//cdn"
)
# The only URLs in meshcat 0.3.2's bundle (three.js): the XHTML namespace of createElementNS,
# never fetched. document.createElement is the same call in an HTML document.
_XHTML_CREATE = 'document.createElementNS("http://www.w3.org/1999/xhtml",'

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


# --------------------------------------------------------------------------------------------
# Scene frames from pybullet
# --------------------------------------------------------------------------------------------


def _pose_matrix(p, position, orientation) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = np.asarray(p.getMatrixFromQuaternion(orientation), dtype=np.float64).reshape(3, 3)
    t[:3, 3] = position
    return t


def shapes_from_pybullet(client_id: int, body_ids: Iterable[int]) -> list[dict]:
    """The visual shapes of pybullet bodies, as the ``"shapes"`` of a scene frame.

    Parameters
    ----------
    client_id : int
        A connected pybullet client (``p.connect(p.DIRECT)``).
    body_ids : iterable of int
        The bodies to read.

    Returns
    -------
    list of dict
        One dict per visual shape, in ``p.getVisualShapeData`` order: ``name``
        ``f"body{b}/link{l}/{i}"`` (``l = -1`` for the base, ``i`` the shape's rank within its
        link), ``kind`` one of :data:`KINDS` (``"mesh-skip"`` for meshes, planes and any other
        geometry the viewer does not draw), ``size`` (box: full extents ``[x, y, z]``; sphere:
        ``[radius]``; capsule and cylinder: ``[radius, length]``, the length between the centres
        of a capsule's end spheres; mesh: the mesh scale), ``rgba`` and ``pose``, the 4 × 4
        world matrix of the geometry frame.

    Notes
    -----
    pybullet reports a visual frame relative to the URDF *link* frame (pybullet quickstart
    guide, ``getVisualShapeData``). A link's frame is ``getLinkState``'s
    ``worldLinkFramePosition/Orientation``; the base's is ``getBasePositionAndOrientation``,
    which gives the base's inertial frame, times the inverse of its local inertial frame
    (``getDynamicsInfo``). Box dimensions come as full extents and capsule or cylinder ones as
    ``(length, radius)``; both were checked against ``getAABB`` of collision shapes placed at
    the same frames.
    """
    import pybullet as p

    if not isinstance(client_id, (int, np.integer)) or not p.isConnected(
        physicsClientId=int(client_id)
    ):
        raise ValueError(f"client_id {client_id!r} is not a connected pybullet client")
    client_id = int(client_id)
    try:
        bodies = [int(b) for b in body_ids]
    except TypeError as exc:
        raise TypeError(f"body_ids must be an iterable of ints, got {body_ids!r}") from exc
    known = {
        p.getBodyUniqueId(i, physicsClientId=client_id)
        for i in range(p.getNumBodies(physicsClientId=client_id))
    }
    shapes = []
    for b in bodies:
        if b not in known:
            raise ValueError(f"body_ids: no body {b} in pybullet client {client_id}")
        link_frames: dict[int, np.ndarray] = {}
        rank: dict[int, int] = {}
        for data in p.getVisualShapeData(b, physicsClientId=client_id):
            link, geom, dims = int(data[1]), int(data[2]), [float(d) for d in data[3]]
            if link not in link_frames:
                if link == -1:
                    pos, orn = p.getBasePositionAndOrientation(b, physicsClientId=client_id)
                    info = p.getDynamicsInfo(b, -1, physicsClientId=client_id)
                    inertial = _pose_matrix(p, info[3], info[4])
                    link_frames[link] = _pose_matrix(p, pos, orn) @ np.linalg.inv(inertial)
                else:
                    state = p.getLinkState(
                        b, link, computeForwardKinematics=True, physicsClientId=client_id
                    )
                    link_frames[link] = _pose_matrix(p, state[4], state[5])
            i = rank.get(link, 0)
            rank[link] = i + 1
            kind = _GEOM_KIND.get(geom, "mesh-skip")
            if kind == "box":
                size = dims[:3]
            elif kind == "sphere":
                size = dims[:1]
            elif kind in ("capsule", "cylinder"):
                size = [dims[1], dims[0]]
            else:
                size = dims[:3]
            shapes.append(
                {
                    "name": f"body{b}/link{link}/{i}",
                    "kind": kind,
                    "size": size,
                    "rgba": [float(c) for c in data[7]],
                    "pose": link_frames[link] @ _pose_matrix(p, data[5], data[6]),
                }
            )
    return shapes


# --------------------------------------------------------------------------------------------
# Checking scene frames
# --------------------------------------------------------------------------------------------


def _vec3(value, where: str) -> np.ndarray:
    v = np.asarray(value, dtype=np.float64)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{where} must be 3 finite coordinates, got {value!r}")
    return v


def _rigid(value, where: str) -> np.ndarray:
    m = np.asarray(value, dtype=np.float64)
    if m.shape != (4, 4) or not np.all(np.isfinite(m)):
        raise ValueError(f"{where} must be a finite 4x4 matrix, got shape {m.shape}")
    r = m[:3, :3]
    if not np.allclose(r @ r.T, np.eye(3), atol=1e-5) or np.linalg.det(r) < 0:
        raise ValueError(f"{where}: the rotation block is not a rotation matrix")
    if not np.allclose(m[3], [0, 0, 0, 1]):
        raise ValueError(f"{where}: the last row must be [0, 0, 0, 1]")
    return m


def _check_shape(shape, where: str) -> dict:
    if not isinstance(shape, dict):
        raise TypeError(f"{where} must be a dict, got {type(shape).__name__}")
    for key in ("name", "kind", "size", "rgba", "pose"):
        if key not in shape:
            raise ValueError(f"{where} has no {key!r}")
    name, kind = shape["name"], shape["kind"]
    if not isinstance(name, str) or not name.strip("/"):
        raise ValueError(f"{where}['name'] must be a non-empty string, got {name!r}")
    if kind not in KINDS:
        raise ValueError(f"{where}['kind'] must be one of {KINDS}, got {kind!r}")
    size = [float(s) for s in np.atleast_1d(np.asarray(shape["size"], dtype=np.float64))]
    need = {"box": 3, "sphere": 1, "capsule": 2, "cylinder": 2}.get(kind, 0)
    if kind != "mesh-skip" and (len(size) != need or min(size) <= 0):
        raise ValueError(f"{where}['size'] must be {need} positive numbers for a {kind}: {size}")
    rgba = [float(c) for c in np.asarray(shape["rgba"], dtype=np.float64).ravel()]
    if len(rgba) != 4 or not all(0.0 <= c <= 1.0 for c in rgba):
        raise ValueError(f"{where}['rgba'] must be 4 numbers in [0, 1], got {shape['rgba']!r}")
    return {
        "name": name.strip("/"),
        "kind": kind,
        "size": size,
        "rgba": rgba,
        "pose": _rigid(shape["pose"], f"{where}['pose']"),
    }


def _check_frame(frame, where: str = "frame", need_time: bool = False) -> dict:
    """A validated copy of a scene frame; errors name the bad entry."""
    if not isinstance(frame, dict):
        raise TypeError(f"{where} must be a dict, got {type(frame).__name__}")
    shapes = [
        _check_shape(s, f"{where}['shapes'][{i}]") for i, s in enumerate(frame.get("shapes", []))
    ]
    names = [s["name"] for s in shapes]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise ValueError(f"{where}['shapes']: repeated names {dup}")
    camera = frame.get("camera")
    if camera is not None:
        if not isinstance(camera, dict) or "pose" not in camera:
            raise ValueError(f"{where}['camera'] must be None or a dict with a 'pose'")
        fov = np.asarray(camera.get("fov_deg", CAMERA_FOV_DEG), dtype=np.float64)
        if fov.shape != (2,) or not np.all((fov > 0) & (fov < 180)):
            raise ValueError(f"{where}['camera']['fov_deg'] must be 2 angles in (0, 180) degrees")
        rng = float(camera.get("range", CAMERA_RANGE))
        if not rng > 0:
            raise ValueError(f"{where}['camera']['range'] must be positive, got {rng}")
        camera = {
            "pose": _rigid(camera["pose"], f"{where}['camera']['pose']"),
            "fov_deg": (float(fov[0]), float(fov[1])),
            "range": rng,
        }
    gaze = frame.get("gaze")
    if gaze is not None:
        if len(gaze) != 2:
            raise ValueError(f"{where}['gaze'] must be None or (start xyz, end xyz)")
        gaze = (_vec3(gaze[0], f"{where}['gaze'][0]"), _vec3(gaze[1], f"{where}['gaze'][1]"))
    speakers = [
        _vec3(s, f"{where}['speakers'][{i}]") for i, s in enumerate(frame.get("speakers", []) or [])
    ]
    t = frame.get("time")
    if t is None:
        if need_time:
            raise ValueError(f"{where} has no 'time'")
    else:
        t = float(t)
        if not math.isfinite(t):
            raise ValueError(f"{where}['time'] must be finite, got {t}")
    return {"shapes": shapes, "camera": camera, "gaze": gaze, "speakers": speakers, "time": t}


def _frustum_matrix(camera: dict) -> np.ndarray:
    """The camera pose times the scale that turns the unit pyramid into the frustum."""
    h, v = (math.tan(math.radians(a) / 2.0) for a in camera["fov_deg"])
    r = camera["range"]
    return camera["pose"] @ np.diag([r * h, r * v, r, 1.0])


def _gaze_matrix(start: np.ndarray, end: np.ndarray) -> np.ndarray | None:
    """Maps the unit segment (0,0,0)–(1,0,0) onto start–end (None for a zero-length ray)."""
    d = end - start
    length = float(np.linalg.norm(d))
    if length < 1e-9:
        return None
    x = d / length
    helper = np.array([0.0, 0.0, 1.0]) if abs(x[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    y = np.cross(helper, x)
    y /= np.linalg.norm(y)
    z = np.cross(x, y)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x * length, y, z, start
    return m


def _split_scale(m: np.ndarray) -> tuple[np.ndarray, list[float]]:
    """(rigid transform, scale) of a matrix R·diag(s) + t, R a rotation, s > 0."""
    s = np.linalg.norm(m[:3, :3], axis=0)
    rigid = m.copy()
    rigid[:3, :3] = m[:3, :3] / s
    return rigid, [float(v) for v in s]


# --------------------------------------------------------------------------------------------
# The meshcat server
# --------------------------------------------------------------------------------------------

# Run with ``python -c``: meshcat's own server, with the web server bound to 127.0.0.1 and a
# watchdog that exits when the parent process (argv[1]) is gone.
_SERVER_SCRIPT = r"""
import os, sys
import tornado.ioloop
from meshcat.servers import zmqserver

parent = int(sys.argv[1])

class LocalBridge(zmqserver.ZMQWebSocketBridge):
    def make_app(self):
        app = super().make_app()
        listen = app.listen
        app.listen = lambda port, **kw: listen(port, address="127.0.0.1", **kw)
        return app

bridge = LocalBridge(host="127.0.0.1")
print("zmq_url=" + bridge.zmq_url, flush=True)
print("web_url=" + bridge.web_url, flush=True)
devnull = os.open(os.devnull, os.O_WRONLY)
os.dup2(devnull, 1)

def watch():
    if os.getppid() != parent:
        os._exit(0)

watch()
tornado.ioloop.PeriodicCallback(watch, 1000).start()
bridge.run()
"""


def _start_server(timeout: float) -> tuple[subprocess.Popen, str, str, Any]:
    log = tempfile.TemporaryFile()
    proc = subprocess.Popen(
        [sys.executable, "-u", "-c", _SERVER_SCRIPT, str(os.getpid())],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=log,
        start_new_session=True,  # its own process group: close() ends it and its children
    )
    urls: dict[str, str] = {}
    deadline = time.monotonic() + timeout
    try:
        while len(urls) < 2:
            left = deadline - time.monotonic()
            if left <= 0 or proc.poll() is not None:
                break
            ready, _, _ = select.select([proc.stdout], [], [], min(left, 0.5))
            if ready:
                line = proc.stdout.readline().decode("utf-8", "replace").strip()
                if not line and proc.poll() is not None:
                    break
                key, _, value = line.partition("=")
                if key in ("zmq_url", "web_url"):
                    urls[key] = value
    except BaseException:
        _stop_server(proc, {}, log)
        raise
    if len(urls) < 2:
        code = proc.poll()
        _stop_server(proc, {}, None)
        log.seek(0)
        err = log.read().decode("utf-8", "replace")[-2000:]
        log.close()
        why = f"exited with code {code}" if code is not None else f"gave no URL in {timeout} s"
        raise RuntimeError(f"the meshcat server {why}:\n{err}")
    proc.stdout.close()
    return proc, urls["zmq_url"], urls["web_url"], log


def _signal_group(pid: int, sig: int) -> None:
    with contextlib.suppress(ProcessLookupError, PermissionError):
        if hasattr(os, "killpg"):
            os.killpg(pid, sig)
        else:  # pragma: no cover - Windows
            os.kill(pid, sig)


def _stop_server(
    proc: subprocess.Popen | None, holder: dict, log, owner: int | None = None
) -> None:
    """Close the ZeroMQ socket, then end the server's process group: SIGTERM, wait, SIGKILL.

    Does nothing in a forked child (``owner`` is the PID of the process that started it)."""
    if owner is not None and os.getpid() != owner:
        return
    sock = holder.pop("socket", None)
    if sock is not None:
        with contextlib.suppress(Exception):
            sock.close(linger=0)
    if proc is not None:
        if proc.poll() is None:
            _signal_group(proc.pid, signal.SIGTERM)
            try:
                proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                _signal_group(proc.pid, signal.SIGKILL)
                proc.wait(timeout=5)
        # children left in the group (none in meshcat 0.3.2 unless a tunnel was asked for)
        _signal_group(proc.pid, signal.SIGKILL)
        if proc.stdout is not None:
            proc.stdout.close()
    if log is not None:
        log.close()


# --------------------------------------------------------------------------------------------
# The viewer
# --------------------------------------------------------------------------------------------


def self_contained_html(html: str) -> str:
    """meshcat's static HTML made free of external URLs.

    meshcat 0.3.2 inlines its JavaScript bundle; the only URL left in it is the XHTML namespace
    of three.js's ``document.createElementNS("http://www.w3.org/1999/xhtml", ...)``, which is
    never fetched; it becomes the equivalent ``document.createElement(...)``. The websocket
    address ``ws://${location.host}`` of ``Viewer.connect`` (the serving page's own host; the
    static page never connects) is left as it is. Raises
    ``RuntimeError`` if any other URL (:data:`EXTERNAL_URL`) remains.
    """
    html = html.replace(_XHTML_CREATE, "document.createElement(")
    found = [m.group(0) for m in EXTERNAL_URL.finditer(html)]
    if found:
        where = EXTERNAL_URL.search(html).start()
        raise RuntimeError(
            f"meshcat's HTML still references {sorted(set(found))}: "
            f"...{html[max(0, where - 60) : where + 60]}..."
        )
    return html


def _import_meshcat():
    """meshcat and its ViewerWindow, without the DeprecationWarning that meshcat 0.3.2's server
    module raises on import (``zmq.eventloop.ioloop``, deprecated since pyzmq 17)."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=DeprecationWarning, message=".*zmq.eventloop")
        import meshcat
        from meshcat.visualizer import ViewerWindow
    return meshcat, ViewerWindow


def _hex(rgba: Sequence[float]) -> int:
    r, g, b = (round(255 * min(max(c, 0.0), 1.0)) for c in rgba[:3])
    return (r << 16) | (g << 8) | b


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
        meshcat, ViewerWindow = _import_meshcat()

        self._proc: subprocess.Popen | None = None
        self._holder: dict[str, Any] = {}
        log = None
        if zmq_url is None:
            self._proc, zmq_url, web_url, log = _start_server(float(start_timeout))
        else:
            web_url = None
        self._finalizer = weakref.finalize(
            self, _stop_server, self._proc, self._holder, log, os.getpid()
        )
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
        import zmq

        old = self._holder.pop("socket", None)
        if old is not None:
            old.close(linger=0)
        self._window.connect_zmq()
        sock = self._window.zmq_socket
        sock.setsockopt(zmq.LINGER, 0)
        sock.setsockopt(zmq.RCVTIMEO, 20_000)
        sock.setsockopt(zmq.SNDTIMEO, 20_000)
        self._holder["socket"] = sock

    def _request(self, call):
        import zmq

        if not self._finalizer.alive:
            raise RuntimeError("the viewer is closed")
        try:
            return call()
        except zmq.Again as exc:
            self._connect()  # a REQ socket that timed out cannot be reused
            raise RuntimeError(
                f"the meshcat server at {self._window.zmq_url} did not answer in 20 s"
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
        return None if self._proc is None else self._proc.pid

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
        """Place the browser's camera at ``eye``, looking at and orbiting ``target`` (world frame,
        metres).

        meshcat 0.3.2's orbit controls always look at the origin of the three.js scene and their
        target cannot be set from Python; so the scene (``/meshcat``, meshcat's ``/Grid`` and
        ``/Axes``) is shifted by ``-target`` and the camera placed at ``eye - target``.
        """
        e = _vec3(eye, "eye")
        t = _vec3(target, "target")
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
        from meshcat.animation import Animation

        self._request(lambda: self._vis[ROOT].delete())
        self._request(lambda: self._vis.set_animation(Animation(), play=False))
        self._drawn.clear()
        self._overlays.clear()
        self._visible.clear()
        self._markers = 0
        self._animation = None

    def _ensure_shape(self, shape: dict) -> None:
        import meshcat.geometry as g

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
        material = g.MeshLambertMaterial(color=_hex(rgba), opacity=rgba[3])
        size = shape["size"]
        if kind == "box":
            self._set_object(f"{base}/box", g.Box(size), material)
        elif kind == "sphere":
            self._set_object(f"{base}/sphere", g.Sphere(size[0]), material)
        else:
            radius, length = size
            self._set_object(f"{base}/cylinder", g.Cylinder(length, radius), material)
            self._set_transform(f"{base}/cylinder", _RX90)  # meshcat's y axis onto the shape's z
            if kind == "capsule":  # meshcat 0.3.2 has no capsule: a cylinder and two spheres
                for end, z in (("top", length / 2), ("bottom", -length / 2)):
                    self._set_object(f"{base}/{end}", g.Sphere(radius), material)
                    offset = np.eye(4)
                    offset[2, 3] = z
                    self._set_transform(f"{base}/{end}", offset)

    def _ensure_overlays(self, n_speakers: int) -> None:
        import meshcat.geometry as g

        if "camera" not in self._overlays:
            self._overlays.add("camera")
            lines = g.LineSegments(
                g.PointsGeometry(_PYRAMID.T.copy()), g.LineBasicMaterial(color=0xFF9900)
            )
            self._set_object(f"{ROOT}/camera/frustum", lines)
            self._set_visible(f"{ROOT}/camera", False)
        if "gaze" not in self._overlays:
            self._overlays.add("gaze")
            ray = np.array([[0, 0, 0], [1, 0, 0]], dtype=np.float32).T.copy()
            line = g.LineSegments(g.PointsGeometry(ray), g.LineBasicMaterial(color=0xFF0000))
            self._set_object(f"{ROOT}/gaze/ray", line)
            self._set_visible(f"{ROOT}/gaze", False)
        while self._markers < n_speakers:
            path = f"{ROOT}/speakers/{self._markers}"
            material = g.MeshLambertMaterial(color=0xFFD400, opacity=0.55)
            self._set_object(f"{path}/marker", g.Sphere(0.14), material)
            self._set_visible(path, False)
            self._markers += 1

    def show(self, frame: dict) -> None:
        """Draw one scene frame: geometry is sent once per shape name, then only transforms.

        Shapes of earlier frames missing from this one are hidden, as are the frustum, the gaze
        ray and the speaker markers that the frame does not have.
        """
        f = _check_frame(frame)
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
            self._set_transform(f"{ROOT}/camera", _frustum_matrix(f["camera"]))
        self._set_visible(f"{ROOT}/camera", f["camera"] is not None)
        gaze = None if f["gaze"] is None else _gaze_matrix(*f["gaze"])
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

        Keyframe times are the frames' ``"time"`` minus the first one's, in seconds (the clip's
        ``fps`` is 1, so meshcat's frame numbers are seconds). Every moving shape, the frustum,
        the gaze ray and the speaker markers get one key per frame: a transform (position,
        quaternion and, for the frustum and the ray, a scale) and a ``visible`` flag; a shape
        that never moves nor disappears keeps the transform it was drawn with.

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
        from meshcat.animation import Animation

        if isinstance(frames, dict) or not isinstance(frames, Sequence) or len(frames) == 0:
            raise ValueError("frames must be a non-empty sequence of scene frames")
        if int(repetitions) < 1:
            raise ValueError(f"repetitions must be >= 1, got {repetitions}")
        checked = [_check_frame(fr, f"frames[{i}]", need_time=True) for i, fr in enumerate(frames)]
        times = [fr["time"] for fr in checked]
        for i in range(1, len(times)):
            if not times[i] > times[i - 1]:
                raise ValueError(
                    f"frames[{i}]['time'] = {times[i]} does not follow frames[{i - 1}]['time'] = "
                    f"{times[i - 1]}: times must increase"
                )
        kinds: dict[str, dict] = {}
        for i, fr in enumerate(checked):
            for s in fr["shapes"]:
                first = kinds.setdefault(s["name"], s)
                if (first["kind"], first["size"]) != (s["kind"], s["size"]):
                    raise ValueError(
                        f"frames[{i}]['shapes']: {s['name']!r} changes from a {first['kind']} "
                        f"{first['size']} to a {s['kind']} {s['size']}"
                    )
        for s in kinds.values():
            self._ensure_shape(s)
        self._ensure_overlays(max(len(fr["speakers"]) for fr in checked))
        self.show(frames[0])

        poses: dict[str, list] = {name: [] for name in kinds}
        for fr in checked:
            here = {s["name"]: s["pose"] for s in fr["shapes"]}
            for name in kinds:
                poses[name].append(here.get(name))
        moving = [
            name
            for name, seq in poses.items()
            if kinds[name]["kind"] != "mesh-skip"
            and (any(p is None for p in seq) or any(not np.allclose(p, seq[0]) for p in seq))
        ]
        first_camera = next(
            (_frustum_matrix(fr["camera"]) for fr in checked if fr["camera"] is not None), None
        )
        anim = Animation(default_framerate=1)
        last: dict[str, np.ndarray] = {}
        for k, fr in enumerate(checked):
            t = times[k] - times[0]
            with anim.at_frame(self._vis, t) as frame:
                for name in moving:
                    seq = poses[name]
                    node = frame[f"{ROOT}/shapes/{name}"]
                    pose = seq[k] if seq[k] is not None else last.get(name, _first(seq))
                    last[name] = pose
                    node.set_transform(pose)
                    node.set_property("visible", "boolean", seq[k] is not None)
                cam = frame[f"{ROOT}/camera"]
                if fr["camera"] is not None:
                    last["camera"] = _frustum_matrix(fr["camera"])
                matrix = last.get("camera", first_camera)
                if matrix is not None:
                    rigid, scale = _split_scale(matrix)
                    cam.set_transform(rigid)
                    cam.set_property("scale", "vector3", scale)
                cam.set_property("visible", "boolean", fr["camera"] is not None)
                ray = frame[f"{ROOT}/gaze"]
                gaze = None if fr["gaze"] is None else _gaze_matrix(*fr["gaze"])
                if gaze is not None:
                    last["gaze"] = gaze
                matrix = last.get("gaze", np.eye(4))
                rigid, scale = _split_scale(matrix)
                ray.set_transform(rigid)
                ray.set_property("scale", "vector3", scale)
                ray.set_property("visible", "boolean", gaze is not None)
                for j in range(self._markers):
                    marker = frame[f"{ROOT}/speakers/{j}"]
                    if j < len(fr["speakers"]):
                        last[f"speaker{j}"] = fr["speakers"][j]
                    m = np.eye(4)
                    m[:3, 3] = last.get(f"speaker{j}", np.zeros(3))
                    marker.set_transform(m)
                    marker.set_property("visible", "boolean", j < len(fr["speakers"]))
        self._request(
            lambda: self._vis.set_animation(anim, play=play, repetitions=int(repetitions))
        )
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
        """Write :meth:`static_html` to ``path`` (through a temporary file and ``os.replace``).

        Returns
        -------
        pathlib.Path
            The absolute path written.
        """
        path = Path(path).expanduser().absolute()
        if not path.parent.is_dir():
            raise FileNotFoundError(f"path: no directory {path.parent}")
        html = self.static_html()
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(html)
            os.chmod(tmp, 0o644)
            os.replace(tmp, path)
        except BaseException:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
            raise
        return path

    def render_static(self, height: int = 400):
        """A notebook cell's snapshot of the scene (IPython HTML, the page in an iframe
        ``srcdoc``): still interactive and animated, needs no server once rendered."""
        from IPython.display import HTML
        from meshcat.visualizer import srcdoc_escape

        return HTML(
            f'<div style="height: {int(height)}px; width: 100%; overflow: hidden; resize: both">'
            f'<iframe srcdoc="{srcdoc_escape(self.static_html())}" '
            'style="width: 100%; height: 100%; border: none"></iframe></div>'
        )

    def jupyter_cell(self, height: int = 400):
        """A live notebook view (IPython HTML, an iframe on :meth:`url`): needs a front end on
        this machine, since the server listens on 127.0.0.1 only."""
        if self.closed:
            raise RuntimeError("the viewer is closed")
        return self._vis.jupyter_cell(height=int(height))

    def close(self) -> None:
        """End the server this viewer started (SIGTERM to its process group, then SIGKILL after
        5 s) and close the connection. Safe to call more than once."""
        self._finalizer()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self.closed else self.url()
        return f"<Viewer {state} pid={self.server_pid}>"


def _first(seq):
    return next(p for p in seq if p is not None)


# --------------------------------------------------------------------------------------------
# A small demonstration scene
# --------------------------------------------------------------------------------------------

HEAD_HEIGHT = 0.4596  # HeadYaw axis above the soles (Aldebaran, NAO documentation: joints)
CAMERA_IN_HEAD = (0.05871, 0.0, 0.06364)  # top camera (Aldebaran, NAO documentation: video camera)
CAMERA_PITCH = 0.0209  # rad, the top camera looks down by this much (same source)

# from the head frame (x forward, y left, z up) to the optical frame (z forward, x right, y down)
_HEAD_TO_OPTICAL = np.array([[0, 0, 1], [-1, 0, 0], [0, -1, 0]], dtype=np.float64)


def camera_pose_from_head(head_pose: np.ndarray) -> np.ndarray:
    """World pose of NAO's top camera's optical frame (+z forward) from the head link's pose."""
    pitch = np.array(
        [
            [math.cos(CAMERA_PITCH), 0, math.sin(CAMERA_PITCH)],
            [0, 1, 0],
            [-math.sin(CAMERA_PITCH), 0, math.cos(CAMERA_PITCH)],
        ]
    )
    local = np.eye(4)
    local[:3, :3] = pitch @ _HEAD_TO_OPTICAL
    local[:3, 3] = CAMERA_IN_HEAD
    return np.asarray(head_pose, dtype=np.float64) @ local


def frames_demo(n_frames: int = 24, dt: float = 0.25) -> list[dict]:
    """A short scene built in a DIRECT pybullet client: a box robot whose head sphere turns from
    one person to the other, and two capsule people, who speak one after the other.

    Parameters
    ----------
    n_frames : int
        Number of frames (at least 2).
    dt : float
        Seconds between frames.

    Returns
    -------
    list of dict
        Scene frames (module notes).
    """
    import pybullet as p

    if int(n_frames) < 2:
        raise ValueError(f"n_frames must be at least 2, got {n_frames}")
    if not dt > 0:
        raise ValueError(f"dt must be positive, got {dt}")
    n_frames = int(n_frames)
    c = p.connect(p.DIRECT)
    try:
        grey = [0.75, 0.75, 0.78, 1.0]
        torso = p.createVisualShape(
            p.GEOM_BOX,
            halfExtents=[0.05, 0.08, 0.2],
            rgbaColor=grey,
            visualFramePosition=[0, 0, 0.2],
            physicsClientId=c,
        )
        head = p.createVisualShape(
            p.GEOM_SPHERE,
            radius=0.065,
            rgbaColor=grey,
            visualFramePosition=[0, 0, 0.05],
            physicsClientId=c,
        )
        eye = p.createVisualShape(
            p.GEOM_BOX,
            halfExtents=[0.01, 0.04, 0.012],
            rgbaColor=[0.1, 0.3, 0.9, 1],
            physicsClientId=c,
        )
        robot = p.createMultiBody(
            baseMass=0,
            baseVisualShapeIndex=torso,
            basePosition=[0, 0, 0],
            linkMasses=[0.1, 0.01],
            linkCollisionShapeIndices=[-1, -1],
            linkVisualShapeIndices=[head, eye],
            linkPositions=[[0, 0, HEAD_HEIGHT], [0.06, 0, 0.06]],
            linkOrientations=[[0, 0, 0, 1]] * 2,
            linkInertialFramePositions=[[0, 0, 0]] * 2,
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * 2,
            linkParentIndices=[0, 1],
            linkJointTypes=[p.JOINT_REVOLUTE, p.JOINT_FIXED],
            linkJointAxis=[[0, 0, 1]] * 2,
            physicsClientId=c,
        )
        people, heads = [], []
        for (x, y), colour in (
            ((1.6, 0.7), [0.85, 0.35, 0.25, 1]),
            ((2.0, -0.8), [0.3, 0.7, 0.35, 1]),
        ):
            body = p.createVisualShape(
                p.GEOM_CAPSULE, radius=0.18, length=1.1, rgbaColor=colour, physicsClientId=c
            )
            skull = p.createVisualShape(
                p.GEOM_SPHERE,
                radius=0.11,
                rgbaColor=[0.95, 0.8, 0.65, 1],
                visualFramePosition=[0, 0, 0.87],
                physicsClientId=c,
            )
            people.append(
                p.createMultiBody(
                    baseMass=0,
                    baseVisualShapeIndex=body,
                    basePosition=[x, y, 0.73],
                    linkMasses=[0],
                    linkCollisionShapeIndices=[-1],
                    linkVisualShapeIndices=[skull],
                    linkPositions=[[0, 0, 0]],
                    linkOrientations=[[0, 0, 0, 1]],
                    linkInertialFramePositions=[[0, 0, 0]],
                    linkInertialFrameOrientations=[[0, 0, 0, 1]],
                    linkParentIndices=[0],
                    linkJointTypes=[p.JOINT_FIXED],
                    linkJointAxis=[[0, 0, 1]],
                    physicsClientId=c,
                )
            )
            heads.append(np.array([x, y, 0.73 + 0.87]))
        yaws = [math.atan2(h[1], h[0]) for h in heads]
        frames = []
        for k in range(n_frames):
            s = k / (n_frames - 1)
            yaw = yaws[0] + (yaws[1] - yaws[0]) * (0.5 - 0.5 * math.cos(math.pi * s))
            p.resetJointState(robot, 0, yaw, physicsClientId=c)
            state = p.getLinkState(robot, 0, computeForwardKinematics=True, physicsClientId=c)
            cam = camera_pose_from_head(_pose_matrix(p, state[4], state[5]))
            start = cam[:3, 3]
            frames.append(
                {
                    "shapes": shapes_from_pybullet(c, [robot, *people]),
                    "camera": {"pose": cam, "fov_deg": CAMERA_FOV_DEG, "range": CAMERA_RANGE},
                    "gaze": (start, start + CAMERA_RANGE * cam[:3, 2]),
                    "speakers": [heads[0] if s < 0.5 else heads[1]],
                    "time": k * float(dt),
                }
            )
        return frames
    finally:
        p.disconnect(physicsClientId=c)
