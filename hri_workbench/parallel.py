"""Independent fits side by side: the runs of a table in worker processes, one thread each.

Most experiments of the notebooks are many independent fits (the seeds of a table cell, the
trainings of a grid). A structured SVM, libsvm or a small network's training keeps one core busy
at most, so on a 2-core laptop two of them side by side take about the time of one.
:func:`run_jobs` runs ``fn(**job)`` for every job in joblib's process pool (loky, whose workers
stay up between calls), each worker with one thread for torch and the BLAS, and returns the
results in the order of the jobs, with a progress bar as they end. Jobs of unequal length can
say how long each is expected to take (``cost``): the pool then starts the longest first, so that
no worker is left with a long job at the end while the others wait (the results still come back
in the order of the jobs).

How many workers: ``HRI_JOBS`` when set, else 1 in the ``ci`` profile (its jobs are too small to
pay a worker's start-up) and the machine's cores (:func:`hri_workbench.profiles.n_cores`)
otherwise. With one worker, the jobs run in this process, with its threads. Results are the same
for a given machine and profile; a worker's single thread may round floats differently from two
threads, so a run with another ``HRI_JOBS`` can differ in the last digits.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from joblib import Parallel, delayed

from .profiles import n_cores, profile
from .progress import finish, progress_bar

__all__ = ["n_jobs", "run_jobs"]


def n_jobs(n_tasks: int | None = None) -> int:
    """Worker processes for ``n_tasks`` jobs: ``HRI_JOBS``, else 1 in ``ci`` and the cores.

    Raises
    ------
    ValueError
        When ``HRI_JOBS`` is not a positive integer.
    """
    value = os.environ.get("HRI_JOBS", "").strip()
    if value:
        if not value.isdigit() or int(value) < 1:
            raise ValueError(f"HRI_JOBS must be a positive integer, got {value!r}")
        jobs = int(value)
    else:
        jobs = 1 if profile().name == "ci" else n_cores()
    return max(1, min(jobs, n_tasks)) if n_tasks is not None else jobs


def _one_thread_call(fn: Callable, job: Mapping[str, Any]):
    """Run ``fn(**job)`` in a worker with one thread (torch, and the seeding's own setting)."""
    os.environ["HRI_NUM_THREADS"] = "1"  # what seed_everything and configure_torch read
    import torch  # local: a worker of a job that never uses torch does not load it for nothing

    torch.set_num_threads(1)
    return fn(**job)


def run_jobs(
    fn: Callable,
    jobs: Sequence[Mapping[str, Any]],
    *,
    workers: int | None = None,
    desc: str | None = None,
    progress: bool = True,
    cost: Sequence[float] | None = None,
) -> list:
    """``[fn(**job) for job in jobs]``, side by side in worker processes when there are several.

    Parameters
    ----------
    fn : callable
        A module-level function (the workers import it by name).
    jobs : sequence of mapping
        Keyword arguments of each call; every job seeds itself (a ``seed`` of its own).
    workers : int, optional
        Worker processes; default :func:`n_jobs`.
    desc : str, optional
        The progress bar's label.
    progress : bool, default True
    cost : sequence of float, optional
        Each job's expected duration, in any unit (a count of trainings will do): with several
        workers the jobs start longest first (ties in the order of ``jobs``), a greedy
        longest-processing-time schedule. With one worker, or without ``cost``, they run in the
        order of ``jobs``. Every job seeds itself, so its result does not depend on when or where
        it runs.

    Returns
    -------
    list
        The results, in the order of ``jobs``.

    Raises
    ------
    ValueError
        When ``cost`` does not give one finite number per job.
    """
    jobs = list(jobs)
    order = _submission_order(len(jobs), cost)
    workers = n_jobs(len(jobs)) if workers is None else max(1, min(int(workers), len(jobs) or 1))
    bar = progress_bar(total=len(jobs), desc=desc, disable=not progress)
    results = []
    if workers == 1:
        for job in jobs:
            results.append(fn(**job))
            bar.update(1)
    else:
        done = [None] * len(jobs)
        pool = Parallel(n_jobs=workers, backend="loky", return_as="generator")
        calls = (delayed(_one_thread_call)(fn, jobs[i]) for i in order)
        for i, result in zip(order, pool(calls), strict=True):
            done[i] = result
            bar.update(1)
        results = done
    finish(bar)
    return results


def _submission_order(n: int, cost: Sequence[float] | None) -> list[int]:
    """The jobs' indices, longest ``cost`` first (stable: ties keep their order)."""
    if cost is None:
        return list(range(n))
    cost = [float(c) for c in cost]
    if len(cost) != n or not all(math.isfinite(c) for c in cost):
        raise ValueError(f"cost must hold one finite number per job ({n}), got {cost!r}")
    return sorted(range(n), key=lambda i: -cost[i])
