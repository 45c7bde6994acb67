"""The life of the meshcat server that a :class:`~.viewer.Viewer` starts for itself.

:func:`start_server` runs :mod:`._meshcat_server` (meshcat's server bound to 127.0.0.1, which
exits within a second of its parent's death) in a subprocess of its own session, so that
:func:`stop_server` can end it with any children: SIGTERM to its process group, then SIGKILL
after 5 s. The viewer calls :func:`stop_server` on close, from its context manager, from a
``weakref`` finalizer and at interpreter exit.
"""

from __future__ import annotations

import contextlib
import os
import select
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import IO

__all__ = ["SERVER_SCRIPT", "ServerProcess", "start_server", "stop_server"]

#: The server, run by its path (:mod:`._meshcat_server`).
SERVER_SCRIPT = Path(__file__).with_name("_meshcat_server.py")
_URL_KEYS = ("zmq_url", "web_url")


@dataclass
class ServerProcess:
    """A running meshcat server.

    Attributes
    ----------
    proc : subprocess.Popen
    zmq_url, web_url : str
        Its ZeroMQ address (for viewers) and its page (for a browser), both on 127.0.0.1.
    log : file
        Its standard error (read when it fails to start).
    owner : int
        PID of the process that started it: only that process may stop it (not a fork).
    """

    proc: subprocess.Popen
    zmq_url: str
    web_url: str
    log: IO[bytes]
    owner: int

    @property
    def pid(self) -> int:
        """The server's PID."""
        return self.proc.pid


def _read_urls(proc: subprocess.Popen, timeout: float) -> dict[str, str]:
    """The ``key=value`` URL lines the server prints, until both came, it died or time ran out."""
    urls: dict[str, str] = {}
    deadline = time.monotonic() + timeout
    while len(urls) < len(_URL_KEYS):
        left = deadline - time.monotonic()
        if left <= 0 or proc.poll() is not None:
            break
        ready, _, _ = select.select([proc.stdout], [], [], min(left, 0.5))
        if not ready:
            continue
        line = proc.stdout.readline().decode("utf-8", "replace").strip()
        if not line and proc.poll() is not None:
            break
        key, _, value = line.partition("=")
        if key in _URL_KEYS:
            urls[key] = value
    return urls


def start_server(timeout: float = 30.0) -> ServerProcess:
    """Start a meshcat server on 127.0.0.1 that ends when this process does.

    Parameters
    ----------
    timeout : float
        Seconds to wait for the server to announce its URLs.

    Raises
    ------
    RuntimeError
        With the end of the server's standard error, when it exits or stays silent.
    """
    log = tempfile.TemporaryFile()
    proc = subprocess.Popen(
        [sys.executable, "-u", str(SERVER_SCRIPT), str(os.getpid())],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=log,
        start_new_session=True,  # its own process group: stop_server ends it and its children
    )
    try:
        urls = _read_urls(proc, timeout)
    except BaseException:
        _end_process(proc)
        log.close()
        raise
    if len(urls) < len(_URL_KEYS):
        code = proc.poll()
        _end_process(proc)
        log.seek(0)
        err = log.read().decode("utf-8", "replace")[-2000:]
        log.close()
        why = f"exited with code {code}" if code is not None else f"gave no URL in {timeout} s"
        raise RuntimeError(f"the meshcat server {why}:\n{err}")
    proc.stdout.close()
    return ServerProcess(proc, urls["zmq_url"], urls["web_url"], log, os.getpid())


def _signal_group(pid: int, sig: int) -> None:
    with contextlib.suppress(ProcessLookupError, PermissionError):
        if hasattr(os, "killpg"):
            os.killpg(pid, sig)
        else:  # pragma: no cover - Windows
            os.kill(pid, sig)


def _end_process(proc: subprocess.Popen) -> None:
    """SIGTERM to the process group, wait, SIGKILL; then whatever is left in the group."""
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


def stop_server(server: ServerProcess | None) -> None:
    """End ``server`` (see the module docstring); nothing for None or in a forked child."""
    if server is None or os.getpid() != server.owner:
        return
    _end_process(server.proc)
    server.log.close()
