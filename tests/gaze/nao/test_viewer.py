"""The meshcat viewer of the NAO scene (hri_workbench.gaze.nao.viewer): frames drawn into a
local meshcat server, geometry once and then transforms, and a page that a headless browser
renders."""

from __future__ import annotations

import math
import os
import shutil
import signal
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

ROOT = "/meshcat/nao"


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


def test_show_sends_geometry_once_then_only_transforms(
    viewer, demo_frames, meshcat_commands, command_matrix
):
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
        c for c in meshcat_commands(viewer.static_html())
        if c["type"] == "set_transform" and c["path"] == f"{ROOT}/shapes/body0/link0/0"
    ]  # fmt: skip
    pose = {s["name"]: s["pose"] for s in demo_frames[-1]["shapes"]}["body0/link0/0"]
    np.testing.assert_allclose(command_matrix(head[-1]), pose, atol=1e-6)


def test_capsule_is_a_cylinder_turned_onto_z_and_two_spheres(
    viewer, meshcat_commands, command_matrix
):
    viewer.clear()
    pose = _trans(1, 0, 0.7) @ _rot("x", 0.4)
    viewer.show(
        {"shapes": [{"name": "person/0", "kind": "capsule", "size": [0.2, 1.0],
                     "rgba": [1, 0.5, 0, 1], "pose": pose}]}
    )  # fmt: skip
    cmds = meshcat_commands(viewer.static_html())
    objects = {c["path"]: c["object"] for c in cmds if c["type"] == "set_object"}
    transforms = {c["path"]: command_matrix(c) for c in cmds if c["type"] == "set_transform"}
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
    assert browser is not None, f"no headless browser: none of {', '.join(BROWSERS)} is on PATH"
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
