"""Independent jobs side by side (hri_workbench.parallel)."""

from __future__ import annotations

import os

import numpy as np
import pytest

from hri_workbench.parallel import _submission_order, n_jobs, run_jobs


def draw(seed: int, n: int = 3):
    """A job that seeds itself, and says how many threads it was given."""
    import torch

    return np.random.default_rng(seed).normal(size=n), torch.get_num_threads(), os.getpid()


def fail_on_two(x):
    if x == 2:
        raise ValueError(f"job {x} failed")
    return x


def test_workers_give_the_results_of_one_process_in_the_jobs_order():
    jobs = [{"seed": s} for s in (5, 1, 4, 2)]
    alone = run_jobs(draw, jobs, workers=1, progress=False)
    side_by_side = run_jobs(draw, jobs, workers=2, progress=False)
    for (a, _, _), (b, threads, pid) in zip(alone, side_by_side, strict=True):
        np.testing.assert_array_equal(a, b)
        assert threads == 1 and pid != os.getpid()  # a worker, one thread
    assert alone[0][2] == os.getpid()  # one worker: this process


def test_a_failing_job_raises_its_error():
    with pytest.raises(ValueError, match="job 2 failed"):
        run_jobs(fail_on_two, [{"x": 1}, {"x": 2}, {"x": 3}], workers=2, progress=False)


def test_how_many_workers(monkeypatch):
    monkeypatch.setenv("HRI_PROFILE", "ci")
    monkeypatch.delenv("HRI_JOBS", raising=False)
    assert n_jobs(8) == 1  # ci's jobs are too small to pay a worker's start
    monkeypatch.setenv("HRI_PROFILE", "class")
    monkeypatch.setenv("HRI_NUM_THREADS", "4")
    assert n_jobs(8) == 4 and n_jobs(3) == 3
    monkeypatch.setenv("HRI_JOBS", "2")
    assert n_jobs(8) == 2
    monkeypatch.setenv("HRI_JOBS", "0")
    with pytest.raises(ValueError, match="HRI_JOBS must be a positive integer, got '0'"):
        n_jobs(8)


def test_jobs_with_costs_start_longest_first_and_come_back_in_their_order():
    jobs = [{"seed": s} for s in (5, 1, 4, 2, 3)]
    cost = [1.0, 3.0, 2.0, 3.0, 0.5]
    assert _submission_order(5, cost) == [1, 3, 2, 0, 4]  # longest first, ties in job order
    assert _submission_order(3, None) == [0, 1, 2]
    alone = run_jobs(draw, jobs, workers=1, progress=False)
    longest_first = run_jobs(draw, jobs, workers=2, progress=False, cost=cost)
    for (a, _, _), (b, _, _) in zip(alone, longest_first, strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("cost", [[1.0, 2.0], [1.0, 2.0, float("nan")]])
def test_a_cost_per_job_or_an_error(cost):
    with pytest.raises(ValueError, match=r"cost must hold one finite number per job \(3\)"):
        run_jobs(fail_on_two, [{"x": 1}, {"x": 3}, {"x": 4}], workers=1, progress=False, cost=cost)
