"""The meshcat viewer of the NAO scene (hri_workbench.gaze.nao.viewer): scene frames read off
pybullet, a local meshcat server that never outlives its owner, self-contained HTML animations
that a headless browser renders."""

from __future__ import annotations

import base64
import gc
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from hri_workbench.gaze.nao import viewer as nv

umsgpack = pytest.importorskip("umsgpack")  # meshcat's own dependency

ROOT = "/meshcat/nao"


# ---------------------------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------------------------


def _alive(pid: int) -> bool:
    """Whether process ``pid`` runs (a zombie, dead but not yet reaped, does not)."""
    try:
        import psutil
    except ImportError:  # pragma: no cover - psutil is in environment.lock
        stat = Path(f"/proc/{pid}/stat")
        if stat.exists():
            try:
                return stat.read_text().rsplit(")", 1)[1].split()[0] != "Z"
            except (OSError, IndexError):
                return False
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        except PermissionError:
            return True
        return True
    try:
        return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


def _wait_gone(pid: int, seconds: float = 10.0) -> bool:
    """Poll until ``pid`` has ended (no timing is asserted: only that it ends at all)."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if not _alive(pid):
            return True
        time.sleep(0.1)
    return not _alive(pid)


def _commands(html: str) -> list[dict]:
    """The meshcat commands embedded in a static page, decoded."""
    blobs = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


def _matrix(cmd: dict) -> np.ndarray:
    return np.array(cmd["matrix"], dtype=np.float64).reshape(4, 4).T  # meshcat sends M.T flat


def _rot(axis: str, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    m = np.eye(4)
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def _trans(x, y, z) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def _quat_of(rot: np.ndarray) -> np.ndarray:
    """(x, y, z, w) of a rotation matrix (three.js order), for comparing keyframes."""
    m = rot[:3, :3]
    w = math.sqrt(max(0.0, 1.0 + np.trace(m))) / 2.0
    x = math.copysign(
        math.sqrt(max(0.0, 1.0 + m[0, 0] - m[1, 1] - m[2, 2])) / 2.0, m[2, 1] - m[1, 2]
    )
    y = math.copysign(
        math.sqrt(max(0.0, 1.0 - m[0, 0] + m[1, 1] - m[2, 2])) / 2.0, m[0, 2] - m[2, 0]
    )
    z = math.copysign(
        math.sqrt(max(0.0, 1.0 - m[0, 0] - m[1, 1] + m[2, 2])) / 2.0, m[1, 0] - m[0, 1]
    )
    return np.array([x, y, z, w])


def _same_rotation(q1, q2, atol=1e-4) -> bool:
    q1, q2 = np.asarray(q1, dtype=float), np.asarray(q2, dtype=float)
    return bool(np.allclose(q1, q2, atol=atol) or np.allclose(q1, -q2, atol=atol))


@pytest.fixture(scope="module")
def viewer():
    with nv.Viewer() as v:
        yield v


@pytest.fixture(scope="module")
def demo_frames():
    return nv.frames_demo(n_frames=6, dt=0.4)


# ---------------------------------------------------------------------------------------------
# shapes_from_pybullet
# ---------------------------------------------------------------------------------------------


def test_shapes_from_pybullet_reports_kinds_sizes_and_world_poses(tmp_path):
    obj = tmp_path / "tetra.obj"
    obj.write_text("v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n")
    c = p.connect(p.DIRECT)
    try:
        box_v = p.createVisualShape(
            p.GEOM_BOX, halfExtents=[0.1, 0.2, 0.3], rgbaColor=[1, 0, 0, 1],
            visualFramePosition=[0.01, 0.02, 0.03], physicsClientId=c,
        )  # fmt: skip
        box_c = p.createCollisionShape(
            p.GEOM_BOX, halfExtents=[0.1, 0.2, 0.3], collisionFramePosition=[0.01, 0.02, 0.03],
            physicsClientId=c,
        )  # fmt: skip
        sphere = p.createVisualShape(
            p.GEOM_SPHERE, radius=0.15, rgbaColor=[0, 1, 0, 0.5],
            visualFramePosition=[0, 0, 0.05], physicsClientId=c,
        )  # fmt: skip
        capsule = p.createVisualShape(
            p.GEOM_CAPSULE, radius=0.05, length=0.4, rgbaColor=[0, 0, 1, 1], physicsClientId=c
        )
        cylinder = p.createVisualShape(p.GEOM_CYLINDER, radius=0.07, length=0.3, physicsClientId=c)
        mesh = p.createVisualShape(p.GEOM_MESH, fileName=str(obj), physicsClientId=c)
        yaw = 0.5
        body = p.createMultiBody(
            baseMass=1.0, baseCollisionShapeIndex=box_c, baseVisualShapeIndex=box_v,
            basePosition=[1, 2, 0.5], baseOrientation=[0, 0, math.sin(yaw / 2), math.cos(yaw / 2)],
            baseInertialFramePosition=[0.05, -0.02, 0.0],  # the base's COM is not its frame
            linkMasses=[1, 1, 1, 1], linkCollisionShapeIndices=[-1] * 4,
            linkVisualShapeIndices=[sphere, capsule, cylinder, mesh],
            linkPositions=[[0, 0, 0.8], [0.3, 0, 0], [0, 0.4, 0], [0, 0, -0.2]],
            linkOrientations=[[0, 0, 0, 1], [math.sin(math.pi / 4), 0, 0, math.cos(math.pi / 4)],
                              [0, 0, 0, 1], [0, 0, 0, 1]],
            linkInertialFramePositions=[[0, 0, 0]] * 4,
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * 4, linkParentIndices=[0, 0, 0, 0],
            linkJointTypes=[p.JOINT_REVOLUTE, p.JOINT_FIXED, p.JOINT_FIXED, p.JOINT_FIXED],
            linkJointAxis=[[0, 0, 1]] * 4, physicsClientId=c,
        )  # fmt: skip
        p.resetJointState(body, 0, 0.3, physicsClientId=c)
        shapes = nv.shapes_from_pybullet(c, [body])
        aabb = p.getAABB(body, -1, physicsClientId=c)
    finally:
        p.disconnect(c)
    by_name = {s["name"]: s for s in shapes}
    assert set(by_name) == {f"body{body}/link{l}/0" for l in (-1, 0, 1, 2, 3)}  # noqa: E741
    base = _trans(1, 2, 0.5) @ _rot("z", yaw)

    box = by_name[f"body{body}/link-1/0"]
    assert box["kind"] == "box"
    np.testing.assert_allclose(box["size"], [0.2, 0.4, 0.6])  # full extents
    np.testing.assert_allclose(box["rgba"], [1, 0, 0, 1])
    np.testing.assert_allclose(box["pose"], base @ _trans(0.01, 0.02, 0.03), atol=1e-6)
    # the collision box placed at the same frame: pybullet's own AABB is centred on our pose
    np.testing.assert_allclose(box["pose"][:3, 3], np.mean(aabb, axis=0), atol=1e-6)

    ball = by_name[f"body{body}/link0/0"]
    assert ball["kind"] == "sphere"
    np.testing.assert_allclose(ball["size"], [0.15])
    np.testing.assert_allclose(ball["rgba"], [0, 1, 0, 0.5])
    expected = base @ _trans(0, 0, 0.8) @ _rot("z", 0.3) @ _trans(0, 0, 0.05)
    np.testing.assert_allclose(ball["pose"], expected, atol=1e-6)

    cap = by_name[f"body{body}/link1/0"]
    assert cap["kind"] == "capsule"
    np.testing.assert_allclose(cap["size"], [0.05, 0.4])  # radius, length
    np.testing.assert_allclose(cap["pose"], base @ _trans(0.3, 0, 0) @ _rot("x", math.pi / 2),
                               atol=1e-6)  # fmt: skip

    cyl = by_name[f"body{body}/link2/0"]
    assert cyl["kind"] == "cylinder"
    np.testing.assert_allclose(cyl["size"], [0.07, 0.3])
    np.testing.assert_allclose(cyl["pose"], base @ _trans(0, 0.4, 0), atol=1e-6)

    assert by_name[f"body{body}/link3/0"]["kind"] == "mesh-skip"


def test_shapes_from_pybullet_names_the_bad_argument():
    c = p.connect(p.DIRECT)
    try:
        with pytest.raises(ValueError, match="body_ids: no body 7"):
            nv.shapes_from_pybullet(c, [7])
    finally:
        p.disconnect(c)
    with pytest.raises(ValueError, match="client_id"):
        nv.shapes_from_pybullet(c, [])  # disconnected


def test_demo_frames_turn_the_head_and_move_the_gaze(demo_frames):
    assert [f["time"] for f in demo_frames] == pytest.approx([0.0, 0.4, 0.8, 1.2, 1.6, 2.0])
    first = {s["name"]: s for s in demo_frames[0]["shapes"]}
    last = {s["name"]: s for s in demo_frames[-1]["shapes"]}
    assert {s["kind"] for s in first.values()} == {"box", "sphere", "capsule"}
    eye0, eye1 = first["body0/link1/0"]["pose"], last["body0/link1/0"]["pose"]  # on the head
    assert math.atan2(eye0[1, 3], eye0[0, 3]) > 0.2 > -0.2 > math.atan2(eye1[1, 3], eye1[0, 3])
    for f in demo_frames:  # the gaze ray starts at the camera and runs along its +z axis
        start, end = (np.asarray(v) for v in f["gaze"])
        cam = f["camera"]["pose"]
        np.testing.assert_allclose(start, cam[:3, 3])
        np.testing.assert_allclose((end - start) / np.linalg.norm(end - start), cam[:3, 2])
        assert start[2] == pytest.approx(nv.HEAD_HEIGHT + nv.CAMERA_IN_HEAD[2], abs=1e-3)
    assert demo_frames[0]["speakers"][0][1] > 0 > demo_frames[-1]["speakers"][0][1]


# ---------------------------------------------------------------------------------------------
# the server's life
# ---------------------------------------------------------------------------------------------


def test_server_listens_on_localhost_only_and_is_gone_after_close():
    psutil = pytest.importorskip("psutil")
    v = nv.Viewer()
    pid = v.server_pid
    try:
        assert v.url().startswith("http://127.0.0.1:")
        listening = [
            c.laddr for c in psutil.Process(pid).net_connections(kind="inet")
            if c.status == psutil.CONN_LISTEN
        ]  # fmt: skip
        assert len(listening) >= 2  # the web server and the ZeroMQ socket
        assert {a.ip for a in listening} == {"127.0.0.1"}
        assert any(a.port == int(v.url().split(":")[2].split("/")[0]) for a in listening)
    finally:
        v.close()
    assert not _alive(pid)  # close() waits for the server to end
    v.close()  # a second close is fine
    assert v.closed
    with pytest.raises(RuntimeError, match="closed"):
        v.show({"shapes": []})


def test_context_manager_and_garbage_collection_end_the_server():
    with nv.Viewer() as v:
        pid = v.server_pid
        assert _alive(pid)
    assert not _alive(pid)

    v = nv.Viewer()
    pid = v.server_pid
    del v
    gc.collect()  # the weakref finalizer
    assert not _alive(pid)


def test_a_viewer_on_another_viewers_server_leaves_it_running(demo_frames):
    with nv.Viewer() as owner:
        guest = nv.Viewer(zmq_url=owner.zmq_url)
        assert guest.server_pid is None and guest.url() == owner.url()
        guest.show(demo_frames[0])
        guest.close()
        assert guest.closed and _alive(owner.server_pid)
        names = {c["path"] for c in _commands(owner.static_html()) if c["type"] == "set_object"}
        assert f"{ROOT}/shapes/body0/link-1/0/box" in names  # the guest drew into it
    assert not _alive(owner.server_pid)


def test_server_does_not_outlive_a_killed_parent():
    code = textwrap.dedent(
        """
        import os
        from hri_workbench.gaze.nao.viewer import Viewer
        v = Viewer()
        print(v.server_pid, flush=True)
        os._exit(0)  # no finalizer, no atexit: as if the kernel were killed
        """
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True
    )
    pid = int(out.stdout.split()[-1])
    assert _wait_gone(pid), f"meshcat server {pid} survived its parent"


# ---------------------------------------------------------------------------------------------
# drawing
# ---------------------------------------------------------------------------------------------


def test_show_sends_geometry_once_then_only_transforms(viewer, demo_frames):
    viewer.clear()
    sent = []
    window = viewer._window
    original = window.send

    def spy(command):
        sent.append(command.lower())
        return original(command)

    window.send = spy
    try:
        viewer.show(demo_frames[0])
        first = [c for c in sent if c["type"] == "set_object"]
        sent.clear()
        viewer.show(demo_frames[-1])
        again = [c for c in sent if c["type"] == "set_object"]
        moved = {c["path"] for c in sent if c["type"] == "set_transform"}
    finally:
        window.send = original
    drawn = {c["path"] for c in first}
    assert f"{ROOT}/shapes/body0/link-1/0/box" in drawn
    assert f"{ROOT}/camera/frustum" in drawn and f"{ROOT}/gaze/ray" in drawn
    assert again == []
    assert {f"{ROOT}/shapes/body0/link0/0", f"{ROOT}/camera", f"{ROOT}/gaze"} <= moved
    # the server's scene holds the last frame's head pose
    head = [
        c for c in _commands(viewer.static_html())
        if c["type"] == "set_transform" and c["path"] == f"{ROOT}/shapes/body0/link0/0"
    ]  # fmt: skip
    pose = {s["name"]: s["pose"] for s in demo_frames[-1]["shapes"]}["body0/link0/0"]
    np.testing.assert_allclose(_matrix(head[-1]), pose, atol=1e-6)


def test_capsule_is_a_cylinder_turned_onto_z_and_two_spheres(viewer):
    viewer.clear()
    pose = _trans(1, 0, 0.7) @ _rot("x", 0.4)
    viewer.show(
        {"shapes": [{"name": "person/0", "kind": "capsule", "size": [0.2, 1.0],
                     "rgba": [1, 0.5, 0, 1], "pose": pose}]}
    )  # fmt: skip
    cmds = _commands(viewer.static_html())
    objects = {c["path"]: c["object"] for c in cmds if c["type"] == "set_object"}
    transforms = {c["path"]: _matrix(c) for c in cmds if c["type"] == "set_transform"}
    base = f"{ROOT}/shapes/person/0"
    geo = objects[f"{base}/cylinder"]["geometries"][0]
    assert geo["type"] == "CylinderGeometry"
    assert (geo["height"], geo["radiusTop"]) == pytest.approx((1.0, 0.2))
    for end in ("top", "bottom"):
        assert objects[f"{base}/{end}"]["geometries"][0]["radius"] == pytest.approx(0.2)
    # meshcat's cylinder axis (y) becomes the capsule's z axis; the caps sit at ±length / 2
    np.testing.assert_allclose(transforms[f"{base}/cylinder"][:3, :3] @ [0, 1, 0], [0, 0, 1],
                               atol=1e-12)  # fmt: skip
    assert transforms[f"{base}/top"][2, 3] == pytest.approx(0.5)
    assert transforms[f"{base}/bottom"][2, 3] == pytest.approx(-0.5)
    np.testing.assert_allclose(transforms[base], pose, atol=1e-9)


def test_frames_are_checked_and_errors_name_the_bad_entry(viewer, demo_frames):
    bad = {"shapes": [{"name": "a", "kind": "box", "size": [1, 1, 1], "rgba": [1, 1, 1, 1],
                       "pose": np.eye(3)}]}  # fmt: skip
    with pytest.raises(ValueError, match=r"frame\['shapes'\]\[0\]\['pose'\]"):
        viewer.show(bad)
    with pytest.raises(ValueError, match=r"frame\['shapes'\]\[0\]\['kind'\]"):
        viewer.show({"shapes": [{**bad["shapes"][0], "kind": "torus", "pose": np.eye(4)}]})
    with pytest.raises(ValueError, match=r"frame\['gaze'\]\[1\]"):
        viewer.show({"gaze": ((0, 0, 0), (1, 2))})
    frames = [dict(demo_frames[0]), dict(demo_frames[1], time=demo_frames[0]["time"])]
    with pytest.raises(ValueError, match=r"frames\[1\]\['time'\]"):
        viewer.record(frames)
    with pytest.raises(ValueError, match="non-empty"):
        viewer.record([])


def test_save_html_is_self_contained_and_holds_the_keyframes(viewer, demo_frames, tmp_path):
    viewer.clear()
    viewer.record(demo_frames)
    out = viewer.save_html(tmp_path / "nao.html")
    assert out == (tmp_path / "nao.html").absolute()
    assert sorted(os.listdir(tmp_path)) == ["nao.html"]  # the temporary file was renamed
    html = out.read_text(encoding="utf-8")
    assert "MeshCat.Viewer" in html and len(html) > 500_000  # meshcat's JavaScript is inlined
    lowered = html.lower()
    for external in ("http://", "https://", "//cdn", 'src="//', "src='//"):
        assert external not in lowered, external
    assert not re.search(r"<script[^>]+src=", lowered)
    assert not re.search(r"<link[^>]+href=", lowered)

    animations = [c for c in _commands(html) if c["type"] == "set_animation"]
    assert len(animations) == 1
    clips = {a["path"]: a["clip"] for a in animations[0]["animations"]}
    times = [f["time"] - demo_frames[0]["time"] for f in demo_frames]

    def track(path, name):
        tracks = {t["name"]: t for t in clips[path]["tracks"]}
        return tracks[name]["keys"]

    head = f"{ROOT}/shapes/body0/link0/0"
    for name in (".position", ".quaternion"):
        keys = track(head, name)
        assert [k["time"] for k in keys] == pytest.approx(times)  # one keyframe per frame
    poses = [{s["name"]: s["pose"] for s in f["shapes"]}["body0/link0/0"] for f in demo_frames]
    for key, pose in zip(track(head, ".quaternion"), poses, strict=True):
        assert _same_rotation(key["value"], _quat_of(pose))
    assert not _same_rotation(track(head, ".quaternion")[0]["value"],
                              track(head, ".quaternion")[-1]["value"])  # fmt: skip
    # the gaze ray: scaled to its length; the speaker marker: at the speaker's head, shown
    gaze_scale = track(f"{ROOT}/gaze", ".scale")
    assert len(gaze_scale) == len(demo_frames)
    lengths = [np.linalg.norm(np.subtract(*f["gaze"])) for f in demo_frames]
    assert [k["value"][0] for k in gaze_scale] == pytest.approx(lengths)
    marker = track(f"{ROOT}/speakers/0", ".position")
    for key, f in zip(marker, demo_frames, strict=True):
        np.testing.assert_allclose(key["value"], f["speakers"][0], atol=1e-9)
    assert all(k["value"] is True for k in track(f"{ROOT}/speakers/0", ".visible"))
    assert len(track(f"{ROOT}/camera", ".quaternion")) == len(demo_frames)
    # shapes that never move keep their drawn transform and get no track
    assert f"{ROOT}/shapes/body1/link-1/0" not in clips


def test_absent_speakers_and_shapes_are_keyed_invisible(viewer, demo_frames):
    viewer.clear()
    person = "body1/link-1/0"  # still in the demo: keyed only because it comes and goes
    frames = [
        dict(
            f,
            speakers=f["speakers"] if k % 2 else [],
            shapes=[s for s in f["shapes"] if k % 3 or s["name"] != person],
        )
        for k, f in enumerate(demo_frames)
    ]
    anim = viewer.record(frames)
    clips = {path.lower(): clip for path, clip in anim.clips.items()}
    marker = clips[f"{ROOT}/speakers/0"].tracks["visible"].values
    assert marker == [bool(k % 2) for k in range(len(frames))]
    shown = clips[f"{ROOT}/shapes/{person}"].tracks["visible"].values
    assert shown == [bool(k % 3) for k in range(len(frames))]


def test_render_static_embeds_the_page_without_a_front_end(viewer, demo_frames):
    viewer.clear()
    viewer.show(demo_frames[0])
    cell = viewer.render_static(height=300)
    assert "srcdoc=" in cell.data and "MeshCat.Viewer" in cell.data
    assert "http://" not in cell.data.lower()


# ---------------------------------------------------------------------------------------------
# a headless browser renders the exported page
# ---------------------------------------------------------------------------------------------

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


def _browser() -> str | None:
    for name in BROWSERS:
        found = shutil.which(name)
        if found:
            return found
    return None


CHROMIUM_FLAGS = (
    "--headless", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
    "--no-first-run", "--no-default-browser-check", "--hide-scrollbars", "--window-size=800,600",
    "--virtual-time-budget=3000",  # let the page's clock run 3 s: the animation plays
)  # fmt: skip


def _screenshot(browser: str, page: Path, shot: Path, profile: Path) -> None:
    """Headless Chromium's screenshot of ``page``, in a process group of its own that is killed
    on a hang; a second try after a hang (a rare headless-Chromium stall, not a failed render)."""
    args = [browser, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", f"--screenshot={shot}"]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        args.append("--no-sandbox")  # Chromium refuses to run as root with its sandbox
    for attempt in (1, 2):
        proc = subprocess.Popen(
            [*args, page.as_uri()], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
            text=True, start_new_session=True,
        )  # fmt: skip
        try:
            _, err = proc.communicate(timeout=45)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            _, err = proc.communicate()
            if attempt == 2:
                pytest.fail(f"headless Chromium hung twice on {page}:\n{err[-2000:]}")
            continue
        assert proc.returncode == 0 and shot.exists(), err[-2000:]
        return


def test_headless_chromium_renders_the_animation(viewer, demo_frames, tmp_path):
    browser = _browser()
    if browser is None:
        pytest.skip(f"no headless browser: none of {', '.join(BROWSERS)} is on PATH")
    from PIL import Image

    viewer.clear()
    viewer.record(demo_frames)
    page = viewer.save_html(tmp_path / "nao.html")
    shot = tmp_path / "shot.png"
    _screenshot(browser, page, shot, tmp_path / "profile")
    img = np.asarray(Image.open(shot).convert("RGB")).astype(np.int64)
    assert img.shape == (600, 800, 3)
    canvas = img[40:]  # below meshcat's "Open Controls" bar, which is HTML, not WebGL
    assert canvas.std() > 20.0, "the WebGL canvas is blank"
    assert len(np.unique(canvas.reshape(-1, 3), axis=0)) > 100
    r, g, b = canvas[..., 0], canvas[..., 1], canvas[..., 2]
    # the two people of the demo (orange-red and green capsules) were drawn, not only the sky
    reddish = (r > 1.6 * g) & (r > 1.6 * b) & (r > 120)
    greenish = (g > 1.3 * r) & (g > 1.3 * b) & (g > 100)
    assert reddish.sum() > 500 and greenish.sum() > 500, (reddish.sum(), greenish.sum())
