"""The ``hri-workbench`` command.

``hri-workbench run [NOTEBOOK ... | all] --profile P``
    Execute notebooks headlessly (:func:`hri_workbench.notebooks.execute`) and write
    ``reports/<notebook>/``. Prints one line per notebook — name, seconds, ``ok`` or ``failed`` —
    and, when any failed, exits with status 1 after naming each failing notebook's cell, its first
    line and the error.
``hri-workbench profiles``
    The profiles and the experiment sizes each one sets, as JSON.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from .notebooks import NotebookError, execute, resolve_notebooks
from .profiles import PROFILE_NAMES, profile

__all__ = ["main"]


def _run(args: argparse.Namespace) -> int:
    try:
        prof = profile(args.profile)
        paths = resolve_notebooks(args.notebooks, root=args.notebooks_dir)
    except (ValueError, FileNotFoundError) as exc:
        print(f"hri-workbench run: {exc}", file=sys.stderr)
        return 2
    width = max(len(p.stem) for p in paths)
    print(f"running {len(paths)} notebook(s) in profile {prof.name!r}", flush=True)
    failures: list[NotebookError] = []
    for path in paths:
        start = time.perf_counter()
        try:
            execute(path, profile=prof.name, timeout=args.timeout, out_dir=args.out)
            status = "ok"
        except NotebookError as exc:
            failures.append(exc)
            status = "failed"
        print(f"{path.stem:<{width}}  {time.perf_counter() - start:8.1f} s  {status}", flush=True)
    if failures:
        print(f"\n{len(failures)} of {len(paths)} notebook(s) failed:", file=sys.stderr)
        for exc in failures:
            print(f"  {exc}", file=sys.stderr)
        return 1
    return 0


def _profiles(args: argparse.Namespace) -> int:
    names = [args.name] if args.name else list(PROFILE_NAMES)
    print(json.dumps({n: profile(n).to_dict() for n in names}, indent=2))
    return 0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="hri-workbench", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)

    run = sub.add_parser("run", help="execute notebooks headlessly into reports/")
    run.add_argument(
        "notebooks",
        nargs="*",
        default=["all"],
        help="'all' (default), notebook paths, names (01_introduction) or prefixes (01)",
    )
    run.add_argument(
        "--profile",
        choices=PROFILE_NAMES,
        default=None,
        help="run profile (default: $HRI_PROFILE, else 'class')",
    )
    run.add_argument(
        "--timeout",
        type=int,
        default=None,
        help="seconds one cell may run (default: the profile's notebook timeout)",
    )
    run.add_argument("--out", type=Path, default=None, help="reports root (default: reports/)")
    run.add_argument(
        "--notebooks-dir",
        type=Path,
        default=None,
        help="where to look for notebook names (default: notebooks/)",
    )
    run.set_defaults(func=_run)

    profiles = sub.add_parser("profiles", help="show the profiles and their experiment sizes")
    profiles.add_argument("name", nargs="?", choices=PROFILE_NAMES)
    profiles.set_defaults(func=_profiles)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``hri-workbench`` console script; returns the exit status."""
    args = _parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
