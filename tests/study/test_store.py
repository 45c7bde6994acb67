import io
import socket
import subprocess
import sys
import time

import numpy as np
import psutil
import pytest

from hri_workbench.study import Grid, StoreError
from hri_workbench.study.store import Owner, pack_arrays


def outcome(**metrics):
    return {
        "status": "done",
        "metrics": metrics,
        "arrays": {"errors_test": np.arange(5.0), "curve": np.ones((3, 2), np.float32)},
        "info": {"epochs": 3},
        "seconds": 1.5,
        "profile": "ci",
    }


def test_results_and_arrays_round_trip_exactly(store):
    grid = Grid.from_configs(
        "g", run="demo.noise", configs=[{"scale": 1.0, "opt": {"lr": 0.1}}, {"scale": 2.0}]
    )
    store.register_grid(grid)
    a, b = grid.runs
    store.record(a, outcome(mae_test=1.0))
    errors = np.random.default_rng(0).normal(size=1000)
    store.record(b, {**outcome(mae_test=2.0), "arrays": {"errors_test": errors}})
    frame = store.results(grid="g")
    assert list(frame["key"]) == [a.key, b.key]
    assert {"key", "run", "version", "seed", "status", "seconds", "profile"} <= set(frame.columns)
    assert {"scale", "opt.lr", "mae_test"} <= set(frame.columns)
    assert frame.loc[0, "opt.lr"] == 0.1 and np.isnan(frame.loc[1, "opt.lr"])
    assert list(store.results(where={"scale": 2.0})["key"]) == [b.key]
    assert store.results(where={"missing": 1}).empty
    np.testing.assert_array_equal(store.arrays(b.key)["errors_test"], errors)
    got = store.arrays(a.key)
    assert got["curve"].dtype == np.float32 and got["curve"].shape == (3, 2)
    with pytest.raises(KeyError, match="no run with key"):
        store.arrays("nope")


def test_arrays_are_stored_without_pickle():
    with pytest.raises(TypeError, match="dtype object"):
        pack_arrays({"bad": np.array([{"a": 1}], dtype=object)})
    blob = pack_arrays({"x": np.arange(3)})
    with np.load(io.BytesIO(blob), allow_pickle=False) as npz:
        assert npz["x"].tolist() == [0, 1, 2]


def test_a_run_of_another_version_under_a_stored_configuration_is_refused(store):
    grid = Grid.from_configs("g", run="demo.noise", configs=[{"scale": 1.0}])
    store.register_grid(grid)
    store.record(grid.runs[0], outcome(mae_test=1.0))
    newer = Grid.from_configs("g2", run="demo.noise", configs=[{"scale": 1.0}])
    newer.version = "2"
    with pytest.raises(StoreError, match=r"version '1'.*runs version '2'.*not mixed"):
        store.register_grid(newer)


def test_a_changed_grid_under_the_same_name_is_refused_unless_allowed(store):
    store.register_grid(Grid.from_configs("g", run="demo.noise", configs=[{"scale": 1.0}]))
    changed = Grid.from_configs("g", run="demo.noise", configs=[{"scale": 1.0}, {"scale": 3.0}])
    with pytest.raises(StoreError, match=r'1 configuration\(s\) added.*\n  \+ \{"scale":3\.0\}'):
        store.register_grid(changed)
    store.register_grid(changed, allow_changed=True)
    assert len(store.grid_keys("g")) == 2
    store.register_grid(changed)  # the same grid again is fine


def dead_owner() -> Owner:
    proc = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(0.2)"])
    start = psutil.Process(proc.pid).create_time()
    proc.wait()
    return Owner("dead", socket.gethostname(), proc.pid, start)


def live_owner() -> Owner:
    parent = psutil.Process().parent()
    return Owner("live", socket.gethostname(), parent.pid, parent.create_time())


def test_claims_are_exclusive_and_a_dead_owners_are_taken_over(store):
    grid = Grid.from_configs("g", run="demo.noise", configs=[{"i": i} for i in range(4)])
    store.register_grid(grid)
    specs = grid.runs
    me = Owner.this_process()
    got, skipped = store.claim(specs[:2], live_owner(), 10)
    assert len(got) == 2 and not skipped
    store.claim(specs[2:3], dead_owner(), 10)
    store.record(specs[3], outcome(mae_test=0.0))
    got, skipped = store.claim(specs, me, 10)
    # the live owner keeps its two; the dead one's is taken over; the done one is skipped
    assert [s.key for s in got] == [specs[2].key]
    assert skipped == {specs[0].key, specs[1].key, specs[3].key}
    assert store.live_claims(me) == {specs[2].key: me.id, **dict.fromkeys(
        (specs[0].key, specs[1].key), "live")}  # fmt: skip
    store.release(me)
    assert specs[2].key not in store.live_claims(me)


def test_a_claim_from_another_host_holds_until_its_lease_expires(store):
    grid = Grid.from_configs("g", run="demo.noise", configs=[{"i": 0}])
    store.register_grid(grid)
    other = Owner("far", "another-host", 1, 0.0)
    store.claim(grid.runs, other, 1)
    me = Owner.this_process()
    assert store.claim(grid.runs, me, 1)[0] == []
    store.conn.execute("UPDATE claims SET lease_until = ?", (time.time() - 1,))
    assert store.claim(grid.runs, me, 1)[0] == grid.runs


def test_failed_runs_keep_their_traceback(store):
    grid = Grid.from_configs("g", run="demo.noise", configs=[{"i": 0}])
    store.register_grid(grid)
    store.record(grid.runs[0], {"status": "failed", "error": "Traceback: boom"})
    failed = store.failed("g")
    assert failed.loc[0, "error"] == "Traceback: boom" and failed.loc[0, "config"] == {"i": 0}
    assert store.results("g").empty
