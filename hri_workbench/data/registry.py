"""Real data sets: their manifests (``data_manifests/*.toml``) and the registry under ``$HRI_DATA``.

The thesis's data sets are not redistributable (DESIGN §4): a user obtains an archive from the
data set's home page and registers it here (``hri-workbench data add NAME PATH``), or, where the
manifest carries a public URL, fetches it on a machine with internet (``data fetch NAME``).

Manifests
    One TOML file per data set, read with :mod:`tomllib` and validated by
    :func:`read_manifest` (an unknown or missing key, or a value of the wrong type, raises
    :class:`ManifestError` naming the manifest file and the key). The format is documented in
    ``data_manifests/README.md``.
Registry
    ``$HRI_DATA`` (default :func:`platformdirs.user_cache_dir` ``("hri-workbench")``), never the
    repository. A registered set is the folder ``<root>/<name>/`` holding ``data/`` (the
    unpacked files, what the loader reads) and ``provenance.json`` (where each file came from,
    its sha256, whether the manifest published that hash, when and by which workbench version
    it was registered, and a digest of the unpacked tree that ``data verify`` recomputes).
Safety (DESIGN §8)
    Every file's sha256 (:func:`pooch.file_hash`) is checked against the manifest before
    anything is unpacked, and a mismatch raises :class:`ChecksumError` with both hashes. Where
    the manifest has no published hash (``sha256_known = false``) the user's hash is recorded at
    registration and ``data verify`` checks against it later. Archives are unpacked by
    :mod:`hri_workbench.data.archives` (tar ``filter="data"``, zip members checked) into a
    temporary folder beside the target, which is renamed into place only when everything is in;
    a failure at any point removes it, so nothing is ever half-registered. Downloads go through
    :func:`pooch.retrieve` (temporary name, hash checked, then rename) with a downloader that
    resumes an interrupted transfer from its ``.part`` file (HTTP ``Range``).
"""

from __future__ import annotations

import hashlib
import importlib
import json
import os
import re
import shutil
import sys
import tomllib
import uuid
from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from ..io import write_atomic
from ..paths import project_root
from .archives import UNPACK_KINDS, unpack

__all__ = [
    "ChecksumError",
    "DataFile",
    "Manifest",
    "ManifestError",
    "NotRegisteredError",
    "Registry",
    "ResumableHTTPDownloader",
    "data_root",
    "file_sha256",
    "manifests_root",
    "read_manifest",
    "read_manifests",
    "registry",
]

PROVENANCE = "provenance.json"
_HEX64 = re.compile(r"^[0-9a-f]{64}$")
_NAME = re.compile(r"^[a-z][a-z0-9_]*$")
_LOADER = re.compile(r"^[A-Za-z_][\w.]*:[A-Za-z_]\w*$")


class ManifestError(ValueError):
    """A manifest that does not follow the format (the message names the file and the key)."""


class ChecksumError(ValueError):
    """A file whose sha256 differs from the expected one (the message gives both)."""


class NotRegisteredError(LookupError):
    """A data set that has a manifest but is not registered under ``$HRI_DATA``."""


def manifests_root() -> Path:
    """The folder of the manifests: ``$HRI_MANIFESTS``, else ``<project>/data_manifests``."""
    value = os.environ.get("HRI_MANIFESTS", "").strip()
    return Path(value).expanduser().resolve() if value else project_root() / "data_manifests"


def data_root() -> Path:
    """Where registered data sets live: ``$HRI_DATA``, else the user's cache directory."""
    value = os.environ.get("HRI_DATA", "").strip()
    if value:
        return Path(value).expanduser().resolve()
    import platformdirs

    return Path(platformdirs.user_cache_dir("hri-workbench"))


def file_sha256(path) -> str:
    """The sha256 of a file, hex (:func:`pooch.file_hash`)."""
    import pooch

    return pooch.file_hash(str(path), alg="sha256")


# ---------------------------------------------------------------------------------------------
# manifests

_TOP_REQUIRED = {
    "name": str,
    "title": str,
    "homepage": str,
    "licence": str,
    "redistributable": bool,
    "citation": str,
    "loader": str,
    "layout": str,
    "files": list,
}
_TOP_OPTIONAL = {
    "thesis_sections": list,
    "used_by": list,
    "synthetic": str,
    "notes": str,
}
_FILE_REQUIRED = {"path": str, "sha256": str, "unpack": str}
_FILE_OPTIONAL = {"sha256_known": bool, "url": str, "optional": bool}
_TYPE_NAMES = {str: "a string", bool: "true or false", list: "a list"}


