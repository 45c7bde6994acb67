import json
import subprocess
import sys

import pytest

from hri_workbench.study import Grid, GridError, load_grid
from hri_workbench.study.grid import grid_names, run_key

ISSUE_EXAMPLE = """
[grid]
name = "example"
run = "demo.noise"
seeds = 2

[base]
epochs = 20

[[cases]]
problem = ["biwi", "fld"]
network = ["vgg16"]
baseline = { batch_norm = "BN", dropout = "10", finetune_from = "CB5" }
vary = { batch_norm = ["BN", "none", "BNB"], dropout = ["00", "10", "01", "11"] }
"""


def test_the_issue_example_expands_to_the_baseline_and_one_change_at_a_time(write_grid):
    grid = load_grid(write_grid(ISSUE_EXAMPLE))
    assert grid.name == "example" and grid.run == "demo.noise" and grid.seeds == [0, 1]
    # per problem: the baseline, 2 other batch norms, 3 other dropouts
    assert len(grid.configs) == 2 * 6
    first = grid.configs[:6]
    assert first[0] == {
        "epochs": 20, "problem": "biwi", "network": "vgg16",
        "batch_norm": "BN", "dropout": "10", "finetune_from": "CB5",
    }  # fmt: skip
    assert [(c["batch_norm"], c["dropout"]) for c in first] == [
        ("BN", "10"), ("none", "10"), ("BNB", "10"), ("BN", "00"), ("BN", "01"), ("BN", "11"),
    ]  # fmt: skip
    assert {c["problem"] for c in grid.configs[6:]} == {"fld"}
    runs = grid.runs
    assert len(runs) == 24 and len({r.key for r in runs}) == 24
    assert [r.seed for r in runs[:4]] == [0, 1, 0, 1]


def test_yaml_and_toml_give_the_same_runs(write_grid):
    toml = load_grid(write_grid(ISSUE_EXAMPLE))
    yaml_text = """
    grid: {name: example, run: demo.noise, seeds: [0, 1]}
    base: {epochs: 20}
    cases:
      - problem: [biwi, fld]
        network: [vgg16]
        baseline: {batch_norm: BN, dropout: "10", finetune_from: CB5}
        vary: {batch_norm: [BN, none, BNB], dropout: ["00", "10", "01", "11"]}
    """
    yaml = load_grid(write_grid(yaml_text, "grid.yaml"))
    assert [r.key for r in yaml.runs] == [r.key for r in toml.runs]


def test_a_grid_without_cases_is_its_base_and_duplicates_are_kept_once(write_grid):
    grid = load_grid(write_grid('[grid]\nname = "g"\nrun = "demo.noise"\nseeds = [3, 5]\n'))
    assert grid.configs == [{}] and [r.seed for r in grid.runs] == [3, 5]
    text = """
    [grid]
    name = "g"
    run = "demo.noise"
    seeds = 1
    [[cases]]
    baseline = { scale = 1.0 }
    vary = { scale = [1.0, 2.0] }
    [[cases]]
    scale = [2.0, 3.0]
    """
    assert load_grid(write_grid(text)).configs == [{"scale": 1.0}, {"scale": 2.0}, {"scale": 3.0}]


def test_keys_do_not_depend_on_the_order_of_settings_or_on_the_grid():
    a = Grid.from_configs("a", run="demo.noise", configs=[{"x": 1, "y": {"p": 2, "q": 3}}])
    b = Grid.from_configs("b", run="demo.noise", configs=[{"y": {"q": 3, "p": 2}, "x": 1}])
    assert [r.key for r in a.runs] == [r.key for r in b.runs]
    assert a.content_hash == b.content_hash


def test_keys_change_with_the_version_the_seed_and_the_config():
    base = run_key("r", "1", {"x": 1}, 0)
    assert len({base, run_key("r", "2", {"x": 1}, 0), run_key("r", "1", {"x": 1}, 1)}) == 3
    assert base != run_key("r", "1", {"x": 1.5}, 0)
    assert run_key("r", None, {"x": 1}, 0) == run_key("r", None, {"x": 1}, 0) != base


