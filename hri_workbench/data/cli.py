"""``hri-workbench data list | info NAME | add NAME PATH | fetch NAME | verify NAME | remove NAME``.

The real data sets of :mod:`hri_workbench.data.registry`. Every action takes ``--root`` (default
``$HRI_DATA``, else the user's cache directory) and ``--manifests`` (default ``data_manifests/``).
Errors (a wrong checksum, an unsafe archive, a missing file, an unknown name) are printed on one
line and the command exits with status 2; ``verify`` exits with 1 when the data changed.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

__all__ = ["add_data_parser"]


def _registry(args):
    from .registry import Registry

    return Registry(args.root, args.manifests)


def _list(args) -> int:
    rows = _registry(args).list()
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    width = max([4, *(len(r["name"]) for r in rows)])
    print(f"{'name':<{width}}  {'registered':<10}  {'title':<40}  where")
    for r in rows:
        flag = "yes" if r["registered"] else "no"
        print(f"{r['name']:<{width}}  {flag:<10}  {r['title'][:40]:<40}  {r['where']}")
    return 0


def _info(args) -> int:
    print(json.dumps(_registry(args).info(args.name), indent=2))
    return 0


def _say(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _add(args) -> int:
    record = _registry(args).add(args.name, args.path, progress=_say)
    _report(record, args)
    return 0


def _report(record: dict, args) -> None:
    for f in record["files"]:
        how = "matches the manifest" if f["sha256_published"] else "recorded (no published hash)"
        print(f"{f['file']}: sha256 {f['sha256']} {how}")
    print(
        f"registered {record['name']!r}: {record['n_files']} files, "
        f"{record['n_bytes'] / 1e6:.1f} MB in {_registry(args).path(record['name'])}"
    )


def _fetch(args) -> int:
    record = _registry(args).fetch(args.name, progressbar=not args.quiet, timeout=args.timeout)
    _report(record, args)
    return 0


def _verify(args) -> int:
    result = _registry(args).verify(args.name)
    for what in result["checked"]:
        print(f"checked {what}")
    for problem in result["problems"]:
        print(f"PROBLEM: {problem}")
    print(f"{args.name}: {'ok' if result['ok'] else 'CHANGED'}")
    return 0 if result["ok"] else 1


def _remove(args) -> int:
    where = _registry(args).remove(args.name)
    print(f"removed {args.name!r} ({where})")
    return 0


def _guarded(func):
    def run(args) -> int:
        from .archives import UnsafeArchiveError
        from .registry import ChecksumError, ManifestError, NotRegisteredError

        try:
            return func(args)
        except (
            ChecksumError,
            UnsafeArchiveError,
            ManifestError,
            NotRegisteredError,
            FileNotFoundError,
            KeyError,
            ValueError,
            OSError,
        ) as exc:
            text = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
            print(f"hri-workbench data {args.action}: {text}", file=sys.stderr)
            return 2

    return run


def add_data_parser(sub) -> None:
    """Add the ``data`` command to the top-level subparsers."""
    data = sub.add_parser("data", help="register and check the thesis's real data sets")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument(
        "--root", type=Path, default=None, help="registry (default: $HRI_DATA or the user cache)"
    )
    common.add_argument(
        "--manifests", type=Path, default=None, help="manifests folder (default: data_manifests/)"
    )
    actions = data.add_subparsers(dest="action", required=True)

    p = actions.add_parser("list", parents=[common], help="every manifest, registered or not")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_guarded(_list))

    p = actions.add_parser("info", parents=[common], help="a data set's manifest and provenance")
    p.add_argument("name")
    p.set_defaults(func=_guarded(_info))

    p = actions.add_parser(
        "add", parents=[common], help="register a local archive (or the folder that holds it)"
    )
    p.add_argument("name")
    p.add_argument("path", type=Path)
    p.set_defaults(func=_guarded(_add))

    p = actions.add_parser(
        "fetch", parents=[common], help="download (manifests with a URL) and register"
    )
    p.add_argument("name")
    p.add_argument("--timeout", type=float, default=30.0, help="seconds to wait for the server")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_guarded(_fetch))

    p = actions.add_parser("verify", parents=[common], help="re-hash a registered data set")
    p.add_argument("name")
    p.set_defaults(func=_guarded(_verify))

    p = actions.add_parser("remove", parents=[common], help="unregister a data set")
    p.add_argument("name")
    p.set_defaults(func=_guarded(_remove))
