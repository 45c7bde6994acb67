"""Headless notebook execution with nbclient (used by ``hri-workbench run`` and the tests).

:func:`execute` runs a notebook top to bottom in a fresh kernel and writes, under
``reports/<notebook>/``, the executed notebook (``<notebook>.ipynb``) and its HTML rendering
(``<notebook>.html``). The kernel is started with these environment variables, which the package
reads:

``HRI_PROFILE``       the profile (:mod:`hri_workbench.profiles`)
``HRI_NOTEBOOK``      the notebook's name, so that :mod:`hri_workbench.reports` knows where to write
``HRI_REPORTS_DIR``   the reports root
``HRI_HEADLESS=1``    no front end: :func:`hri_workbench.widgets.interact` calls its function once
``MPLBACKEND``        matplotlib's inline backend, so that figures land in the outputs

When a cell fails, the notebook executed so far is still written (with the error in its outputs)
and :class:`NotebookError` names the notebook, the cell, its first line and the error.

With ``progress=True`` a bar shows the code cells done, the time elapsed and the heading of the
section running. The executed notebook's metadata (``hri_workbench``) records the profile,
whether it ran through, and fingerprints of the notebook and of the package's source, so that
:func:`up_to_date` can tell a finished report from one that a rerun must redo.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import time
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError
from nbconvert import HTMLExporter
from tqdm.auto import tqdm

from .io import write_atomic
from .paths import notebooks_root, reports_root
from .profiles import profile as get_profile

__all__ = [
    "ExecutionResult",
    "NotebookError",
    "execute",
    "find_notebooks",
    "fingerprint",
    "resolve_notebooks",
    "stored_outputs",
    "up_to_date",
]


class NotebookError(RuntimeError):
    """A notebook failed: a cell raised, the kernel died or the time ran out.

    Attributes
    ----------
    notebook : str
        The notebook's name (file stem).
    cell_index : int or None
        0-based index of the failing cell among all cells, when one is known.
    first_line : str
        The failing cell's first non-empty line.
    error : str
        ``"ExceptionName: message"``.
    """

    def __init__(self, notebook: str, cell_index: int | None, first_line: str, error: str):
        self.notebook = notebook
        self.cell_index = cell_index
        self.first_line = first_line
        self.error = error
        where = f"cell {cell_index} ({first_line!r})" if cell_index is not None else "kernel"
        super().__init__(f"{notebook}: {where} failed: {error}")


@dataclass(frozen=True)
class ExecutionResult:
    """What :func:`execute` wrote and how long it took."""

    notebook: str
    profile: str
    seconds: float
    ipynb: Path
    html: Path


def _first_line(source: str) -> str:
    for line in source.splitlines():
        if line.strip():
            return line.strip()
    return ""


def stored_outputs(path: str | os.PathLike) -> list[int]:
    """Indices of the code cells of a notebook file that hold outputs or execution counts.

    The workbench's notebooks are committed without outputs (DESIGN §6); the test suite fails on
    any notebook for which this list is not empty.
    """
    path = Path(path)
    try:
        nb = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise ValueError(
            f"{path}: not a notebook (invalid JSON at line {exc.lineno}: {exc.msg})"
        ) from exc
    return [
        i
        for i, cell in enumerate(nb.get("cells", []))
        if cell.get("cell_type") == "code" and (cell.get("outputs") or cell.get("execution_count"))
    ]


def find_notebooks(root: str | os.PathLike | None = None) -> list[Path]:
    """Every ``.ipynb`` under ``root`` (default ``notebooks/``), ``exercises/`` included, sorted.

    Checkpoint folders are skipped.
    """
    root = Path(root) if root is not None else notebooks_root()
    return sorted(
        p
        for p in root.rglob("*.ipynb")
        if ".ipynb_checkpoints" not in p.parts and not p.name.startswith(".")
    )


def _matching(available: list[Path], base: Path, name: str) -> list[Path]:
    """The notebooks a name means: its exact stem, else a unique prefix, top-level ones first."""
    if "/" in name:  # a prefix of the path under the root, e.g. exercises/02
        return [p for p in available if p.relative_to(base).as_posix().startswith(name)]
    exact = [p for p in available if p.stem == name]
    if exact:
        return exact
    prefixed = [p for p in available if p.stem.startswith(name)]
    top = [p for p in prefixed if p.parent == base]
    return top if len(top) == 1 else prefixed


def resolve_notebooks(names: list[str], root: str | os.PathLike | None = None) -> list[Path]:
    """Turn command-line names into notebook paths.

    A name is ``all``, a path to a ``.ipynb`` file, a file stem (``01_introduction``), or a
    unique prefix of one (``01``). A prefix shared by a chapter notebook and its exercises
    (``02``) means the chapter's; ``exercises/02`` (a prefix of the path under the root) means
    the exercises.
    """
    base = Path(root) if root else notebooks_root()
    available = find_notebooks(root)
    if not names or names == ["all"]:
        if not available:
            raise FileNotFoundError(
                f"no notebooks under {Path(root) if root else notebooks_root()}"
            )
        return available
    chosen: list[Path] = []
    for name in names:
        if name == "all":
            raise ValueError("'all' cannot be combined with other notebook names")
        as_path = Path(name)
        if as_path.suffix == ".ipynb":
            if not as_path.is_file():
                raise FileNotFoundError(f"notebook {name!r} does not exist")
            chosen.append(as_path)
            continue
        matches = _matching(available, base, name)
        if len(matches) != 1:
            known = ", ".join(p.stem for p in available) or "none"
            what = "matches no notebook" if not matches else "is ambiguous"
            raise ValueError(f"notebook name {name!r} {what}; notebooks: {known}")
        chosen.append(matches[0])
    return chosen


@cache
def _package_sha256() -> str:
    """Fingerprint of the package's Python source (once per process)."""
    digest = hashlib.sha256()
    package = Path(__file__).resolve().parent
    for source in sorted(package.rglob("*.py")):
        digest.update(str(source.relative_to(package)).encode())
        digest.update(source.read_bytes())
    return digest.hexdigest()


