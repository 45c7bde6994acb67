"""The parts of meshcat the viewer uses, imported once and quietly.

Without the DeprecationWarning that meshcat 0.3.2 raises on import (its server module imports
``zmq.eventloop.ioloop``, deprecated since pyzmq 17).
"""

from __future__ import annotations

import warnings

with warnings.catch_warnings():
    warnings.filterwarnings("ignore", category=DeprecationWarning, message=".*zmq.eventloop")
    import meshcat
    import meshcat.geometry as geometry
    from meshcat.animation import Animation
    from meshcat.visualizer import ViewerWindow, srcdoc_escape

__all__ = ["Animation", "ViewerWindow", "geometry", "meshcat", "srcdoc_escape"]
