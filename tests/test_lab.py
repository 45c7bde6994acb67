"""JupyterLab in a real browser: notebook 01 runs in the Lab, and its slider redraws whole.

The test starts JupyterLab on a free port of 127.0.0.1 with the ``ci`` profile, opens a copy of
notebook 01 in headless Chromium (Playwright for Python driving Debian's ``chromium``; Playwright's
own browsers are never downloaded), runs every cell, checks that no cell printed a traceback, then
moves the "effect size and sample size" slider by mouse and by keyboard several times: each move
must change the figure, leave exactly one figure in the widget's output, and leave it whole (its
size as before, its count of drawn pixels within a band around the first figure's). At the end the
server is stopped and nothing it started may be left running. A failure leaves a screenshot (and a
broken figure as the kernel sent it) under
``reports/browser_tests/``.

It needs Chromium: CI installs it (``.ci/run``); where it is missing the test skips, saying why.
"""

from __future__ import annotations

import base64
import io
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import psutil
import pytest
from PIL import Image
from playwright.sync_api import sync_playwright

from hri_workbench.paths import notebooks_root, project_root

CHROMIUM = shutil.which("chromium")
pytestmark = [
    pytest.mark.notebook,
    pytest.mark.skipif(CHROMIUM is None, reason="no chromium on PATH (Debian package chromium)"),
]
TOKEN = "hri-workbench-browser-test"
CHROMIUM_ARGS = [
    "--no-sandbox",  # Chromium refuses to run as root with its sandbox
    "--disable-gpu",
    "--disable-dev-shm-usage",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
SHOTS = project_root() / "reports" / "browser_tests"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_for_server(url: str, proc: subprocess.Popen, log: Path, seconds: float = 120) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if proc.poll() is not None:
            pytest.fail(f"JupyterLab exited with {proc.returncode}:\n{log.read_text()[-3000:]}")
        try:
            with urllib.request.urlopen(f"{url}/api/status?token={TOKEN}", timeout=2):
                return
        except OSError:
            time.sleep(0.5)
    pytest.fail(f"JupyterLab did not answer within {seconds} s:\n{log.read_text()[-3000:]}")


@pytest.fixture
def lab(tmp_path):
    """A JupyterLab server rooted at a copy of the notebooks; yields (url, process)."""
    root = tmp_path / "lab"
    shutil.copytree(notebooks_root(), root)
    port = _free_port()
    env = dict(os.environ)
    env.update(
        HRI_PROFILE="ci",
        JUPYTER_CONFIG_DIR=str(tmp_path / "config"),
        JUPYTER_DATA_DIR=str(tmp_path / "data"),
        JUPYTER_RUNTIME_DIR=str(tmp_path / "runtime"),
        JUPYTERLAB_WORKSPACES_DIR=str(tmp_path / "workspaces"),
        JUPYTERLAB_SETTINGS_DIR=str(tmp_path / "settings"),
    )
    for name, text in _SETTINGS.items():
        path = tmp_path / "settings" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    env.pop("HRI_HEADLESS", None)
    log = tmp_path / "lab.log"
    args = [
        sys.executable,
        "-m",
        "jupyter",
        "lab",
        "--no-browser",
        "--ServerApp.ip=127.0.0.1",
        f"--ServerApp.port={port}",
        "--ServerApp.port_retries=0",
        f"--ServerApp.token={TOKEN}",
        f"--ServerApp.root_dir={root}",
        "--LabApp.expose_app_in_browser=True",
        "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
        "--LabApp.news_url=",
        "--ContentsManager.allow_hidden=False",
    ]
    if os.geteuid() == 0:
        args.append("--allow-root")
    with open(log, "w") as out:
        proc = subprocess.Popen(
            args, env=env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True
        )
    url = f"http://127.0.0.1:{port}"
    try:
        _wait_for_server(url, proc, log)
        yield url, proc
    finally:
        _stop(proc)


def _stop(proc: subprocess.Popen) -> None:
    """Stop the server and everything it started (kernels); fail if anything survives."""
    try:
        started = psutil.Process(proc.pid).children(recursive=True)
    except psutil.NoSuchProcess:
        started = []
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)
    _, alive = psutil.wait_procs(started, timeout=15)
    for p in alive:
        p.kill()
    assert not alive, f"still running after the server stopped: {[p.pid for p in alive]}"


# every code cell has run (an execution count) and the kernel is idle
_ALL_RAN = """() => {
    const panel = window.jupyterapp.shell.currentWidget;
    const cells = panel.content.model.cells;
    for (let i = 0; i < cells.length; i++) {
        const cell = cells.get(i);
        if (cell.type === "code" && !cell.executionCount) return false;
    }
    return panel.sessionContext.session.kernel.status === "idle";
}"""
# user settings: every cell in the page (no windowing, so the widget can be found), no news
_SETTINGS = {
    "@jupyterlab/notebook-extension/tracker.jupyterlab-settings": '{"windowingMode": "none"}',
    "@jupyterlab/apputils-extension/notification.jupyterlab-settings": '{"fetchNews": "false"}',
}


