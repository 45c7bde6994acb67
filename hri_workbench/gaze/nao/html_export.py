"""Static HTML export of the meshcat scene, written atomically.

One self-contained page that needs no server and fetches nothing (DESIGN §7).

meshcat 0.3.2 inlines its JavaScript bundle in its static HTML; the only URL left in it is the
XHTML namespace of three.js's ``document.createElementNS("http://www.w3.org/1999/xhtml", ...)``,
which is never fetched. :func:`self_contained_html` replaces it by the equivalent
``document.createElement(...)`` and refuses a page that still references anything outside.
"""

from __future__ import annotations

import contextlib
import os
import re
import tempfile
from pathlib import Path

__all__ = ["EXTERNAL_URL", "self_contained_html", "write_html"]

# A URL that a browser would fetch: scheme://..., a protocol-relative src/href/url(//...), a CDN.
# meshcat's `ws://${location.host}` (Viewer.connect, the page's own server; never called by the
# static page) is not external.
EXTERNAL_URL = re.compile(
    r"(?i)(?:https?|ftp)://|wss?://(?!\$\{location\.host\})|(?:src|href|url)\s*[=(]\s*[\"']?//|//cdn"
)
# The only URLs in meshcat 0.3.2's bundle (three.js): the XHTML namespace of createElementNS,
# never fetched. document.createElement is the same call in an HTML document.
_XHTML_CREATE = 'document.createElementNS("http://www.w3.org/1999/xhtml",'


def self_contained_html(html: str) -> str:
    """Meshcat's static HTML made free of external URLs.

    The websocket address ``ws://${location.host}`` of ``Viewer.connect`` (the serving page's
    own host; the static page never connects) is left as it is.

    Raises
    ------
    RuntimeError
        If any other URL (:data:`EXTERNAL_URL`) remains.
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


def write_html(path: str | os.PathLike, html: str) -> Path:
    """Write ``html`` to ``path`` through a temporary file and ``os.replace`` (readable by all).

    Returns
    -------
    pathlib.Path
        The absolute path written.

    Raises
    ------
    FileNotFoundError
        When the folder of ``path`` does not exist.
    """
    path = Path(path).expanduser().absolute()
    if not path.parent.is_dir():
        raise FileNotFoundError(f"path: no directory {path.parent}")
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
