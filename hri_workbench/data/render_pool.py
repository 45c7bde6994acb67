"""Render a synthetic data set in chunks, over worker processes: one loop for every renderer.

The head renderer (:mod:`hri_workbench.data.faces.renderer`) and the body renderer
(:mod:`hri_workbench.data.bodies.renderer`) are pybullet scenes that draw one image per row of a
table of draws (poses, identities, lights, ...). Both render the rows in chunks sorted by
identity (so that a worker loads each person's meshes once per chunk), in this process or in a
pool of processes, each holding one renderer, and write every chunk's arrays back at the rows it
came from: the result is the same whatever the number of workers.

A renderer is built by ``factory(*args)`` and needs ``render(draws) -> dict of arrays`` (one
entry per row of ``draws``) and ``close()``; the draws need ``len()`` and ``take(rows)``.
"""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

__all__ = ["render_in_chunks"]

_worker: Any = None  # the renderer of a worker process, built once by _init_worker


def _init_worker(factory: Callable, args: Sequence) -> None:
    global _worker
    _worker = factory(*args)


def _render_in_worker(draws) -> dict[str, np.ndarray]:
    assert _worker is not None, "the worker's renderer was not built"
    return _worker.render(draws)


def render_in_chunks(
    factory: Callable,
    args: Sequence,
    draws,
    identity: np.ndarray,
    out: dict[str, np.ndarray],
    n_workers: int = 1,
    chunk: int = 128,
    progress: Callable[[int], Any] | None = None,
) -> dict[str, np.ndarray]:
    """Fill ``out`` with the renders of every row of ``draws``; the same for any ``n_workers``.

    Parameters
    ----------
    factory, args : callable and its arguments
        ``factory(*args)`` builds a renderer (a class of a module, so that a spawned worker can
        import it).
    draws : table of draws
        What to render, with ``len(draws)`` rows and ``draws.take(rows)``.
    identity : ndarray of shape (len(draws),)
        Each row's identity: the chunks follow its stable sort.
    out : dict of str to ndarray
        Preallocated arrays, each with ``len(draws)`` rows and one key per array the renderer
        returns; filled in place and returned.
    n_workers : int
        Worker processes (``fork`` where the platform has it, else ``spawn``); 1 renders here.
    chunk : int
        Rows per chunk.
    progress : callable, optional
        Given the number of rows finished after each chunk.
    """
    if len(identity) != len(draws):
        raise ValueError(f"identity has {len(identity)} rows, the draws {len(draws)}")
    order = np.argsort(identity, kind="stable")
    pieces = [
        (rows, draws.take(rows))
        for rows in (order[start : start + chunk] for start in range(0, len(order), chunk))
    ]

    def store(rows, result):
        for key, value in result.items():
            out[key][rows] = value
        if progress is not None:
            progress(len(rows))

    if n_workers <= 1 or len(pieces) <= 1:
        renderer = factory(*args)
        try:
            for rows, sub in pieces:
                store(rows, renderer.render(sub))
        finally:
            renderer.close()
        return out
    method = "fork" if "fork" in mp.get_all_start_methods() else "spawn"
    with ProcessPoolExecutor(
        max_workers=n_workers,
        mp_context=mp.get_context(method),
        initializer=_init_worker,
        initargs=(factory, tuple(args)),
    ) as pool:
        results = pool.map(_render_in_worker, [sub for _, sub in pieces])
        for (rows, _), result in zip(pieces, results, strict=True):
            store(rows, result)
    return out
