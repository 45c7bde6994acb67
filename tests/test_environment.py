"""The installed environment is the one environment.lock describes (README, "The lock")."""

from __future__ import annotations

import re
from importlib import metadata
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.specifiers import SpecifierSet
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
LOCK = ROOT / "environment.lock"
# A CUDA build of torch (README, "GPU") brings its runtime libraries as packages of their own.
CUDA_RUNTIME = re.compile(r"^(nvidia-.*|triton|cuda-.*)$")
REQUIRED = [
    "jupyterlab",
    "ipywidgets",
    "ipykernel",
    "nbclient",
    "nbformat",
    "nbconvert",
    "torch",
    "numpy",
    "scipy",
    "matplotlib",
    "meshcat",
    "pybullet",
    "statsmodels",
    "scikit-learn",
    "scikit-image",
    "gymnasium",
    "pandas",
    "tqdm",
    "pooch",
    "dask",
    "distributed",
    "pytest",
    "ruff",
]


def read_lock(path: Path = LOCK) -> dict[str, str]:
    pins: dict[str, str] = {}
    for lineno, raw in enumerate(path.read_text().splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line or line.startswith("-"):
            continue
        match = re.fullmatch(r"([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;]+)", line)
        assert match, f"{path.name}:{lineno}: {raw!r} is not pinned as name==version"
        name = canonicalize_name(match.group(1))
        assert name not in pins, f"{path.name}:{lineno}: {name} is pinned twice"
        pins[name] = match.group(2)
    return pins


def installed() -> dict[str, str]:
    return {canonicalize_name(d.metadata["Name"]): d.version for d in metadata.distributions()}


def test_lock_pins_every_required_package():
    pins = read_lock()
    missing = [p for p in REQUIRED if canonicalize_name(p) not in pins]
    assert not missing, f"environment.lock lacks {missing}"
    assert pins["torch"].startswith("2.13.0"), f"torch is pinned to {pins['torch']}, not 2.13.0"


def test_lock_covers_requirements_in():
    pins = read_lock()
    for raw in (ROOT / "requirements.in").read_text().splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        req = Requirement(line)
        name = canonicalize_name(req.name)
        assert name in pins, f"requirements.in asks for {req.name}, which environment.lock lacks"
        assert req.specifier.contains(pins[name], prereleases=True), (
            f"environment.lock pins {name}=={pins[name]}, outside requirements.in's {req.specifier}"
        )


def test_installed_versions_equal_the_lock():
    pins, have = read_lock(), installed()
    wrong = {
        name: (version, have.get(name))
        for name, version in pins.items()
        if name not in have
        or not SpecifierSet(f"=={version}").contains(have[name], prereleases=True)
    }
    assert not wrong, (
        "installed packages differ from environment.lock (name: (locked, installed)); "
        f"run `make venv`: {wrong}"
    )


def test_nothing_installed_outside_the_lock():
    pins, have = read_lock(), installed()
    extra = sorted(
        name
        for name in have
        if name not in pins and name != "hri-workbench" and not CUDA_RUNTIME.match(name)
    )
    assert not extra, f"installed but not in environment.lock: {extra}; run `make lock`"


@pytest.mark.parametrize(
    "text, message",
    [("numpy>=2\n", "not pinned"), ("numpy==2.0\nnumpy==2.1\n", "pinned twice")],
)
def test_lock_reader_rejects_bad_lines(tmp_path, text, message):
    bad = tmp_path / "environment.lock"
    bad.write_text(text)
    with pytest.raises(AssertionError, match=message):
        read_lock(bad)


def test_venv_build_does_nothing_when_the_lock_is_unchanged():
    import subprocess
    import sys

    venv = Path(sys.prefix)
    if not (venv / ".lock.sha256").is_file():
        pytest.skip("not running in a virtual environment built by `make venv`")
    done = subprocess.run(
        ["bash", str(ROOT / "tools" / "venv.sh")],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env={**__import__("os").environ, "VENV": str(venv)},
        timeout=60,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines() == [f"{venv} matches environment.lock"]
