"""Shared fixtures: tests never write into the checkout's reports/ or cache/."""

from __future__ import annotations

import pytest


@pytest.fixture(autouse=True)
def _isolated_outputs(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("HRI_REPORTS_DIR", str(tmp_path_factory.mktemp("reports")))
    monkeypatch.setenv("HRI_CACHE_DIR", str(tmp_path_factory.mktemp("cache")))
    monkeypatch.delenv("HRI_NOTEBOOK", raising=False)
    import hri_workbench.reports as reports

    monkeypatch.setattr(reports, "_notebook", None)
