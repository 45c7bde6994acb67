"""The static HTML export of the meshcat scene (hri_workbench.gaze.nao.html_export): one page
that fetches nothing, written atomically."""

from __future__ import annotations

import os
import re

import pytest

from hri_workbench.gaze.nao import html_export


def test_save_html_is_self_contained(viewer, demo_frames, tmp_path):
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


def test_an_external_url_is_refused_and_the_xhtml_namespace_replaced():
    page = 'x = document.createElementNS("http://www.w3.org/1999/xhtml", "canvas");'
    assert html_export.self_contained_html(page) == 'x = document.createElement( "canvas");'
    assert html_export.self_contained_html("new WebSocket(`ws://${location.host}`)")
    for bad in ('<script src="https://cdn.example/x.js">', "<img src='//host/a.png'>"):
        with pytest.raises(RuntimeError, match="still references"):
            html_export.self_contained_html(bad)


def test_write_html_needs_the_folder_and_leaves_no_temporary_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="no directory"):
        html_export.write_html(tmp_path / "missing" / "a.html", "<p>")
    path = html_export.write_html(tmp_path / "a.html", "<p>é</p>")
    assert path.read_text(encoding="utf-8") == "<p>é</p>" and os.listdir(tmp_path) == ["a.html"]
    assert path.stat().st_mode & 0o777 == 0o644
