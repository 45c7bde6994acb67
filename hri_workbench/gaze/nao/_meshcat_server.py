"""meshcat's ZeroMQ/web server bound to 127.0.0.1, exiting with its parent.

Run as a script by :func:`hri_workbench.gaze.nao.meshcat_server.start_server`::

    python -u .../_meshcat_server.py PARENT_PID

It prints ``zmq_url=...`` and ``web_url=...`` on stdout, then serves until the process whose
PID it was given is gone (checked every second), so that no server outlives the Python process
that started it, even when that process is killed. meshcat 0.3.2's own launcher binds the
ZeroMQ socket to 127.0.0.1 but its web server (tornado's ``listen(port)``) to every interface;
this one binds both to 127.0.0.1 (DESIGN §8).

Run by its path, not as ``-m hri_workbench...``: the server needs nothing of the workbench, and
so starts faster and in any environment where meshcat is installed.
"""

from __future__ import annotations

import os
import sys
import warnings

import tornado.ioloop

with warnings.catch_warnings():  # meshcat 0.3.2 imports zmq.eventloop, deprecated in pyzmq 17
    warnings.filterwarnings("ignore", category=DeprecationWarning, message=".*zmq.eventloop")
    from meshcat.servers import zmqserver


class LocalBridge(zmqserver.ZMQWebSocketBridge):
    """meshcat's bridge with its web server listening on 127.0.0.1 only."""

    def make_app(self):
        """Meshcat's tornado application, whose ``listen`` binds to 127.0.0.1."""
        app = super().make_app()
        listen = app.listen
        app.listen = lambda port, **kw: listen(port, address="127.0.0.1", **kw)
        return app


def main(parent: int) -> None:
    """Serve until process ``parent`` is gone."""
    bridge = LocalBridge(host="127.0.0.1")
    print("zmq_url=" + bridge.zmq_url, flush=True)
    print("web_url=" + bridge.web_url, flush=True)
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)  # nothing more on the pipe that the parent stops reading

    def watch():
        if os.getppid() != parent:
            os._exit(0)

    watch()
    tornado.ioloop.PeriodicCallback(watch, 1000).start()
    bridge.run()


if __name__ == "__main__":
    main(int(sys.argv[1]))