def test_keys_are_the_same_in_another_process():
    grid = Grid.from_configs("a", run="demo.noise", configs=[{"x": 1}, {"x": "é"}], seeds=2)
    code = (
        "import json; from hri_workbench.study import Grid; "
        "g = Grid.from_configs('a', run='demo.noise', configs=[{'x': 1}, {'x': 'é'}], seeds=2); "
        "print(json.dumps([r.key for r in g.runs]))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert json.loads(out.stdout) == [r.key for r in grid.runs]


def test_the_shipped_grids_load():
    assert "demo" in grid_names()
    for name in grid_names():
        grid = load_grid(name)
        assert grid.runs, name


BAD = [
    ("[grid\nname = 1", "not valid TOML"),
    ('[grid]\nname = "g"\nrun = "demo.noise"\nseeds = 1\n[extra]\n', "extra: expected one of"),
    ('[grid]\nname = "g"\nrun = "demo.noise"\nseeds = 1\ncolour = 1\n', "grid.colour: expected"),
    ('[grid]\nrun = "demo.noise"\nseeds = 1\n', "grid.name: expected a non-empty string"),
    ('[grid]\nname = "g"\nrun = "demo.noise"\n', "grid.seeds: expected a number of seeds"),
    ('[grid]\nname = "g"\nrun = "demo.noise"\nseeds = 0\n', "grid.seeds: expected"),
    ('[grid]\nname = "g"\nrun = "demo.noise"\nseeds = [1, 1]\n', "list of distinct integers"),
    ('[grid]\nname = "g"\nrun = "demo.noise"\nseeds = "2"\n', "grid.seeds: expected"),
    ('[grid]\nname = "g"\nrun = "nope.none"\nseeds = 1\n', "grid.run: expected a registered run"),
    ('[grid]\nname = "g"\nrun = "demo.noise"\nseeds = 1\nprofile = "big"\n', "grid.profile"),
    ('[grid]\nname = "g"\nrun = "demo.noise"\nseeds = 1\nbase = 3\n', "grid.base"),
    ('[grid]\nname = "g"\nrun = "demo.noise"\nseeds = 1\n[[cases]]\nproblem = []\n',
     "cases[0].problem: expected a non-empty list"),
    ('[grid]\nname = "g"\nrun = "demo.noise"\nseeds = 1\n[[cases]]\na = 1\n[[cases]]\n'
     "vary = { dropout = [] }\n", "cases[1].vary.dropout: expected a non-empty list"),
    ('[grid]\nname = "g"\nrun = "demo.noise"\nseeds = 1\n[[cases]]\nvary = { d = "00" }\n',
     "cases[0].vary.d: expected a non-empty list of values, got '00'"),
    ('[grid]\nname = "g"\nrun = "demo.noise"\nseeds = 1\n[[cases]]\nbaseline = 2\n',
     "cases[0].baseline: expected a table"),
    ('[grid]\nname = "g"\nrun = "demo.noise"\nseeds = 1\ncases = 3\n', "grid.cases: expected one"),
]  # fmt: skip


@pytest.mark.parametrize(("text", "message"), BAD)
def test_a_malformed_grid_file_names_the_file_the_entry_and_what_was_expected(
    write_grid, text, message
):
    path = write_grid(text)
    with pytest.raises(GridError) as info:
        load_grid(path)
    assert str(path) in str(info.value)
    assert message in str(info.value)


def test_malformed_yaml_and_unknown_names(write_grid):
    path = write_grid("grid: [unclosed", "bad.yaml")
    with pytest.raises(GridError, match="not valid YAML"):
        load_grid(path)
    with pytest.raises(GridError, match="the file: expected a table"):
        load_grid(write_grid("- 1\n- 2\n", "list.yml"))
    text = "grid: {name: g, run: demo.noise, seeds: 1}\ncases: 3\n"
    with pytest.raises(GridError, match="cases: expected an array of tables"):
        load_grid(write_grid(text, "cases.yaml"))
    with pytest.raises(FileNotFoundError, match=r"shipped: .*demo"):
        load_grid("no-such-grid")
