import pytest

from hri_workbench.cli import main


@pytest.fixture
def reports(tmp_path, monkeypatch):
    monkeypatch.setenv("HRI_REPORTS_DIR", str(tmp_path / "reports"))
    monkeypatch.setenv("HRI_PROFILE", "ci")
    return tmp_path / "reports"


def test_run_status_and_table_on_the_demo_grid(reports, tmp_path, capsys):
    assert main(["study", "status", "demo"]) == 0
    assert "demo: 0 / 9 done, 0 failed, 9 to do" in capsys.readouterr().out
    assert main(["study", "run", "demo", "--workers", "2"]) == 0
    assert "demo: ran 9 run(s)" in capsys.readouterr().out
    assert (reports / "study.sqlite").is_file()  # the default store
    assert main(["study", "run", "demo"]) == 0
    assert "demo: nothing left to do (9/9 stored)" in capsys.readouterr().out
    assert main(["study", "status", "demo"]) == 0
    assert "demo: 9 / 9 done, 0 failed, 0 to do" in capsys.readouterr().out
    assert main(["study", "table", "demo"]) == 0
    out = capsys.readouterr().out
    assert "mae_test" in out and (reports / "study" / "demo.csv").is_file()
    assert main(["study", "table", "demo", "--out", str(tmp_path / "tables")]) == 0
    assert (tmp_path / "tables" / "demo.json").is_file()


def test_failures_are_listed_with_their_error(reports, write_grid, capsys):
    path = write_grid(
        '[grid]\nname = "f"\nrun = "demo.noise"\nseeds = 1\n'
        "[[cases]]\nbaseline = { fail = false }\nvary = { fail = [true] }\n"
    )
    store = str(reports / "f.sqlite")
    assert main(["study", "run", str(path), "--store", store, "--workers", "1"]) == 1
    assert "ran 2 run(s) in" in capsys.readouterr().out
    assert main(["study", "status", str(path), "--store", store]) == 0
    out = capsys.readouterr().out
    assert "1 / 2 done, 1 failed" in out and "RuntimeError: demo.noise failed on purpose" in out


def test_errors_are_one_line_and_status_2(reports, write_grid, capsys):
    assert main(["study", "run", "no-such-grid"]) == 2
    assert "no grid file 'no-such-grid'" in capsys.readouterr().err
    path = write_grid('[grid]\nname = "g"\nrun = "demo.noise"\nseeds = 0\n')
    assert main(["study", "run", str(path)]) == 2
    assert "grid.seeds: expected" in capsys.readouterr().err
    assert main(["study", "table", "nope"]) == 2
    assert "no table is registered as 'nope'" in capsys.readouterr().err
    assert main(["study", "table", "demo", "--store", str(reports / "none.sqlite")]) == 2
    assert "no store at" in capsys.readouterr().err


def test_a_changed_grid_is_refused_unless_allowed(reports, write_grid, capsys):
    text = '[grid]\nname = "c"\nrun = "demo.noise"\nseeds = {}\n'
    store = str(reports / "c.sqlite")
    assert main(["study", "run", str(write_grid(text.format(1))), "--store", store]) == 0
    path = write_grid(text.format(2))
    assert main(["study", "run", str(path), "--store", store]) == 2
    assert "differs from the grid of that name" in capsys.readouterr().err
    assert main(["study", "run", str(path), "--store", store, "--allow-changed"]) == 0
    assert "ran 1 run(s)" in capsys.readouterr().out