def fingerprint(path: str | os.PathLike, profile: str) -> dict[str, str]:
    """What a report of ``path`` depends on: the profile, the notebook and the package source.

    Returns
    -------
    dict
        ``profile``, ``notebook_sha256`` (the notebook file) and ``package_sha256`` (every
        ``.py`` file of ``hri_workbench``).
    """
    return {
        "profile": profile,
        "notebook_sha256": hashlib.sha256(Path(path).read_bytes()).hexdigest(),
        "package_sha256": _package_sha256(),
    }


def _report_path(path: Path, out_dir) -> Path:
    root = Path(out_dir).resolve() if out_dir is not None else reports_root()
    return root / path.stem / f"{path.stem}.ipynb"


def up_to_date(
    path: str | os.PathLike, profile: str | None = None, out_dir: str | os.PathLike | None = None
) -> bool:
    """Whether ``reports/<notebook>/`` already holds a finished run of this notebook.

    True when the executed notebook there ran through (``ok``) in the same profile, from the same
    notebook file and the same package source (:func:`fingerprint`); a rerun of the main job
    skips such notebooks unless asked to redo them.
    """
    path = Path(path)
    report = _report_path(path, out_dir)
    if not report.is_file():
        return False
    try:
        meta = json.loads(report.read_text(encoding="utf-8"))["metadata"]["hri_workbench"]
    except (json.JSONDecodeError, KeyError, TypeError):
        return False
    wanted = fingerprint(path, get_profile(profile).name)
    return meta.get("ok") is True and all(meta.get(k) == v for k, v in wanted.items())


_HEADING = re.compile(r"^#{1,6}\s+(.+?)\s*#*\s*$", re.MULTILINE)


def _sections(nb) -> list[str]:
    """For each cell, the last markdown heading at or before it (``""`` before the first)."""
    current, out = "", []
    for cell in nb.cells:
        if cell.get("cell_type") == "markdown":
            headings = _HEADING.findall(cell.get("source", ""))
            if headings:
                current = headings[-1].replace("*", "").replace("`", "")
        out.append(current)
    return out


class _CellProgress:
    """A bar over a notebook's code cells: cells done / total, elapsed, the section running."""

    def __init__(self, nb, name: str, enabled: bool):
        self.sections = _sections(nb)
        total = sum(c.get("cell_type") == "code" for c in nb.cells)
        self.bar = tqdm(total=total, desc=name, unit="cell", disable=not enabled, leave=True)

    def start(self, cell, cell_index: int) -> None:
        section = self.sections[cell_index]
        self.bar.set_postfix_str(section[:60], refresh=True)

    def done(self, cell, cell_index: int, execute_reply=None) -> None:
        self.bar.update(1)

    def close(self, ok: bool) -> None:
        if ok:
            self.bar.set_postfix_str("done", refresh=False)
        self.bar.close()


def _failing_cell(nb) -> tuple[int | None, str, str]:
    for i, cell in enumerate(nb.cells):
        if cell.get("cell_type") != "code":
            continue
        for out in cell.get("outputs", []):
            if out.get("output_type") == "error":
                error = f"{out.get('ename', 'Error')}: {out.get('evalue', '')}".rstrip(": ")
                return i, _first_line(cell.get("source", "")), error
    return None, "", ""


