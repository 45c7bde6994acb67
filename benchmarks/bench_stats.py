"""Speed of the §6.4 statistics: rates and ratios against the library calls underneath.

    make bench            (or: .venv/bin/python benchmarks/bench_stats.py)

Prints, for tables of m configurations on n paired samples, how many compare() tables a second
this machine makes, and the ratio of compare()'s time to the m(m-1) bare scipy Wilcoxon calls it
needs (the overhead of Holm, the intervals and the marks); and the speed-up of the vectorised
median-interval coverage simulation over a loop of median_ci calls.
"""

from __future__ import annotations

import time

import numpy as np
from scipy import stats as st

import hri_workbench as hw


def best_of(fn, repeat=5):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    print(f"{'m':>3} {'n':>6} {'tables/s':>10} {'compare / bare wilcoxon':>24}")
    for m, n in [(3, 500), (4, 2000), (8, 2000)]:
        scales = {f"c{i}": 1.0 + 0.05 * i for i in range(m)}
        errs = hw.stats.toy.paired_errors(scales, n, seed=0)
        values = list(errs.values())
        t_compare = best_of(lambda errs=errs: hw.stats.compare(errs))

        def bare(values=values, m=m):
            for i in range(m):
                for j in range(m):
                    if i != j:
                        st.wilcoxon(values[i], values[j], alternative="less")

        t_bare = best_of(bare)
        print(f"{m:>3} {n:>6} {1 / t_compare:>10.1f} {t_compare / t_bare:>24.2f}")

    def draw(rng, shape):
        return rng.lognormal(size=shape)

    trials, size = 2000, 100
    t_vec = best_of(lambda: hw.stats.median_ci_coverage(draw, 1.0, n=size, trials=trials))
    samples = draw(np.random.default_rng(0), (trials, size))
    t_loop = best_of(lambda: [hw.stats.median_ci(s) for s in samples], repeat=2)
    print(
        f"median-interval coverage, {trials} samples of {size}: "
        f"vectorised {trials / t_vec:,.0f} samples/s, {t_loop / t_vec:.0f}x the loop"
    )


if __name__ == "__main__":
    main()
