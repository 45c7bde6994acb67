"""On-disk cache of generated data sets: ``.npz`` files keyed by every parameter and the seed.

A generated data set is a mapping of names to numpy arrays. :func:`cached_arrays` looks for
``<cache>/<kind>/<kind>-<key>.npz``, where ``key`` hashes the JSON of the parameters (and the
generator's version, so that a change of the generator invalidates old files), and builds and
writes the file when it is missing. The parameters are stored inside the file and checked on
load; a file that cannot be read or does not match is reported (a :class:`CacheWarning` naming
the file and the reason) and regenerated. Files are written under a temporary name and renamed,
and read with ``allow_pickle=False``.
"""

from __future__ import annotations

import hashlib
import json
import warnings
import zipfile
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..io import write_atomic
from ..paths import cache_root

__all__ = ["CacheWarning", "cache_key", "cache_path", "cached_arrays"]

_PARAMS = "__params__"


class CacheWarning(UserWarning):
    """A cache file was unreadable or stale and is being regenerated."""


def _canonical(params: Mapping[str, Any]) -> str:
    try:
        return json.dumps(params, sort_keys=True, separators=(",", ":"), allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"cache parameters must be plain JSON data: {exc}") from exc


def cache_key(params: Mapping[str, Any]) -> str:
    """16 hex digits of the SHA-256 of the parameters' canonical JSON."""
    return hashlib.sha256(_canonical(params).encode()).hexdigest()[:16]


def cache_path(kind: str, params: Mapping[str, Any], root: Path | None = None) -> Path:
    """Where the data set ``kind`` with these parameters is cached."""
    if not kind.replace("_", "").replace("-", "").isalnum():
        raise ValueError(f"cache kind {kind!r} must be letters, digits, '_' or '-'")
    root = Path(root) if root is not None else cache_root()
    return root / kind / f"{kind}-{cache_key(params)}.npz"


def _read(path: Path, params_json: str) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as data:
        if _PARAMS not in data.files:
            raise ValueError("it holds no parameters")
        stored = str(data[_PARAMS])
        if stored != params_json:
            raise ValueError(f"its parameters {stored} differ from the requested {params_json}")
        return {name: data[name] for name in data.files if name != _PARAMS}


def cached_arrays(
    kind: str,
    params: Mapping[str, Any],
    build: Callable[[], Mapping[str, np.ndarray]],
    *,
    root: Path | None = None,
    use_cache: bool = True,
) -> dict[str, np.ndarray]:
    """Load the arrays of ``kind`` for ``params`` from the cache, or ``build`` and cache them.

    Parameters
    ----------
    kind : str
        Data-set family, e.g. ``"heads"``.
    params : mapping
        Every parameter the arrays depend on, seed and generator version included; plain JSON.
    build : callable
        Makes the arrays when they are not cached.
    root : path, optional
        Cache folder (default :func:`hri_workbench.paths.cache_root`).
    use_cache : bool
        False builds without reading or writing the cache.
    """
    params_json = _canonical(params)
    if not use_cache:
        return {k: np.asarray(v) for k, v in build().items()}
    path = cache_path(kind, params, root)
    if path.exists():
        try:
            return _read(path, params_json)
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
            warnings.warn(
                f"cache file {path} cannot be used ({type(exc).__name__}: {exc}); regenerating it",
                CacheWarning,
                stacklevel=2,
            )
    arrays = {k: np.asarray(v) for k, v in build().items()}
    if _PARAMS in arrays:
        raise ValueError(f"an array may not be called {_PARAMS!r}")

    def write(tmp: Path) -> None:
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays, **{_PARAMS: np.array(params_json)})

    write_atomic(path, write)
    return arrays
