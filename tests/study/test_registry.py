import subprocess
import sys
import textwrap

import pytest

from hri_workbench import study
from hri_workbench.study import Grid, register
from hri_workbench.study.registry import load_table, lookup_run, registered_tables


def test_a_registered_name_cannot_point_to_two_functions():
    def first(config, seed):
        return study.RunResult({})

    register("test.twice", version="1")(first)
    register("test.twice", version="1")(first)  # the same function again is fine

    def second(config, seed):
        return study.RunResult({})

    with pytest.raises(ValueError, match="registered twice"):
        register("test.twice", version="1")(second)
    with pytest.raises(ValueError, match="version must be a non-empty string"):
        register("test.other", version="")


def test_unknown_runs_and_tables_list_the_registered_ones():
    with pytest.raises(KeyError, match=r"no run is registered as 'nope.x' \(registered: .*demo"):
        lookup_run("nope.x")
    assert "demo" in registered_tables()
    with pytest.raises(KeyError, match="no table is registered as 'nope'"):
        load_table("nope")


def test_any_registered_function_of_a_users_module_runs_in_the_workers(
    tmp_path, monkeypatch, store
):
    (tmp_path / "my_lab_runs.py").write_text(
        textwrap.dedent(
            """
            import numpy as np
            from hri_workbench import study

            @study.register("my_lab.square", version="3")
            def square(config, seed):
                x = config["x"] + seed
                return study.RunResult({"square": x * x}, {"xs": np.arange(x)}, {"who": "me"})
            """
        )
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv("HRI_STUDY_MODULES", "my_lab_runs")
    grid = Grid.from_configs("mine", run="my_lab.square", configs=[{"x": 2}, {"x": 3}], seeds=2)
    assert grid.version == "3"
    summary = study.run(grid, store, workers=2, progress=False)
    assert (summary.ran, summary.failed) == (4, 0), store.failed()
    frame = store.results(grid="mine").sort_values(["x", "seed"])
    assert frame["square"].tolist() == [4.0, 9.0, 9.0, 16.0]
    assert set(frame["version"]) == {"3"}
    key = frame["key"].iloc[-1]
    assert store.arrays(key)["xs"].tolist() == [0, 1, 2, 3]


def test_importing_the_package_loads_neither_the_engine_nor_dask():
    code = (
        "import sys, hri_workbench; "
        "heavy = ('hri_workbench.study', 'dask', 'distributed'); "
        "print(any(m.startswith(heavy) for m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