def execute(
    path: str | os.PathLike,
    profile: str | None = None,
    timeout: int | None = None,
    out_dir: str | os.PathLike | None = None,
    *,
    kernel_name: str = "python3",
    progress: bool = False,
) -> ExecutionResult:
    """Execute a notebook headlessly in a fresh kernel and write it, executed, with an HTML copy.

    Parameters
    ----------
    path : path-like
        The ``.ipynb`` file.
    profile : str, optional
        ``ci``, ``class`` or ``full``; default: the active profile (``HRI_PROFILE``).
    timeout : int, optional
        Seconds the whole notebook may run, kernel start included; default: the profile's
        ``notebook_timeout`` (None, no deadline, for ``class`` and ``full``). Each cell is given
        what is left of it.
    out_dir : path-like, optional
        Reports root; the files go to ``<out_dir>/<notebook>/``. Default:
        :func:`hri_workbench.paths.reports_root`.
    kernel_name : str
        Jupyter kernel to start.
    progress : bool, default False
        Show a bar over the code cells (done / total, elapsed, the section running).

    Returns
    -------
    ExecutionResult

    Raises
    ------
    NotebookError
        When a cell raises, the kernel dies or a cell runs past the timeout. The notebook executed
        so far has been written all the same.
    FileNotFoundError
        When ``path`` does not exist.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"notebook {path} does not exist")
    prof = get_profile(profile)
    name = path.stem
    timeout = int(timeout) if timeout is not None else prof.notebook_timeout
    root = Path(out_dir).resolve() if out_dir is not None else reports_root()
    target = root / name
    target.mkdir(parents=True, exist_ok=True)
    try:
        nb = nbformat.read(path, as_version=4)
    except Exception as exc:  # nbformat raises several kinds for a broken file
        raise NotebookError(name, None, "", f"cannot read {path}: {exc}") from exc

    start = time.perf_counter()
    failure = _run_cells(nb, path, prof.name, root, timeout, kernel_name, progress)
    seconds = time.perf_counter() - start

    nb.metadata.setdefault("hri_workbench", {})
    nb.metadata["hri_workbench"].update(
        fingerprint(path, prof.name), seconds=round(seconds, 2), ok=failure is None
    )
    ipynb = write_atomic(target / f"{name}.ipynb", lambda tmp: nbformat.write(nb, str(tmp)))
    html = write_atomic(
        target / f"{name}.html", lambda tmp: tmp.write_text(_to_html(nb), encoding="utf-8")
    )
    if failure is not None:
        raise failure
    return ExecutionResult(
        notebook=name, profile=prof.name, seconds=seconds, ipynb=ipynb, html=html
    )


def _kernel_env(profile: str, name: str, root: Path) -> dict[str, str]:
    """The kernel's environment: ours, with what the package reads (module docstring)."""
    env = dict(os.environ)
    env.update(
        HRI_PROFILE=profile,
        HRI_NOTEBOOK=name,
        HRI_REPORTS_DIR=str(root),
        HRI_HEADLESS="1",
        MPLBACKEND="module://matplotlib_inline.backend_inline",
        PYDEVD_DISABLE_FILE_VALIDATION="1",
    )
    return env


def _run_cells(
    nb, path: Path, profile: str, root: Path, timeout, kernel_name: str, progress: bool
) -> NotebookError | None:
    """Execute ``nb``'s cells in place; the failure, named, or None when every cell ran."""
    name = path.stem
    started: list[int] = []  # index of each cell as it starts, to name the one a timeout stops
    bar = _CellProgress(nb, name, progress)
    deadline = time.monotonic() + timeout if timeout is not None else None

    def on_start(cell, cell_index):
        started.append(cell_index)
        bar.start(cell, cell_index)

    def time_left(cell) -> int:
        return max(1, round(deadline - time.monotonic()))

    client = NotebookClient(
        nb,
        timeout=timeout,
        timeout_func=(lambda cell: max(1, round(deadline - time.monotonic())))
        if deadline
        else None,
        kernel_name=kernel_name,
        resources={"metadata": {"path": str(path.parent.resolve())}},
        on_cell_start=on_start,
        on_cell_executed=bar.done,
    )
    # The kernel process's own stderr (start-up warnings, a crash's last words; not the cells'
    # output, which goes to the notebook) is kept beside the report.
    kernel_log = root / name / f"{name}.kernel.log"
    failure = None
    try:
        with open(kernel_log, "w", encoding="utf-8") as log:
            env = _kernel_env(profile, name, root)
            client.execute(env=env, cwd=str(path.parent.resolve()), stderr=log)
    except CellTimeoutError:
        index = started[-1] if started else None
        first = _first_line(nb.cells[index].source) if index is not None else ""
        failure = NotebookError(
            name, index, first, f"TimeoutError: the notebook ran past its {timeout} s"
        )
    except CellExecutionError:
        failure = NotebookError(name, *_failing_cell(nb))
    except DeadKernelError as exc:
        failure = NotebookError(name, None, "", f"DeadKernelError: {exc} (see {kernel_log})")
    except Exception as exc:  # the kernel did not start, or the client broke: no cell to blame
        failure = NotebookError(name, None, "", f"{type(exc).__name__}: {exc} (see {kernel_log})")
    bar.close(ok=failure is None)
    return failure


def _to_html(nb) -> str:
    exporter = HTMLExporter(template_name="lab")
    body, _ = exporter.from_notebook_node(nb)
    return body
