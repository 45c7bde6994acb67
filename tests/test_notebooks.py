"""Every notebook runs headlessly in the ci profile; failures name the notebook and the cell."""

from __future__ import annotations

import json

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

from hri_workbench import cli
from hri_workbench.notebooks import (
    NotebookError,
    _sections,
    execute,
    find_notebooks,
    fingerprint,
    resolve_notebooks,
    stored_outputs,
    up_to_date,
)
from hri_workbench.paths import notebooks_root

NOTEBOOKS = find_notebooks()
IDS = [str(p.relative_to(notebooks_root())) for p in NOTEBOOKS]
# the exercise notebooks run in both of their modes in tests/exercises/test_notebooks.py
CHAPTERS = [p for p in NOTEBOOKS if p.parent == notebooks_root()]


def _write(path, *sources):
    nb = new_notebook(
        cells=[new_markdown_cell("# test")] + [new_code_cell(s) for s in sources],
        metadata={
            "kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}
        },
    )
    nbformat.write(nb, str(path))
    return path


def test_there_are_notebooks():
    assert any(p.stem == "01_introduction" for p in NOTEBOOKS)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_committed_without_outputs(path):
    cells = stored_outputs(path)
    assert not cells, (
        f"{path.name} has stored outputs in code cells {cells}: clear them before committing"
    )


@pytest.mark.notebook
@pytest.mark.parametrize(
    "path", CHAPTERS, ids=[str(p.relative_to(notebooks_root())) for p in CHAPTERS]
)
def test_notebook_runs_in_the_ci_profile(path, tmp_path):
    result = execute(
        path, profile="ci", out_dir=tmp_path
    )  # timeout: the ci profile's, per notebook
    assert result.ipynb.is_file() and result.html.is_file()
    assert result.ipynb.parent == tmp_path / path.stem
    assert stored_outputs(path) == [], "execution must not write into the committed notebook"
    written = list((tmp_path / path.stem).glob("*.json"))
    assert written, f"{path.name} saved no table or metrics as JSON under reports/"


def test_stored_outputs_are_detected(tmp_path):
    nb = new_notebook(cells=[new_code_cell("1 + 1"), new_code_cell("2")])
    nb.cells[1].outputs = [nbformat.v4.new_output("execute_result", data={"text/plain": "2"})]
    nb.cells[1].execution_count = 1
    nbformat.write(nb, str(tmp_path / "dirty.ipynb"))
    assert stored_outputs(tmp_path / "dirty.ipynb") == [1]


def test_a_broken_file_is_named(tmp_path):
    (tmp_path / "broken.ipynb").write_text("{not json")
    with pytest.raises(ValueError, match=r"broken.ipynb: not a notebook.*line 1"):
        stored_outputs(tmp_path / "broken.ipynb")


def test_a_failing_cell_is_named_and_the_run_is_still_written(tmp_path):
    path = _write(
        tmp_path / "bad.ipynb", "x = 1", "\ny = x + 1\nraise ValueError('no luck')", "z = 3"
    )
    with pytest.raises(NotebookError) as info:
        execute(path, profile="ci", out_dir=tmp_path / "out")
    err = info.value
    assert (err.notebook, err.cell_index, err.first_line) == ("bad", 2, "y = x + 1")
    assert err.error == "ValueError: no luck"
    assert "bad: cell 2 ('y = x + 1') failed: ValueError: no luck" in str(err)
    executed = nbformat.read(str(tmp_path / "out" / "bad" / "bad.ipynb"), as_version=4)
    assert executed.metadata["hri_workbench"]["ok"] is False
    assert (tmp_path / "out" / "bad" / "bad.html").is_file()


def test_the_kernel_gets_the_profile_and_headless_flag(tmp_path):
    path = _write(
        tmp_path / "env.ipynb",
        "import os, json\n"
        "keys = ['HRI_PROFILE', 'HRI_NOTEBOOK', 'HRI_HEADLESS', 'HRI_REPORTS_DIR']\n"
        "import hri_workbench as hw\n"
        "hw.reports.save_metrics('env', {k: os.environ[k] for k in keys})",
    )
    execute(path, profile="full", out_dir=tmp_path / "out")
    env = json.loads((tmp_path / "out" / "env" / "env.json").read_text())["metrics"]
    assert env == {
        "HRI_PROFILE": "full",
        "HRI_NOTEBOOK": "env",
        "HRI_HEADLESS": "1",
        "HRI_REPORTS_DIR": str((tmp_path / "out").resolve()),
    }


def test_a_notebook_past_its_time_is_stopped_and_named(tmp_path):
    path = _write(tmp_path / "slow.ipynb", "a = 1", "import time\ntime.sleep(60)")
    with pytest.raises(NotebookError, match=r"slow: cell 2 \('import time'\).*TimeoutError"):
        execute(path, profile="ci", timeout=8, out_dir=tmp_path / "out")


def test_cli_run_prints_a_line_per_notebook_and_fails_naming_the_cell(tmp_path, capsys):
    good = _write(tmp_path / "good.ipynb", "print('fine')")
    bad = _write(tmp_path / "bad.ipynb", "1 / 0")
    status = cli.main(["run", str(good), str(bad), "--profile", "ci", "--out", str(tmp_path / "r")])
    out, err = capsys.readouterr()
    assert status == 1
    ended, summary = out.split("\n\n")
    lines = [line.split() for line in ended.splitlines()[1:]]
    assert [(w[0], w[-1]) for w in lines] == [("good", "ok"), ("bad", "failed")]
    assert "bad: cell 1 ('1 / 0') failed: ZeroDivisionError: division by zero" in err
    # the summary names each notebook's status and report
    rows = [line.split() for line in summary.splitlines()[1:3]]
    assert [(r[0], r[2]) for r in rows] == [("good", "ok"), ("bad", "failed")]
    assert rows[0][3].endswith("good/good.html") and rows[1][3].endswith("bad/bad.html")
    assert "good" in err and "cell" in err  # the progress bars (stderr)


