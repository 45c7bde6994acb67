r"""Unpacking archives safely (DESIGN §8): never outside the target folder, nothing half-done.

``unpack(path, kind, dest)`` unpacks ``path`` into the folder ``dest``:

- ``"tar"`` (any compression :mod:`tarfile` reads): every member is first checked with
  :func:`tarfile.data_filter` (the ``filter="data"`` of :pep:`706`: no member or link target
  outside ``dest``, no device or FIFO; an absolute name, which that filter would make relative,
  is refused too) and only then is the archive extracted, with ``filter="data"`` again. A
  hostile archive extracts nothing.
- ``"zip"``: every member's name is checked before anything is written: no absolute path
  (``/x``, ``C:\\x``, ``\\\\host\\x``), no ``..`` component, nothing that resolves outside
  ``dest``, no symbolic link (zip stores them as members whose Unix mode is ``S_IFLNK``); then
  each member is copied out byte for byte (not through :meth:`zipfile.ZipFile.extract`, which
  silently renames bad names instead of refusing them).
- ``"none"``: the file is copied into ``dest`` under its own name.

pooch's ``Untar`` passes ``filter="data"`` only on Python 3.12 and later (pooch 1.9), and its
``Unzip`` relies on :mod:`zipfile`'s renaming; the workbench needs both refusals on 3.11, so it
unpacks with the standard library itself. The caller unpacks into a temporary folder and renames
it into place (:mod:`hri_workbench.data.registry`), so an interrupted unpack leaves nothing.
"""

from __future__ import annotations

import shutil
import stat
import tarfile
import zipfile
from pathlib import Path, PurePosixPath, PureWindowsPath

__all__ = ["UNPACK_KINDS", "UnsafeArchiveError", "check_tar", "check_zip", "unpack"]

#: The values of a manifest's ``unpack`` key.
UNPACK_KINDS = ("tar", "zip", "none")


class UnsafeArchiveError(ValueError):
    """An archive member that would land outside the target folder, or is a link or device."""


def check_tar(archive: tarfile.TarFile, dest: Path, source: Path) -> None:
    """Refuse the whole archive if any member fails :func:`tarfile.data_filter`."""
    dest = Path(dest)
    for member in archive.getmembers():
        # the data filter would strip the leading "/" and extract inside dest; an archive of a
        # data set has no such member, so it is refused outright
        if member.name.startswith(("/", "\\")) or PureWindowsPath(member.name).drive:
            raise UnsafeArchiveError(
                f"{source}: member {member.name!r} refused (an absolute path); nothing was unpacked"
            )
        try:
            tarfile.data_filter(member, str(dest))
        except tarfile.FilterError as exc:
            raise UnsafeArchiveError(
                f"{source}: member {member.name!r} refused ({type(exc).__name__}: {exc}); "
                "nothing was unpacked"
            ) from None


def _zip_name_problem(name: str) -> str | None:
    if not name:
        return "an empty name"
    if name.startswith(("/", "\\")) or PureWindowsPath(name).drive:
        return "an absolute path"
    parts = PurePosixPath(name.replace("\\", "/")).parts
    if ".." in parts:
        return "a '..' component (path traversal)"
    return None


def check_zip(archive: zipfile.ZipFile, dest: Path, source: Path) -> None:
    """Refuse the whole archive if any member is absolute, climbs out of ``dest`` or is a link."""
    root = Path(dest).resolve()
    for info in archive.infolist():
        problem = _zip_name_problem(info.filename)
        mode = info.external_attr >> 16
        if problem is None and stat.S_ISLNK(mode):
            problem = "a symbolic link"
        if problem is None and (stat.S_ISCHR(mode) or stat.S_ISBLK(mode) or stat.S_ISFIFO(mode)):
            problem = "a device or FIFO"
        if problem is None:
            target = (root / info.filename.replace("\\", "/")).resolve()
            if target != root and root not in target.parents:
                problem = "a path outside the target folder"
        if problem is not None:
            raise UnsafeArchiveError(
                f"{source}: member {info.filename!r} refused ({problem}); nothing was unpacked"
            )


def _copy_zip_member(archive: zipfile.ZipFile, info: zipfile.ZipInfo, target: Path) -> None:
    target.parent.mkdir(parents=True, exist_ok=True)
    with archive.open(info) as src, open(target, "wb") as out:
        shutil.copyfileobj(src, out, 1 << 20)


def unpack(path, kind: str, dest) -> Path:
    """Unpack the archive ``path`` of the given ``kind`` into the folder ``dest``.

    Parameters
    ----------
    path : str or Path
        The archive (its checksum already verified by the caller).
    kind : {"tar", "zip", "none"}
    dest : str or Path
        The target folder (created); nothing is written outside it.

    Returns
    -------
    Path
        ``dest``.

    Raises
    ------
    UnsafeArchiveError
        A member is absolute, climbs out of ``dest``, is a link pointing out (tar) or any link
        (zip), or a device; nothing is unpacked.
    ValueError
        ``kind`` is not one of :data:`UNPACK_KINDS`, or the file is not an archive of that kind.
    """
    path, dest = Path(path), Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    if kind == "tar":
        try:
            archive = tarfile.open(path)
        except tarfile.TarError as exc:
            raise ValueError(f"{path}: not a tar archive ({exc})") from None
        with archive:
            check_tar(archive, dest, path)
            archive.extractall(dest, filter="data")
    elif kind == "zip":
        try:
            archive = zipfile.ZipFile(path)
        except zipfile.BadZipFile as exc:
            raise ValueError(f"{path}: not a zip archive ({exc})") from None
        with archive:
            check_zip(archive, dest, path)
            root = dest.resolve()
            for info in archive.infolist():
                target = root / info.filename.replace("\\", "/")
                if info.is_dir():
                    target.mkdir(parents=True, exist_ok=True)
                else:
                    _copy_zip_member(archive, info, target)
    elif kind == "none":
        shutil.copyfile(path, dest / path.name)
    else:
        raise ValueError(f"unpack must be one of {UNPACK_KINDS}, got {kind!r}")
    return dest
