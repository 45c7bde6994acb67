"""Overhead of headless execution: what running a notebook costs beyond its cells.

    make bench            (or: .venv/bin/python benchmarks/bench_notebooks.py)

Executes a one-cell notebook (kernel start, execution, writing the .ipynb and HTML) and prints
notebooks per minute, and the share of that time spent on the HTML rendering.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_notebook

from hri_workbench import notebooks


def main(repeat: int = 3) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "empty.ipynb"
        nb = new_notebook(
            cells=[new_code_cell("1 + 1")],
            metadata={
                "kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}
            },
        )
        nbformat.write(nb, str(path))
        runs = []
        for _ in range(repeat):
            start = time.perf_counter()
            result = notebooks.execute(path, profile="ci", out_dir=Path(tmp) / "out")
            runs.append(time.perf_counter() - start)
        executed = nbformat.read(str(result.ipynb), as_version=4)
        start = time.perf_counter()
        notebooks._to_html(executed)
        html = time.perf_counter() - start
    best = min(runs)
    print(
        f"one-cell notebook: {60 / best:.1f} notebooks/min ({best:.2f} s each, best of {repeat}); "
        f"HTML rendering {100 * html / best:.0f}% of that"
    )


if __name__ == "__main__":
    main()
