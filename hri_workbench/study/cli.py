"""``hri-workbench study``: run a grid, show its status, build a table from the store.

``hri-workbench study run GRID [--profile P] [--store PATH] [--scheduler ADDR] [--workers N]
[--retry-failed] [--allow-changed]``
    Run every run of GRID (a grid file, or the name of a grid shipped with the package) not yet
    in the store (default ``reports/study.sqlite``), locally or on the Dask cluster at ADDR
    (``tcp://HOST:PORT``). A finished grid: says there is nothing left to do, exits 0 at once.
``hri-workbench study status GRID [--store PATH]``
    Done / total, the runs in flight, the failed runs with their error, and an ETA.
``hri-workbench study table NAME [--store PATH] [--out DIR]``
    Build the registered table NAME from the store, print it, and write it as CSV/JSON/LaTeX
    (:func:`hri_workbench.reports.save_table`) into ``reports/study/`` or DIR.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from ..paths import reports_root
from ..profiles import PROFILE_NAMES

# The engine (pandas, the store, the runner) loads in the study commands' handlers only, so that
# the other ``hri-workbench`` commands do not pay for it.

__all__ = ["add_study_parser", "default_store"]


def default_store() -> Path:
    """``reports/study.sqlite`` (under ``HRI_REPORTS_DIR`` when set)."""
    return reports_root() / "study.sqlite"


def _fail(exc: Exception) -> int:
    print(f"hri-workbench study: {exc}", file=sys.stderr)
    return 2


def _duration(seconds: float | None) -> str:
    if seconds is None:
        return "unknown (no run finished yet)"
    minutes, secs = divmod(round(seconds), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}"


def _run(args: argparse.Namespace) -> int:
    from .grid import GridError, load_grid  # local: see the note at the top
    from .runner import WorkersLost, run
    from .store import Store, StoreError

    try:
        grid = load_grid(args.grid)
        summary = run(
            grid,
            Store(args.store or default_store()),
            scheduler=args.scheduler,
            workers=args.workers,
            profile_name=args.profile,
            retry_failed=args.retry_failed,
            allow_changed=args.allow_changed,
        )
    except (GridError, FileNotFoundError, StoreError, ValueError, WorkersLost) as exc:
        return _fail(exc)  # WorkersLost: the claims are released, a rerun goes on
    except KeyboardInterrupt:
        print("hri-workbench study: interrupted; claims released, rerun to go on", file=sys.stderr)
        return 130
    if summary.nothing_to_do and not summary.held_by_others:
        print(f"{grid.name}: nothing left to do ({summary.done_before}/{summary.total} stored)")
        return 0
    print(
        f"{grid.name}: ran {summary.ran} run(s) in {summary.seconds:.1f} s, "
        f"{summary.failed} failed; {summary.done_before} were stored before"
        + (f"; {summary.held_by_others} held by another runner" if summary.held_by_others else "")
    )
    return 1 if summary.failed else 0


def _status(args: argparse.Namespace) -> int:
    from .grid import GridError, load_grid  # local: see the note at the top
    from .runner import status
    from .store import Store

    try:
        grid = load_grid(args.grid)
        st = status(grid, Store(args.store or default_store()))
    except (GridError, FileNotFoundError, ValueError) as exc:
        return _fail(exc)
    print(f"{grid.name}: {st.done} / {st.total} done, {st.failed} failed, {st.todo} to do")
    if st.running:
        print(f"running now: {st.running}")
    if st.todo:
        print(f"ETA: {_duration(st.eta_seconds)}")
    for failure in st.failures:
        print(
            f"\nfailed: key {failure['key'][:12]} config {failure['config']} seed {failure['seed']}"
        )
        print("  " + failure["error"].rstrip().replace("\n", "\n  "))
    return 0


def _table(args: argparse.Namespace) -> int:
    from ..reports import save_table  # local: see the note at the top
    from .registry import load_table
    from .store import Store

    try:
        builder = load_table(args.name)
    except KeyError as exc:
        return _fail(ValueError(exc.args[0]))
    store_path = Path(args.store or default_store())
    if not store_path.is_file():
        return _fail(FileNotFoundError(f"no store at {store_path}"))
    frame = builder(Store(store_path))
    print(frame.to_string())
    if args.out is not None:  # save_table writes to <reports root>/<folder>/
        out = Path(args.out).resolve()
        os.environ["HRI_REPORTS_DIR"] = str(out.parent)
        paths = save_table(args.name, frame, notebook=out.name)
    else:
        paths = save_table(args.name, frame, notebook="study")
    print(f"\nwritten: {', '.join(str(p) for p in paths.values())}")
    return 0


def add_study_parser(sub) -> None:
    """Add ``study run|status|table`` to the ``hri-workbench`` subcommands ``sub``."""
    study = sub.add_parser("study", help="run grids of training runs into a store (chapter 6)")
    verbs = study.add_subparsers(dest="verb", required=True)
    store_help = "the SQLite store (default: reports/study.sqlite)"

    run_p = verbs.add_parser("run", help="run what is left of a grid")
    run_p.add_argument("grid", help="a grid file (.toml/.yaml) or a shipped grid's name")
    run_p.add_argument("--profile", choices=PROFILE_NAMES, default=None)
    run_p.add_argument("--store", type=Path, default=None, help=store_help)
    run_p.add_argument(
        "--scheduler", default=None, help="tcp://HOST:PORT of a Dask scheduler (default: local)"
    )
    run_p.add_argument("--workers", type=int, default=None, help="runs side by side")
    run_p.add_argument("--retry-failed", action="store_true", help="run failed runs again")
    run_p.add_argument(
        "--allow-changed", action="store_true", help="accept a changed grid under the same name"
    )
    run_p.set_defaults(func=_run)

    status_p = verbs.add_parser("status", help="done / total, failures and ETA of a grid")
    status_p.add_argument("grid")
    status_p.add_argument("--store", type=Path, default=None, help=store_help)
    status_p.set_defaults(func=_status)

    table_p = verbs.add_parser("table", help="build a registered table from the store")
    table_p.add_argument("name")
    table_p.add_argument("--store", type=Path, default=None, help=store_help)
    table_p.add_argument("--out", type=Path, default=None, help="folder (default: reports/study)")
    table_p.set_defaults(func=_table)
