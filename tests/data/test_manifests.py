"""Every manifest of data_manifests/ parses, names an importable loader, documents its layout and
never carries an invented hash."""

from __future__ import annotations

import importlib.util
import inspect

import pytest

from hri_workbench.data.registry import manifests_root, read_manifest, read_manifests

MANIFESTS = sorted(manifests_root().glob("*.toml"))
#: Every data set the thesis uses (issue 21).
EXPECTED = {
    "avdiar", "biwi", "cacd", "collective_activity", "collective_activity_b", "fld", "lfw_net",
    "mcgill", "parse",
}  # fmt: skip


def test_every_thesis_data_set_has_a_manifest():
    assert EXPECTED <= set(read_manifests())


@pytest.mark.parametrize("path", MANIFESTS, ids=[p.stem for p in MANIFESTS])
def test_manifest(path):
    m = read_manifest(path)
    assert m.homepage.startswith(("http://", "https://"))
    assert m.licence and m.citation and m.thesis_sections
    assert len(m.layout.strip().splitlines()) >= 1
    for f in m.files:
        if not f.sha256_known:
            assert f.sha256 == "UNKNOWN-set-at-registration"
    assert importlib.util.find_spec(m.loader_module) is not None, m.loader
    loader = m.load_function()
    assert callable(loader)
    first = next(iter(inspect.signature(loader).parameters))
    assert first == "root", f"{m.loader}: the loader's first argument is the registered folder"
