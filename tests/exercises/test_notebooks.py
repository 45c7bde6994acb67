"""The exercise notebooks: their stubs, the solutions mode, and headless runs in both modes."""

from __future__ import annotations

import json
import re

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_notebook

import hri_workbench as hw
from hri_workbench import cli
from hri_workbench.exercises import solutions
from hri_workbench.exercises.notebooks import (
    exercise_notebooks,
    solution_cells,
    with_solutions,
    write_solutions,
)
from hri_workbench.notebooks import execute

NOTEBOOKS = exercise_notebooks()
IDS = [p.stem for p in NOTEBOOKS]


def test_one_exercise_notebook_per_chapter_2_to_6():
    assert [p.name[:2] for p in NOTEBOOKS] == ["02", "03", "04", "05", "06"]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_each_exercise_is_a_task_a_stub_and_a_check(path):
    nb = nbformat.read(path, as_version=4)
    stubs = solution_cells(nb)
    assert 3 <= len(stubs) <= 5, f"{path.name}: {len(stubs)} exercises"
    for i, name in stubs.items():
        task = nb.cells[i - 1] if nb.cells[i - 1].cell_type == "markdown" else nb.cells[i - 2]
        assert task.cell_type == "markdown" and "§" in task.source, (path.name, name)
        assert nb.cells[i + 1].source == f"hw.exercises.check_{name}({name});"
        assert name in solutions.__all__ and callable(getattr(hw.exercises, f"check_{name}"))
        namespace = {}
        exec(nb.cells[i].source, namespace)  # the stub as handed out
        with pytest.raises(NotImplementedError):
            namespace[name](*[None] * namespace[name].__code__.co_argcount)
    assert nb.cells[-1].source == "hw.exercises.save_results();"


def test_with_solutions_fills_every_stub_with_the_reference_source():
    nb = nbformat.read(NOTEBOOKS[-1], as_version=4)
    filled = with_solutions(nb)
    for i, name in solution_cells(nb).items():
        assert filled.cells[i].source.startswith(f"def {name}(")
        assert "NotImplementedError" not in filled.cells[i].source
    assert "NotImplementedError" in nb.cells[next(iter(solution_cells(nb)))].source  # a copy
    assert filled.metadata["hri_workbench"]["with_solutions"] is True


def test_a_stub_naming_no_solution_or_a_notebook_without_stubs_is_refused():
    cell = new_code_cell("def x(): ...", metadata={"hri_workbench": {"solution": "no_such"}})
    with pytest.raises(
        ValueError, match=r"ex.ipynb, cell 0: the stub cell names the solution 'no_such'"
    ):
        with_solutions(new_notebook(cells=[cell]), "ex.ipynb")
    with pytest.raises(ValueError, match="no stub cell"):
        with_solutions(new_notebook(cells=[new_code_cell("1")]), "plain.ipynb")


def test_the_solutions_command_writes_every_exercise_notebook(tmp_path, capsys):
    assert cli.main(["exercises", "solutions", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    assert "5 exercise notebook(s) with the reference solutions" in out
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [p.name for p in NOTEBOOKS]
    nb = nbformat.read(tmp_path / "out" / NOTEBOOKS[0].name, as_version=4)
    assert all("NotImplementedError" not in nb.cells[i].source for i in solution_cells(nb))


def test_the_solutions_command_names_an_empty_folder(tmp_path, capsys):
    status = cli.main(
        ["exercises", "solutions", str(tmp_path / "o"), "--exercises-dir", str(tmp_path)]
    )
    assert status == 2
    assert re.search(r"no \*_exercises.ipynb under .*", capsys.readouterr().err)


def _results(report_dir, path):
    saved = json.loads((report_dir / path.stem / "exercise_results.json").read_text())
    return saved["metrics"]["checks"]


@pytest.mark.notebook
@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_as_handed_out_the_notebook_runs_to_the_end_unanswered(path, tmp_path):
    execute(path, profile="ci", out_dir=tmp_path)
    checks = _results(tmp_path, path)
    assert len(checks) == len(solution_cells(nbformat.read(path, as_version=4)))
    assert set(checks.values()) == {"not answered"}


@pytest.mark.notebook
@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_with_the_reference_solutions_every_check_passes(path, tmp_path):
    (written,) = [p for p in write_solutions(tmp_path / "solutions") if p.name == path.name]
    execute(written, profile="ci", out_dir=tmp_path / "reports")
    checks = _results(tmp_path / "reports", path)
    assert checks and set(checks.values()) == {"passed"}, checks
