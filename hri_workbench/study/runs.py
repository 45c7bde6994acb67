"""The run functions and tables the package registers on the study engine.

- ``demo.noise`` and ``demo.busy``: small runs without science, for the ``demo`` grid, the
  engine's tests and ``benchmarks/bench_study.py``; ``demo.noise`` can sleep, fail on purpose
  and log its start and end to a file (what the kill-and-resume tests read).
- the table ``demo``: the ``demo`` grid's mean error per configuration.

Chapter 6's run (``analysis.deep_regression``) and tables are registered by its own modules
(:data:`hri_workbench.study.registry.PROVIDERS`).
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import pandas as pd

from .registry import RunResult, register, table
from .store import Store

__all__ = ["busy", "demo_table", "noise"]


def _log(path: str | None, line: str) -> None:
    """Append one line to ``path`` (``O_APPEND``: lines of several processes do not mix)."""
    if path:
        fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            os.write(fd, (line + "\n").encode())
        finally:
            os.close(fd)


@register("demo.noise", version="1")
def noise(config: dict, seed: int) -> RunResult:
    """Per-sample errors ``|N(0, scale²)|`` of ``n`` samples: a stand-in for a training run.

    ``config``: ``n`` (default 100), ``scale`` (1.0), ``sleep`` seconds (0), ``fail`` (raise a
    ``RuntimeError``), ``log`` (a file to which ``start KEY`` and ``end KEY`` lines are
    appended, the key being ``config["tag"]`` and the seed).
    """
    tag = f"{config.get('tag', '')}/{seed}"
    _log(config.get("log"), f"start {tag} {os.getpid()}")
    time.sleep(float(config.get("sleep", 0.0)))
    if config.get("fail"):
        raise RuntimeError(f"demo.noise failed on purpose (seed {seed})")
    rng = np.random.default_rng(seed)
    errors = np.abs(
        rng.normal(scale=float(config.get("scale", 1.0)), size=int(config.get("n", 100)))
    )
    curve = np.linspace(1.0, 0.1, 5) * errors.mean()
    _log(config.get("log"), f"end {tag} {os.getpid()}")
    return RunResult(
        metrics={"mae_test": float(errors.mean()), "mse_test": float(np.mean(errors**2))},
        arrays={"errors_test": errors, "loss_curve": curve},
        info={"n": int(errors.size)},
    )


@register("demo.busy", version="1")
def busy(config: dict, seed: int) -> RunResult:
    """CPU-bound work of about ``config["seconds"]`` (default 2): what the scaling benchmark runs.

    A fixed amount of work (``config["steps"]`` products of 200 × 200 matrices, one thread), so
    that two of them side by side on two cores take the time of one.
    """
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(200, 200)) / 20.0
    x = np.eye(200)
    for _ in range(int(config.get("steps", 2000))):
        x = np.tanh(a @ x)
    return RunResult(metrics={"checksum": float(x.sum())})


@table("demo")
def demo_table(store: Store) -> pd.DataFrame:
    """The ``demo`` grid's runs: mean test MAE and MSE over seeds, per scale."""
    frame = store.results(grid="demo")
    if frame.empty:
        return pd.DataFrame(columns=["scale", "runs", "mae_test", "mse_test"])
    out = frame.groupby("scale").agg(
        runs=("key", "size"), mae_test=("mae_test", "mean"), mse_test=("mse_test", "mean")
    )
    return out.reset_index()


def demo_log(path: str | os.PathLike) -> list[tuple[str, str]]:
    """The ``(event, tag)`` lines of a ``demo.noise`` log (``start``/``end``, ``tag/seed``)."""
    lines = Path(path).read_text().splitlines() if Path(path).exists() else []
    return [tuple(line.split()[:2]) for line in lines if line.strip()]
