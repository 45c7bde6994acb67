"""Throughput of the Parse-like body renderer (thesis §6.2.2) and of its rotation augmentation.

    .venv/bin/python benchmarks/bench_bodies.py [N_IMAGES]

Prints images per second for rendering bodies at 64×64 and 128×128 with one process and with
all cores (the aim: at least 50 images/s at 64 px on 2 cores), and for rotating images by
§6.2.2's 49 angles (rotated images per second).
"""

from __future__ import annotations

import sys
import time

import hri_workbench as hw
from hri_workbench.profiles import n_cores


def render_rate(n: int, size: int, workers: int) -> float:
    """Rendered images per second (no cache)."""
    start = time.perf_counter()
    hw.data.bodies.render_bodies(
        n, n_identities=20, image_size=size, seed=123, n_workers=workers,
        progress=False, use_cache=False,
    )  # fmt: skip
    return n / (time.perf_counter() - start)


def rotate_rate(n: int, size: int) -> float:
    """Rotated images per second over §6.2.2's 49 angles."""
    data = hw.data.bodies.render_bodies(
        n, n_identities=5, image_size=size, n_workers=1, progress=False, use_cache=False
    )
    angles = hw.data.bodies.rotation_angles()
    start = time.perf_counter()
    hw.data.bodies.rotate(data, angles, fill="mean")
    return n * len(angles) / (time.perf_counter() - start)


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 400
    cores = n_cores()
    for size in (64, 128):
        for workers in sorted({1, cores}):
            rate = render_rate(n, size, workers)
            print(f"render bodies {size}x{size}, {workers} process(es): {rate:7.1f} images/s")
    for size in (64, 128):
        print(f"rotate {size}x{size} by 49 angles: {rotate_rate(50, size):7.0f} images/s")


if __name__ == "__main__":
    main()
