"""The ``hri-workbench`` command.

``hri-workbench run [NOTEBOOK ... | all] --profile P [--force] [--timeout S]``
    Execute notebooks headlessly (:func:`hri_workbench.notebooks.execute`) and write
    ``reports/<notebook>/``, with a progress bar per notebook (cells done / total, elapsed, the
    section running). A notebook whose report already holds a finished run of the same notebook,
    package source and profile is skipped (``--force`` reruns it), so a rerun after a crash picks
    up where the last one stopped. Prints one line per notebook as it ends — name, seconds,
    ``ok`` / ``failed`` / ``skipped`` — then a summary table with where each report is; when any
    failed, exits with status 1 after naming each failing notebook's cell, its first line and the
    error.
``hri-workbench profiles``
    The profiles and the experiment sizes each one sets, as JSON.
``hri-workbench check-notebooks [PATH ...]``
    Fail (status 1), naming them, when notebooks hold stored outputs (default: every notebook
    under ``notebooks/``); ``make lint`` and the pre-commit hook run it.
``hri-workbench exercises solutions OUT_DIR``
    Write the exercise notebooks of ``notebooks/exercises/`` to ``OUT_DIR`` with the reference
    solutions filled in (:func:`hri_workbench.exercises.notebooks.write_solutions`), for teachers.
``hri-workbench study run GRID | status GRID | table NAME``
    The study engine (:mod:`hri_workbench.study.cli`): run a grid of (configuration, seed) runs
    into a SQLite store, locally or on a Dask cluster, resumable; its status; its tables.
``hri-workbench data list | info NAME | add NAME PATH | fetch NAME | verify NAME | remove NAME``
    The thesis's real data sets (:mod:`hri_workbench.data.cli`): their manifests, registering a
    local archive (checksum verified before anything is unpacked), downloading where a manifest
    has a public URL, re-hashing, unregistering. Registered data live under ``$HRI_DATA``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from .data.cli import add_data_parser
from .exercises.notebooks import write_solutions
from .notebooks import (
    NotebookError,
    execute,
    find_notebooks,
    resolve_notebooks,
    stored_outputs,
    up_to_date,
)
from .paths import reports_root
from .profiles import PROFILE_NAMES, profile
from .study.cli import add_study_parser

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
    rows = []
    for path in paths:
        start = time.perf_counter()
        seconds: float | None = None
        if not args.force and up_to_date(path, prof.name, args.out):
            status = "skipped"
        else:
            try:
                execute(
                    path, profile=prof.name, timeout=args.timeout, out_dir=args.out, progress=True
                )
                status = "ok"
            except NotebookError as exc:
                failures.append(exc)
                status = "failed"
            seconds = time.perf_counter() - start
        shown = "-" if seconds is None else f"{seconds:.1f}"
        print(f"{path.stem:<{width}}  {shown:>8} s  {status}", flush=True)
        rows.append((path.stem, seconds, status))
    _summary(rows, args.out, width)
    if failures:
        print(f"\n{len(failures)} of {len(paths)} notebook(s) failed:", file=sys.stderr)
        for exc in failures:
            print(f"  {exc}", file=sys.stderr)
        return 1
    return 0


def _summary(rows, out_dir, width: int) -> None:
    """The table printed after a run: notebook, seconds, status, where its report is."""
    root = Path(out_dir).resolve() if out_dir is not None else reports_root()
    try:
        root = root.relative_to(Path.cwd())
    except ValueError:
        pass
    print(f"\n{'notebook':<{width}}  {'seconds':>8}  {'status':<8} report")
    for name, seconds, status in rows:
        shown = "-" if seconds is None else f"{seconds:.1f}"
        note = "  (up to date; --force reruns it)" if status == "skipped" else ""
        print(f"{name:<{width}}  {shown:>8}  {status:<8} {root / name / (name + '.html')}{note}")
    ran = [s for _, s, _ in rows if s is not None]
    if ran:
        print(f"{'total':<{width}}  {sum(ran):8.1f}")


def _profiles(args: argparse.Namespace) -> int:
    names = [args.name] if args.name else list(PROFILE_NAMES)
    print(json.dumps({n: profile(n).to_dict() for n in names}, indent=2))
    return 0


def _check_notebooks(args: argparse.Namespace) -> int:
    paths = args.paths or find_notebooks()
    dirty = {}
    for path in paths:
        try:
            cells = stored_outputs(path)
        except (OSError, ValueError) as exc:
            print(f"hri-workbench check-notebooks: {exc}", file=sys.stderr)
            return 2
        if cells:
            dirty[path] = cells
    for path, cells in dirty.items():
        print(f"{path}: stored outputs in code cells {cells}; clear them before committing")
    return 1 if dirty else 0


def _exercise_solutions(args: argparse.Namespace) -> int:
    try:
        written = write_solutions(args.out_dir, root=args.exercises_dir)
    except (FileNotFoundError, ValueError, OSError) as exc:
        print(f"hri-workbench exercises solutions: {exc}", file=sys.stderr)
        return 2
    for path in written:
        print(path)
    print(f"{len(written)} exercise notebook(s) with the reference solutions in {args.out_dir}")
    return 0


def _add_exercises_parser(sub) -> None:
    exercises = sub.add_parser("exercises", help="the classroom exercises (for teachers)")
    actions = exercises.add_subparsers(dest="action", required=True)
    solutions = actions.add_parser(
        "solutions", help="write the exercise notebooks with the reference solutions filled in"
    )
    solutions.add_argument("out_dir", type=Path, metavar="OUT_DIR", help="where to write them")
    solutions.add_argument(
        "--exercises-dir",
        type=Path,
        default=None,
        help="where the exercise notebooks are (default: notebooks/exercises/)",
    )
    solutions.set_defaults(func=_exercise_solutions)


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
        help="seconds a whole notebook may run (default: 300 in ci, no deadline in class and full)",
    )
    run.add_argument(
        "--force",
        action="store_true",
        help="rerun notebooks whose report is already up to date (default: skip them)",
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

    check = sub.add_parser("check-notebooks", help="fail on notebooks with stored outputs")
    check.add_argument("paths", nargs="*", type=Path, help="notebooks (default: notebooks/)")
    check.set_defaults(func=_check_notebooks)

    _add_exercises_parser(sub)
    add_study_parser(sub)
    add_data_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``hri-workbench`` console script; returns the exit status."""
    args = _parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
