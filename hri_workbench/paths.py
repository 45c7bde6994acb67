"""Where the workbench reads and writes: the project checkout, ``reports/`` and the data cache.

Each location can be moved with an environment variable, so that a run on a cluster or in CI
can write to shared or scratch storage without touching the code:

==================  ==========================================  ===============================
variable            what                                        default
==================  ==========================================  ===============================
``HRI_REPORTS_DIR``  executed notebooks, tables, figures         ``<project>/reports``
``HRI_CACHE_DIR``    generated data sets, registered archives   ``<project>/cache``
==================  ==========================================  ===============================

``<project>`` is the checkout that holds ``pyproject.toml`` beside the package (the editable
install that ``make venv`` makes). When the package is installed elsewhere (a wheel in
site-packages), ``<project>`` is the current working directory.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["cache_root", "notebooks_root", "project_root", "reports_root"]


def project_root() -> Path:
    """The project checkout, or the current directory when the package is not in one."""
    here = Path(__file__).resolve().parent.parent
    if (here / "pyproject.toml").is_file() and (here / "hri_workbench").is_dir():
        return here
    return Path.cwd()


def _from_env(variable: str, default: Path) -> Path:
    value = os.environ.get(variable, "").strip()
    return Path(value).expanduser().resolve() if value else default


def reports_root() -> Path:
    """The folder under which each notebook's reports go (``reports/<notebook>/``)."""
    return _from_env("HRI_REPORTS_DIR", project_root() / "reports")


def cache_root() -> Path:
    """The folder for generated data sets and registered real data (never committed)."""
    return _from_env("HRI_CACHE_DIR", project_root() / "cache")


def notebooks_root() -> Path:
    """The folder of the chapter notebooks (``notebooks/``)."""
    return project_root() / "notebooks"
