"""pybullet, imported without the ``pybullet build time: ...`` line it prints on file descriptor 2.

That line comes from pybullet's C code, so neither ``contextlib.redirect_stderr`` nor warnings
filters catch it; in a notebook it shows as a red stderr output. Every module of the package
imports pybullet from here: ``from .._pybullet import pybullet as p``.
"""

from __future__ import annotations

import os
import sys


def _quiet_import():
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    sys.stderr.flush()
    saved, devnull = os.dup(2), os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        import pybullet
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)
    return pybullet


pybullet = _quiet_import()

__all__ = ["pybullet"]
