"""Throughput of chapter 6's study: runs per hour of each network on each problem.

    make bench            (or: .venv/bin/python benchmarks/bench_analysis.py [PROFILE])

Trains the Table 6.1 baseline of VGG-16 and ResNet-50 on the Biwi-, FLD- and Parse-like
problems with the profile's sizes (the data and the pretrained trunks are built first and not
timed) and prints each run's seconds, the runs per hour, and ResNet-50's time over VGG-16's on
the same problem. These figures size the ``class`` grid (``analysis-class.toml``).
"""

from __future__ import annotations

import sys
import time

import hri_workbench as hw
from hri_workbench.analysis.problems import PROBLEMS, load_problem
from hri_workbench.analysis.runs import deep_regression, pretrained_trunk


def main(profile_name: str) -> None:
    P = hw.profile(profile_name)
    for network in ("vgg16", "resnet50"):
        pretrained_trunk(network, P.regression, P.analysis.resnet_pretrain_epochs)
    for problem in PROBLEMS:
        load_problem(problem, sizes=P.analysis, image_size=P.regression.image_size)
    print(f"profile {profile_name}: seconds per run of the Table 6.1 baseline (1 process)")
    for problem in PROBLEMS:
        seconds = {}
        for network in ("vgg16", "resnet50"):
            start = time.perf_counter()
            out = deep_regression({"problem": problem, "network": network, "profile": P.name}, 0)
            seconds[network] = time.perf_counter() - start
            metrics = out.metrics
            print(
                f"  {problem:5s} {network:8s} {seconds[network]:7.1f} s  "
                f"{3600 / seconds[network]:6.0f} runs/hour  "
                f"({metrics['epochs_trained']:.0f} epochs)"
            )
        print(f"  {problem:5s} ResNet-50 / VGG-16: {seconds['resnet50'] / seconds['vgg16']:.2f}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "class")
