"""The viewer's meshcat server (hri_workbench.gaze.nao.meshcat_server): bound to 127.0.0.1, never
outliving its owner."""

from __future__ import annotations

import gc
import subprocess
import sys
import textwrap

import psutil
import pytest

from hri_workbench.gaze.nao import viewer as nv

ROOT = "/meshcat/nao"


def test_server_listens_on_localhost_only_and_is_gone_after_close(alive):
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
    assert not alive(pid)  # close() waits for the server to end
    v.close()  # a second close is fine
    assert v.closed
    with pytest.raises(RuntimeError, match="closed"):
        v.show({"shapes": []})


def test_context_manager_and_garbage_collection_end_the_server(alive):
    with nv.Viewer() as v:
        pid = v.server_pid
        assert alive(pid)
    assert not alive(pid)

    v = nv.Viewer()
    pid = v.server_pid
    del v
    gc.collect()  # the weakref finalizer
    assert not alive(pid)


def test_a_viewer_on_another_viewers_server_leaves_it_running(demo_frames, alive, meshcat_commands):
    with nv.Viewer() as owner:
        guest = nv.Viewer(zmq_url=owner.zmq_url)
        assert guest.server_pid is None and guest.url() == owner.url()
        guest.show(demo_frames[0])
        guest.close()
        assert guest.closed and alive(owner.server_pid)
        names = {
            c["path"] for c in meshcat_commands(owner.static_html()) if c["type"] == "set_object"
        }
        assert f"{ROOT}/shapes/body0/link-1/0/box" in names  # the guest drew into it
    assert not alive(owner.server_pid)


def test_server_does_not_outlive_a_killed_parent(wait_gone):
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
    assert wait_gone(pid), f"meshcat server {pid} survived its parent"


def test_a_server_that_gives_no_url_in_time_is_ended_and_reported(alive, monkeypatch):
    from hri_workbench.gaze.nao import meshcat_server

    started = []
    popen = subprocess.Popen

    def spy(*args, **kwargs):
        started.append(popen(*args, **kwargs))
        return started[-1]

    monkeypatch.setattr(meshcat_server.subprocess, "Popen", spy)
    with pytest.raises(RuntimeError, match=r"gave no URL in 0\.0 s"):
        meshcat_server.start_server(timeout=0.0)
    assert len(started) == 1 and not alive(started[0].pid)
    assert meshcat_server.SERVER_SCRIPT.is_file()