def test_cli_run_succeeds_when_all_pass(tmp_path, capsys):
    good = _write(tmp_path / "good.ipynb", "print('fine')")
    assert cli.main(["run", str(good), "--profile", "ci", "--out", str(tmp_path / "r")]) == 0
    assert capsys.readouterr().out.splitlines()[1].split()[-1] == "ok"


def test_a_rerun_skips_finished_notebooks_unless_forced_or_changed(tmp_path, capsys):
    good = _write(tmp_path / "good.ipynb", "print('fine')")
    args = ["run", str(good), "--profile", "ci", "--out", str(tmp_path / "r")]

    def status_of_run(*extra):
        assert cli.main(args + list(extra)) == 0
        return capsys.readouterr().out.splitlines()[1].split()[-1]

    assert not up_to_date(good, "ci", tmp_path / "r")
    assert status_of_run() == "ok"
    assert up_to_date(good, "ci", tmp_path / "r")
    assert not up_to_date(good, "class", tmp_path / "r")  # another profile is another run
    assert status_of_run() == "skipped"
    assert status_of_run("--force") == "ok"
    _write(good, "print('changed')")  # an edited notebook is run again
    assert not up_to_date(good, "ci", tmp_path / "r")
    assert status_of_run() == "ok"


def test_a_failed_run_is_never_up_to_date(tmp_path):
    bad = _write(tmp_path / "bad.ipynb", "1 / 0")
    with pytest.raises(NotebookError):
        execute(bad, profile="ci", out_dir=tmp_path / "r")
    assert not up_to_date(bad, "ci", tmp_path / "r")


def test_the_report_records_what_it_was_made_from(tmp_path):
    good = _write(tmp_path / "good.ipynb", "1")
    result = execute(good, profile="ci", out_dir=tmp_path / "r")
    meta = nbformat.read(str(result.ipynb), as_version=4).metadata["hri_workbench"]
    assert meta["ok"] is True and meta["profile"] == "ci"
    assert meta == {**meta, **fingerprint(good, "ci")}
    assert len(meta["package_sha256"]) == 64


def test_progress_follows_the_section_headings():
    nb = new_notebook(
        cells=[
            new_code_cell("1"),
            new_markdown_cell("# Chapter\nintro\n## 3.2 The *reward*"),
            new_code_cell("2"),
            new_markdown_cell("no heading here"),
            new_code_cell("3"),
        ]
    )
    assert _sections(nb) == [
        "",
        "3.2 The reward",
        "3.2 The reward",
        "3.2 The reward",
        "3.2 The reward",
    ]


def test_cli_refuses_unknown_names(tmp_path, capsys):
    _write(tmp_path / "01_alpha.ipynb", "1")
    _write(tmp_path / "02_beta.ipynb", "1")
    assert cli.main(["run", "03", "--notebooks-dir", str(tmp_path)]) == 2
    assert "'03' matches no notebook; notebooks: 01_alpha, 02_beta" in capsys.readouterr().err


def test_names_resolve_by_stem_prefix_and_path(tmp_path):
    a = _write(tmp_path / "01_alpha.ipynb", "1")
    (tmp_path / "exercises").mkdir()
    b = _write(tmp_path / "exercises" / "01_alpha_exercise.ipynb", "1")
    (tmp_path / ".ipynb_checkpoints").mkdir()
    _write(tmp_path / ".ipynb_checkpoints" / "01_alpha-checkpoint.ipynb", "1")
    assert find_notebooks(tmp_path) == [a, b]
    assert resolve_notebooks(["all"], tmp_path) == [a, b]
    assert resolve_notebooks(["01_alpha"], tmp_path) == [a]  # an exact stem wins over prefixes
    assert resolve_notebooks([str(b)], tmp_path) == [b]
    assert resolve_notebooks(["01"], tmp_path) == [a]  # the chapter's, not its exercises'
    assert resolve_notebooks(["exercises/01"], tmp_path) == [b]
    c = _write(tmp_path / "01_beta.ipynb", "1")
    with pytest.raises(ValueError, match="ambiguous"):
        resolve_notebooks(["01"], tmp_path)
    assert resolve_notebooks(["01_b"], tmp_path) == [c]
    with pytest.raises(ValueError, match="cannot be combined"):
        resolve_notebooks(["all", "01_alpha"], tmp_path)


def test_check_notebooks_names_the_ones_with_outputs(tmp_path, capsys):
    clean = _write(tmp_path / "clean.ipynb", "1")
    dirty = new_notebook(cells=[new_code_cell("1"), new_code_cell("2")])
    dirty.cells[1].outputs = [nbformat.v4.new_output("stream", text="2")]
    nbformat.write(dirty, str(tmp_path / "dirty.ipynb"))
    assert cli.main(["check-notebooks", str(clean)]) == 0
    assert cli.main(["check-notebooks", str(clean), str(tmp_path / "dirty.ipynb")]) == 1
    assert "dirty.ipynb: stored outputs in code cells [1]" in capsys.readouterr().out