@dataclass(frozen=True)
class DataFile:
    """One ``[[files]]`` entry of a manifest.

    Attributes
    ----------
    path : str
        The file's name as the user has it (an archive, or a plain file).
    sha256 : str
        Its published sha256 (hex), or a placeholder when ``sha256_known`` is false.
    unpack : {"tar", "zip", "none"}
    sha256_known : bool
        Whether ``sha256`` is published; when false the hash is recorded at registration.
    url : str or None
        A public direct URL, for ``data fetch``.
    optional : bool
        The data set can be registered without it.
    """

    path: str
    sha256: str
    unpack: str
    sha256_known: bool = True
    url: str | None = None
    optional: bool = False


@dataclass(frozen=True)
class Manifest:
    """A data set's manifest (see ``data_manifests/README.md`` for every key)."""

    name: str
    title: str
    homepage: str
    licence: str
    redistributable: bool
    citation: str
    loader: str
    layout: str
    files: tuple[DataFile, ...]
    source: Path
    thesis_sections: tuple[str, ...] = ()
    used_by: tuple[str, ...] = ()
    synthetic: str | None = None
    notes: str | None = None
    raw_sha256: str = field(default="", repr=False)

    @property
    def loader_module(self) -> str:
        """The module part of ``loader``."""
        return self.loader.split(":", 1)[0]

    def load_function(self) -> Callable[..., Any]:
        """Import the loader (``module:function``)."""
        module, func = self.loader.split(":", 1)
        return getattr(importlib.import_module(module), func)

    def file(self, name: str) -> DataFile:
        """The ``[[files]]`` entry named ``name`` (KeyError when there is none)."""
        for f in self.files:
            if f.path == name:
                return f
        raise KeyError(name)


def _check_keys(table: dict, required: dict, optional: dict, where: str) -> None:
    for key in table:
        if key not in required and key not in optional:
            known = ", ".join([*required, *optional])
            raise ManifestError(f"{where}: unknown key {key!r} (known keys: {known})")
    for key in required:
        if key not in table:
            raise ManifestError(f"{where}: missing key {key!r}")
    for key, value in table.items():
        want = required.get(key) or optional[key]
        if not isinstance(value, want):
            raise ManifestError(
                f"{where}: key {key!r} must be {_TYPE_NAMES[want]}, got {type(value).__name__}"
            )


def _read_file_entry(entry, fwhere: str) -> DataFile:
    if not isinstance(entry, dict):
        raise ManifestError(f"{fwhere}: must be a table")
    _check_keys(entry, _FILE_REQUIRED, _FILE_OPTIONAL, fwhere)
    if entry["unpack"] not in UNPACK_KINDS:
        raise ManifestError(
            f"{fwhere}: key 'unpack' must be one of {UNPACK_KINDS}, got {entry['unpack']!r}"
        )
    known = entry.get("sha256_known", True)
    if known and not _HEX64.match(entry["sha256"]):
        raise ManifestError(
            f"{fwhere}: key 'sha256' must be 64 lower-case hex digits, got "
            f"{entry['sha256']!r} (set sha256_known = false where no hash is published)"
        )
    if "/" in entry["path"] or "\\" in entry["path"] or entry["path"] in ("", ".", ".."):
        raise ManifestError(f"{fwhere}: key 'path' must be a bare file name, got {entry['path']!r}")
    return DataFile(
        path=entry["path"],
        sha256=entry["sha256"],
        unpack=entry["unpack"],
        sha256_known=known,
        url=entry.get("url"),
        optional=entry.get("optional", False),
    )


