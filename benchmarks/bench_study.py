"""Speed of the study engine (issue 16): overhead, scaling over workers, the store.

    .venv/bin/python benchmarks/bench_study.py [--quick]

Prints

- the share of a run's wall time spent outside the run function (claims, the store,
  scheduling, worker start-up) on short ``demo.noise`` runs that sleep, 2 workers;
- scaling: the same CPU-bound ``demo.busy`` runs (about 2 s each, one thread) on 1 and on 2
  single-threaded workers, the ratio of the wall times, for the local process pool (the
  default) and a ``dask.distributed.LocalCluster``;
- the store: 10 000 recorded runs of 1 000 per-sample errors each, the time to write them, and a
  table-like query (every run's metrics as a pandas frame, then the error arrays of 30
  configurations × their seeds) — aim under 2 s.

The figures depend on the load of the machine: the load average is printed with them.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from hri_workbench import study
from hri_workbench.study import Grid, Store


def overhead(tmp: Path, n_runs: int, sleep: float) -> None:
    configs = [{"tag": f"o{i}", "sleep": sleep, "n": 1000} for i in range(n_runs)]
    grid = Grid.from_configs("overhead", run="demo.noise", configs=configs)
    store = Store(tmp / "overhead.sqlite")
    start = time.perf_counter()
    study.run(grid, store, workers=2, progress=False)
    wall = time.perf_counter() - start
    busy = store.results(grid="overhead")["seconds"].sum()
    first = store.conn.execute("SELECT min(started), max(finished) FROM runs").fetchone()
    steady = first[1] - first[0]
    print(
        f"overhead: {n_runs} runs of {sleep:.2f} s on 2 workers: wall {wall:.2f} s, "
        f"in the run function {busy:.2f} s; outside it: {1 - busy / (2 * wall):.1%} of the "
        f"workers' time with the pool's start-up, {1 - busy / (2 * steady):.1%} without"
    )


def scaling(tmp: Path, n_runs: int, steps: int) -> None:
    configs = [{"steps": steps, "i": i} for i in range(n_runs)]
    for scheduler in (None, "dask-local"):
        times, per_run = {}, {}
        for workers in (1, 2):
            name = f"scaling-{scheduler}-{workers}"
            grid = Grid.from_configs(name, run="demo.busy", configs=configs)
            store = Store(tmp / f"{name}.sqlite")
            start = time.perf_counter()
            study.run(grid, store, scheduler=scheduler, workers=workers, progress=False)
            times[workers] = time.perf_counter() - start
            per_run[workers] = store.results(grid=name)["seconds"].mean()
        label = scheduler or "process pool"
        print(
            f"scaling ({label}): {n_runs} runs: 1 worker {times[1]:.1f} s "
            f"({per_run[1]:.2f} s a run), 2 workers {times[2]:.1f} s ({per_run[2]:.2f} s a run), "
            f"ratio {times[1] / times[2]:.2f}"
        )


def store_speed(tmp: Path, n_runs: int, n_errors: int, seeds: int) -> None:
    store = Store(tmp / "big.sqlite")
    rng = np.random.default_rng(0)
    n_configs = n_runs // seeds
    grid = Grid.from_configs(
        "big", run="demo.noise", configs=[{"i": i} for i in range(n_configs)], seeds=seeds
    )
    store.register_grid(grid)
    errors = rng.random((64, n_errors))
    start = time.perf_counter()
    for j, spec in enumerate(grid.runs):
        metrics = {"mae_test": float(j), "mse_test": 2.0 * j, "mae_train": 0.5}
        outcome = {"status": "done", "metrics": metrics, "seconds": 1.0, "profile": "ci"}
        store.record(spec, {**outcome, "arrays": {"errors_test": errors[j % 64]}})
    write = time.perf_counter() - start
    store.close()
    store = Store(tmp / "big.sqlite")
    start = time.perf_counter()
    frame = store.results(grid="big")
    chosen = frame[frame["i"] < 30]
    arrays = [store.arrays(k)["errors_test"] for k in chosen["key"]]
    query = time.perf_counter() - start
    size = (tmp / "big.sqlite").stat().st_size / 2**20
    print(
        f"store: {n_runs} runs of {n_errors} errors written in {write:.1f} s "
        f"({n_runs / write:.0f} runs/s, {size:.0f} MiB); the table query (metrics of all "
        f"{len(frame)} runs, then {len(arrays)} error arrays of 30 configurations) {query:.2f} s"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="smaller sizes")
    args = parser.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        overhead(tmp, 10 if args.quick else 40, 0.5)
        scaling(tmp, 2 if args.quick else 4, 800 if args.quick else 2000)
        store_speed(tmp, 1000 if args.quick else 10_000, 1000, 5)
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
