import pytest

import hri_workbench as hw
from hri_workbench.gaze.dqn import DQNConfig
from hri_workbench.gaze.networks import NETWORKS
from hri_workbench.study import load_grid


def test_the_gaze_grid_is_the_full_profiles_tables_3_1_to_3_4_and_fig_3_5():
    sizes = hw.profile("full").gaze
    grid = load_grid("gaze-full")
    assert grid.run == "gaze.train" and grid.profile == "full"
    assert grid.seeds == list(range(sizes.runs)) and sizes.runs == sizes.study_runs
    configs = grid.configs
    assert sum(set(c) == {"net", "reward"} for c in configs) == len(NETWORKS) * 2
    default = DQNConfig()
    for param, values in [
        ("window", sizes.windows), ("gamma", sizes.gammas), ("lstm_size", sizes.lstm_sizes)
    ]:  # fmt: skip
        varied = sorted(c[param] for c in configs if param in c)
        assert varied == sorted(v for v in values if v != getattr(default, param)), param
    assert sum(c.get("landmarks") == "face" for c in configs) == 2


def test_the_inverse_grid_is_the_full_profiles_table_4_2():
    sizes = hw.profile("full").inverse
    grid = load_grid("inverse-full")
    assert grid.seeds == list(range(sizes.k_runs))
    assert {c["K"] for c in grid.configs} == set(sizes.k_values)
    assert len(grid.configs) == 3 * len(sizes.k_values)


@pytest.mark.parametrize("name", ["gaze.train", "inverse.table_4_2_cell", "demo.noise"])
def test_the_package_runs_are_registered_with_an_importable_target(name):
    from hri_workbench.study.registry import load_run, lookup_run

    registered = lookup_run(name)
    assert load_run(registered.target) is registered.function


def fill(store, name, metrics):
    grid = load_grid(name)
    store.register_grid(grid)
    for spec in grid.runs:
        outcome = {"status": "done", "metrics": metrics(spec), "profile": "full"}
        store.record(spec, outcome)
    return grid


def test_table_3_4_is_built_from_the_gaze_runs_without_the_varied_rows(store):
    from hri_workbench.study.registry import load_table

    fill(store, "gaze-full", lambda s: {"final": 0.4 + 0.01 * s.seed, "greedy": 0.5})
    out = load_table("table_3_4")(store)
    cell = out[("this run", "final", "face")].loc["LFNet"]
    assert cell == "0.42 ± 0.02"  # seeds 0-4 only: the window/gamma/LSTM rows are left out


def test_table_4_2_is_built_from_the_inverse_runs(store):
    from hri_workbench.study.registry import load_table

    metrics = {"mae": 5.0, "mae_pitch": 4.0, "mae_yaw": 6.0, "mae_roll": 5.0}
    fill(store, "inverse-full", lambda s: {**metrics, "mae": 5.0 + s.seed})
    out = load_table("table_4_2")(store)
    assert out.loc[("ssv", 10), "runs"] == 3 and out.loc[("ssv", 10), "mean"] == "6.00 ± 1.00"