def _figure(panel):
    """The widget's figure: (the PNG the kernel sent, as pixels; number of figures in its output).

    The pixels are decoded from the image's ``data:`` URI, i.e. what the kernel drew, not a
    screenshot (which could catch the browser painting); the browser must show it completely.
    """
    images = panel.locator(".widget-output img")
    count = images.count()
    if not count:
        return None, 0
    image = images.last
    image.wait_for(state="visible", timeout=10_000)
    src, loaded = image.evaluate("img => [img.src, img.complete && img.naturalWidth > 0]")
    assert loaded, "the browser did not finish loading the widget's figure"
    prefix = "data:image/png;base64,"
    assert src.startswith(prefix), f"the widget's figure is not an inline PNG: {src[:60]!r}"
    png = base64.b64decode(src[len(prefix) :])
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")), count


def _settled(panel, previous: bytes | None, seconds: float = 60):
    """Wait until the widget shows one new figure that stays the same for a second."""
    end = time.monotonic() + seconds
    last, since = None, time.monotonic()
    while time.monotonic() < end:
        src = panel.locator(".widget-output img").last.get_attribute("src", timeout=5000)
        if src != last:
            last, since = src, time.monotonic()
        elif src != previous and time.monotonic() - since > 1.0:
            return src
        time.sleep(0.2)
    pytest.fail("the widget's figure did not change, or never settled, after a move")


def _drawn(pixels: np.ndarray) -> int:
    """Pixels that are not the white background."""
    return int(np.count_nonzero(np.any(pixels < 235, axis=-1)))


def test_notebook_01_runs_in_jupyterlab_and_its_slider_redraws_whole(lab):
    url, _ = lab
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        try:
            _exercise(page, url)
        except BaseException:
            SHOTS.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=str(SHOTS / "notebook_01_failure.png"), full_page=True)
            raise
        finally:
            browser.close()


def _exercise(page, url: str) -> None:
    page.goto(f"{url}/lab/tree/01_introduction.ipynb?token={TOKEN}", timeout=120_000)
    page.wait_for_function(
        "() => window.jupyterapp && window.jupyterapp.shell.currentWidget"
        " && window.jupyterapp.shell.currentWidget.sessionContext"
        " && window.jupyterapp.shell.currentWidget.sessionContext.session"
        " && window.jupyterapp.shell.currentWidget.sessionContext.session.kernel",
        timeout=120_000,
    )
    page.evaluate("() => window.jupyterapp.commands.execute('notebook:run-all-cells')")
    page.wait_for_timeout(2000)  # the run starts
    try:
        page.wait_for_function(_ALL_RAN, timeout=300_000, polling=1000)
    except Exception:
        pytest.fail("the notebook's cells did not all run within 300 s in JupyterLab")
    outputs = page.locator(".jp-OutputArea-output").all_inner_texts()
    broken = [o[:300] for o in outputs if "Traceback" in o or "Error displaying widget" in o]
    assert not broken, f"cells printed errors in JupyterLab: {broken}"

    panel = page.locator(".widget-interact").filter(has_text="improvement").first
    panel.scroll_into_view_if_needed()
    first, count = _figure(panel)
    assert first is not None and count == 1, "the slider's figure is not shown"
    src = panel.locator(".widget-output img").last.get_attribute("src")
    handle = panel.locator(".widget-slider").first.locator(".noUi-handle").first
    moves = []
    for k in range(4):  # drags with the mouse
        box = handle.bounding_box()
        x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        page.mouse.move(x, y)
        page.mouse.down()
        for step in range(1, 6):
            page.mouse.move(x + (8 + 4 * k) * step * (1 if k % 2 == 0 else -0.5), y)
        page.mouse.up()
        moves.append("mouse")
        src = _settled(panel, src)
        _check_whole(panel, first, moves)
    handle.focus()
    for _ in range(3):  # and with the keyboard
        page.keyboard.press("ArrowRight")
        moves.append("key")
        src = _settled(panel, src)
        _check_whole(panel, first, moves)


def _check_whole(panel, first: np.ndarray, moves: list[str]) -> None:
    pixels, count = _figure(panel)
    assert count == 1, f"after moves {moves} the widget shows {count} figures"
    assert pixels.shape == first.shape, (
        f"after moves {moves} the figure is {pixels.shape[:2]}, not {first.shape[:2]}"
    )
    ratio = _drawn(pixels) / _drawn(first)
    if not 0.7 < ratio < 1.4:
        SHOTS.mkdir(parents=True, exist_ok=True)
        Image.fromarray(pixels).save(SHOTS / "notebook_01_broken_figure.png")
        Image.fromarray(first).save(SHOTS / "notebook_01_first_figure.png")
    assert 0.7 < ratio < 1.4, (
        f"after moves {moves} the kernel's figure holds {ratio:.2f}x the first's ink: partly drawn"
        f" (saved under {SHOTS})"
    )