def read_manifest(path) -> Manifest:
    """Read and validate one manifest.

    Parameters
    ----------
    path : str or Path
        A ``.toml`` file.

    Returns
    -------
    Manifest

    Raises
    ------
    ManifestError
        Not TOML, an unknown or missing key, a value of the wrong type, a name that differs
        from the file's stem, a bad loader, a bad ``unpack`` or a malformed published sha256;
        the message names the manifest and the key.
    FileNotFoundError
        No such file.
    """
    path = Path(path)
    raw = path.read_bytes()
    try:
        table = tomllib.loads(raw.decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ManifestError(f"{path}: not a valid TOML file ({exc})") from None
    where = str(path)
    _check_keys(table, _TOP_REQUIRED, _TOP_OPTIONAL, where)
    if not _NAME.match(table["name"]):
        raise ManifestError(
            f"{where}: key 'name' must be lower-case [a-z0-9_], got {table['name']!r}"
        )
    if table["name"] != path.stem:
        raise ManifestError(
            f"{where}: key 'name' is {table['name']!r} but the file is {path.name!r} "
            f"(a manifest is named <name>.toml)"
        )
    if not _LOADER.match(table["loader"]):
        raise ManifestError(
            f"{where}: key 'loader' must be 'module:function', got {table['loader']!r}"
        )
    for key in ("thesis_sections", "used_by"):
        if key in table and not all(isinstance(v, str) for v in table[key]):
            raise ManifestError(f"{where}: key {key!r} must be a list of strings")
    if not table["files"]:
        raise ManifestError(f"{where}: key 'files' is empty (at least one [[files]] entry)")
    files = [
        _read_file_entry(entry, f"{where}: [[files]] entry {i + 1}")
        for i, entry in enumerate(table["files"])
    ]
    names = [f.path for f in files]
    if len(set(names)) != len(names):
        raise ManifestError(f"{where}: key 'files' names a file twice")
    return Manifest(
        name=table["name"],
        title=table["title"],
        homepage=table["homepage"],
        licence=table["licence"],
        redistributable=table["redistributable"],
        citation=table["citation"],
        loader=table["loader"],
        layout=table["layout"],
        files=tuple(files),
        source=path,
        thesis_sections=tuple(table.get("thesis_sections", ())),
        used_by=tuple(table.get("used_by", ())),
        synthetic=table.get("synthetic"),
        notes=table.get("notes"),
        raw_sha256=hashlib.sha256(raw).hexdigest(),
    )


def read_manifests(root=None) -> dict[str, Manifest]:
    """Every manifest of ``root`` (default :func:`manifests_root`), by name, sorted."""
    root = Path(root) if root is not None else manifests_root()
    if not root.is_dir():
        raise FileNotFoundError(f"{root}: no manifests folder (data_manifests/*.toml)")
    return {m.name: m for m in (read_manifest(p) for p in sorted(root.glob("*.toml")))}


# ---------------------------------------------------------------------------------------------
# downloading


class ResumableHTTPDownloader:
    """A pooch downloader that resumes an interrupted transfer (HTTP ``Range``).

    The bytes arrive in ``<partial_dir>/<file>.part``; when a transfer breaks (the connection
    drops mid-body), the part stays and the next call asks the server for the rest. When the
    body is complete the part is moved to the ``output_file`` pooch gives, and pooch checks the
    hash before renaming it into place. A server that ignores ``Range`` (status 200) sends the
    whole file again, which then replaces the part.

    Parameters
    ----------
    partial_dir : Path
    timeout : float
        Seconds to wait for the server (connect and between bytes).
    chunk_size : int
    """

    def __init__(self, partial_dir, timeout: float = 30.0, chunk_size: int = 1 << 20):
        self.partial_dir = Path(partial_dir)
        self.timeout = timeout
        self.chunk_size = chunk_size

    def __call__(self, url: str, output_file, pooch_obj=None, check_only: bool = False):
        """Download ``url`` to ``output_file`` (the call pooch makes)."""
        import requests

        if check_only:
            return requests.head(url, timeout=self.timeout, allow_redirects=True).ok
        self.partial_dir.mkdir(parents=True, exist_ok=True)
        part = self.partial_dir / (_url_name(url) + ".part")
        have = part.stat().st_size if part.is_file() else 0
        headers = {"Range": f"bytes={have}-"} if have else {}
        with requests.get(url, headers=headers, stream=True, timeout=self.timeout) as response:
            if response.status_code == 416:  # the part is already the whole file
                response.close()
            else:
                response.raise_for_status()
                resumed = have and response.status_code == 206
                expected = response.headers.get("Content-Length")
                got = 0
                with open(part, "ab" if resumed else "wb") as out:
                    # read1 hands over what has arrived, so the bytes before a dropped
                    # connection are on disk when the read of the missing rest fails
                    while chunk := response.raw.read1(self.chunk_size, decode_content=True):
                        out.write(chunk)
                        got += len(chunk)
                if expected is not None and got < int(expected):
                    raise OSError(
                        f"{url}: transfer interrupted after {got} of {expected} bytes; the part "
                        f"is kept in {part} and the next fetch resumes it"
                    )
        shutil.move(str(part), str(output_file))


def _url_name(url: str) -> str:
    name = url.rstrip("/").rsplit("/", 1)[-1].split("?", 1)[0]
    return re.sub(r"[^A-Za-z0-9._-]", "_", name) or "download"


# ---------------------------------------------------------------------------------------------
# the registry


def _tree_digest(folder: Path) -> tuple[str, int, int]:
    """sha256 over the sorted (relative path, sha256) of every file; (digest, files, bytes)."""
    h = hashlib.sha256()
    n = size = 0
    for path in sorted(p for p in folder.rglob("*") if p.is_file() or p.is_symlink()):
        rel = path.relative_to(folder).as_posix()
        if path.is_symlink():
            raise ChecksumError(f"{path}: a symbolic link inside a registered data set")
        h.update(rel.encode() + b"\0" + file_sha256(path).encode() + b"\n")
        n += 1
        size += path.stat().st_size
    return h.hexdigest(), n, size


def _copy_folder(src: Path, dest: Path) -> None:
    """Copy a folder, refusing any symbolic link (a data folder has none)."""
    for path in src.rglob("*"):
        if path.is_symlink():
            raise ValueError(f"{path}: a symbolic link in the data folder; copy the real files")
    shutil.copytree(src, dest, dirs_exist_ok=True)


class Registry:
    """The registered data sets under ``root`` and the manifests that describe them.

    Parameters
    ----------
    root : str or Path, optional
        Default :func:`data_root` (``$HRI_DATA`` or the user's cache directory).
    manifests : str or Path or dict of Manifest, optional
        A manifests folder, or the manifests themselves; default :func:`manifests_root`.
    """

    def __init__(self, root=None, manifests=None):
        self.root = Path(root) if root is not None else data_root()
        if isinstance(manifests, dict):
            self._manifests = dict(manifests)
        else:
            self._manifests = read_manifests(manifests)

    # -- reading ------------------------------------------------------------------------------
    @property
    def manifests(self) -> dict[str, Manifest]:
        """Every manifest, by name."""
        return dict(self._manifests)

    def manifest(self, name: str) -> Manifest:
        """The manifest of ``name``; KeyError naming the known ones."""
        try:
            return self._manifests[name]
        except KeyError:
            known = ", ".join(self._manifests) or "none"
            raise KeyError(f"no manifest named {name!r} (known: {known})") from None

    def folder(self, name: str) -> Path:
        """Where ``name`` is (or would be) registered: ``<root>/<name>``."""
        self.manifest(name)
        return self.root / name

    def is_registered(self, name: str) -> bool:
        """Whether ``name`` has a provenance record under the root."""
        return (self.folder(name) / PROVENANCE).is_file()

    def provenance(self, name: str) -> dict:
        """The provenance record of a registered set."""
        file = self.folder(name) / PROVENANCE
        if not file.is_file():
            raise NotRegisteredError(self._not_registered(name))
        return json.loads(file.read_text(encoding="utf-8"))

    def path(self, name: str) -> Path:
        """The unpacked files of a registered set (what its loader reads)."""
        self.provenance(name)
        return self.folder(name) / "data"

    def load(self, name: str, **kwargs):
        """Call the manifest's loader on the registered files."""
        return self.manifest(name).load_function()(self.path(name), **kwargs)

    def list(self) -> list[dict]:
        """One row per manifest: name, title, registered, where."""
        return [
            {
                "name": m.name,
                "title": m.title,
                "registered": self.is_registered(m.name),
                "where": str(self.folder(m.name)),
            }
            for m in self._manifests.values()
        ]

    def info(self, name: str) -> dict:
        """The manifest's fields, and the provenance record when registered."""
        m = self.manifest(name)
        out = {
            "name": m.name,
            "title": m.title,
            "homepage": m.homepage,
            "licence": m.licence,
            "redistributable": m.redistributable,
            "citation": m.citation,
            "loader": m.loader,
            "layout": m.layout,
            "thesis_sections": list(m.thesis_sections),
            "used_by": list(m.used_by),
            "synthetic": m.synthetic,
            "manifest": str(m.source),
            "files": [f.__dict__.copy() for f in m.files],
            "registered": self.is_registered(name),
            "where": str(self.folder(name)),
        }
        if out["registered"]:
            out["provenance"] = self.provenance(name)
        return out

    def _not_registered(self, name: str) -> str:
        m = self.manifest(name)
        return (
            f"data set {name!r} is not registered under {self.root} (looked for "
            f"{self.root / name / PROVENANCE}); get it from {m.homepage} and run "
            f"`hri-workbench data add {name} PATH`"
        )

    # -- registering --------------------------------------------------------------------------
    def _sources(self, m: Manifest, path: Path) -> tuple[list[tuple[DataFile, Path]], Path | None]:
        """Match ``path`` to the manifest's files: (file entry, local file) pairs, or a folder."""
        if path.is_file():
            if len(m.files) == 1:
                return [(m.files[0], path)], None
            try:
                return [(m.file(path.name), path)], None
            except KeyError:
                names = ", ".join(f.path for f in m.files)
                raise FileNotFoundError(
                    f"{path}: not one of the files of {m.name!r} ({names}); pass the folder that "
                    "holds them"
                ) from None
        if path.is_dir():
            found = [(f, path / f.path) for f in m.files if (path / f.path).is_file()]
            if found:
                missing = [
                    f.path for f in m.files if not f.optional and not (path / f.path).is_file()
                ]
                if missing:
                    raise FileNotFoundError(
                        f"{path}: holds some of the files of {m.name!r} but not {missing}"
                    )
                return found, None
            return [], path  # an already unpacked data folder
        raise FileNotFoundError(f"{path}: no such file or folder")

    def add(self, name: str, path, *, progress: Callable[[str], None] | None = None) -> dict:
        """Register a local archive, the folder holding the manifest's files, or an unpacked folder.

        Each file is hashed and checked against the manifest's published sha256 before
        anything is unpacked; the files are unpacked into a temporary folder, the provenance
        record written, and the folder renamed to ``<root>/<name>`` (replacing an earlier
        registration only then).

        Returns
        -------
        dict
            The provenance record.

        Raises
        ------
        ChecksumError
            A file's sha256 differs from the published one (both are in the message).
        UnsafeArchiveError
            From :func:`hri_workbench.data.archives.unpack`.
        FileNotFoundError
            ``path`` is missing, or a folder lacking some of the files.
        """
        say = progress or (lambda _msg: None)
        m = self.manifest(name)
        path = Path(path).expanduser().resolve()
        sources, folder = self._sources(m, path)
        records = []
        for entry, local in sources:  # every checksum first, before anything is unpacked
            say(f"hashing {local}")
            digest = file_sha256(local)
            if entry.sha256_known and digest != entry.sha256:
                raise ChecksumError(
                    f"{local}: sha256 {digest} does not match the sha256 {entry.sha256} that "
                    f"{m.source.name} publishes for {entry.path}; nothing was registered"
                )
            records.append(
                {
                    "file": entry.path,
                    "source": str(local),
                    "sha256": digest,
                    "sha256_published": entry.sha256_known,
                    "size": local.stat().st_size,
                    "unpack": entry.unpack,
                }
            )
        self.root.mkdir(parents=True, exist_ok=True)
        stage = self.root / f".{name}.{uuid.uuid4().hex[:8]}.tmp"
        try:
            data = stage / "data"
            data.mkdir(parents=True)
            if folder is not None:
                say(f"copying {folder}")
                _copy_folder(folder, data)
            for entry, local in sources:
                say(f"unpacking {local.name}")
                unpack(local, entry.unpack, data)
            say("hashing the unpacked files")
            tree, n_files, n_bytes = _tree_digest(data)
            record = {
                "name": name,
                "title": m.title,
                "manifest": str(m.source),
                "manifest_sha256": m.raw_sha256,
                "registered_at": datetime.now(UTC).isoformat(timespec="seconds"),
                "workbench_version": _version(),
                "python": sys.version.split()[0],
                "added_from": str(path),
                "files": records,
                "folder": None if folder is None else str(folder),
                "tree_sha256": tree,
                "n_files": n_files,
                "n_bytes": n_bytes,
            }
            write_atomic(
                stage / PROVENANCE,
                lambda tmp: tmp.write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8"),
            )
            self._install(stage, self.root / name)
        finally:
            if stage.exists():
                shutil.rmtree(stage, ignore_errors=True)
        return record

    def _install(self, stage: Path, target: Path) -> None:
        old = None
        if target.exists():
            old = target.with_name(f".{target.name}.{uuid.uuid4().hex[:8]}.old")
            os.replace(target, old)
        try:
            os.replace(stage, target)
        except BaseException:
            if old is not None:
                os.replace(old, target)
            raise
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)

    def fetch(self, name: str, *, progressbar: bool = False, timeout: float = 30.0) -> dict:
        """Download the manifest's files that have a URL (pooch) and register them.

        The downloads go to ``<root>/.downloads/``: pooch checks each against the published
        sha256 (a mismatch raises :class:`ChecksumError` with both hashes and removes the
        file); an interrupted transfer keeps its ``.part`` and the next ``fetch`` resumes it.
        Files without a published hash are downloaded and their hash recorded at registration.
        """
        import pooch

        m = self.manifest(name)
        with_url = [f for f in m.files if f.url]
        if not with_url:
            raise ValueError(
                f"{m.source.name}: no file of {name!r} has a public URL; get it from "
                f"{m.homepage} and run `hri-workbench data add {name} PATH`"
            )
        missing = [f.path for f in m.files if not f.url and not f.optional]
        if missing:
            raise ValueError(
                f"{m.source.name}: {missing} of {name!r} have no public URL; get them from "
                f"{m.homepage} and run `hri-workbench data add {name} FOLDER`"
            )
        downloads = self.root / ".downloads" / name
        downloader = ResumableHTTPDownloader(downloads / ".partial", timeout=timeout)
        for f in with_url:
            try:
                pooch.retrieve(
                    f.url,
                    known_hash=f"sha256:{f.sha256}" if f.sha256_known else None,
                    fname=f.path,
                    path=downloads,
                    downloader=downloader,
                    progressbar=progressbar,
                )
            except ValueError as exc:
                if "hash" in str(exc).lower():
                    raise ChecksumError(
                        f"{f.url}: {exc}; the download was removed and nothing was registered"
                    ) from None
                raise
        if len(m.files) == 1:
            record = self.add(name, downloads / m.files[0].path)
        else:
            record = self.add(name, downloads)
        for f in with_url:
            (downloads / f.path).unlink(missing_ok=True)
        return record

    def verify(self, name: str) -> dict:
        """Re-hash a registered set and compare with its provenance record.

        The unpacked tree's digest is recomputed and, where the original files are still
        there, their sha256; both are compared with the record (and with the manifest's
        published hashes).

        Returns
        -------
        dict
            ``{"ok": bool, "problems": [str, ...], "checked": [str, ...]}``.
        """
        m = self.manifest(name)
        record = self.provenance(name)
        problems, checked = [], []
        tree, n_files, _ = _tree_digest(self.folder(name) / "data")
        checked.append(f"unpacked tree ({n_files} files)")
        if tree != record["tree_sha256"]:
            problems.append(
                f"the unpacked files changed: tree sha256 {tree}, recorded {record['tree_sha256']}"
            )
        for rec in record["files"]:
            try:
                entry = m.file(rec["file"])
            except KeyError:
                entry = None
            if entry is not None and entry.sha256_known and rec["sha256"] != entry.sha256:
                problems.append(
                    f"{rec['file']}: registered with sha256 {rec['sha256']}, the manifest now "
                    f"publishes {entry.sha256}"
                )
            src = Path(rec["source"])
            if src.is_file():
                digest = file_sha256(src)
                checked.append(str(src))
                if digest != rec["sha256"]:
                    problems.append(
                        f"{src}: sha256 {digest} differs from the recorded {rec['sha256']}"
                    )
        return {"ok": not problems, "problems": problems, "checked": checked}

    def remove(self, name: str) -> Path:
        """Unregister ``name``: its folder is renamed away, then deleted."""
        target = self.folder(name)
        if not target.exists():
            raise NotRegisteredError(self._not_registered(name))
        trash = target.with_name(f".{name}.{uuid.uuid4().hex[:8]}.removed")
        os.replace(target, trash)
        shutil.rmtree(trash, ignore_errors=True)
        return target


def _version() -> str:
    from .. import __version__

    return __version__


def registry(root=None, manifests=None) -> Registry:
    """The registry (default: ``$HRI_DATA`` and ``data_manifests/``)."""
    return Registry(root, manifests)
