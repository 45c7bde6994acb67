"""Throughput of the regression core: rendering heads, and training each backbone.

    make bench            (or: .venv/bin/python benchmarks/bench_regression.py [PROFILE])

Prints images per second for rendering synthetic heads at 64×64 and 224×224 (one process and
all cores), and for training steps (forward, backward, Adam) of VGG-16 and ResNet-50 at the
profile's width and image size, fine-tuning everything or from the Table 6.1 baseline depth.
"""

from __future__ import annotations

import sys
import time

import torch

import hri_workbench as hw
from hri_workbench.regression.backbones import BackboneConfig, build_backbone


def render_rate(n: int, size: int, workers: int) -> float:
    start = time.perf_counter()
    hw.data.faces.render_heads(
        n,
        n_identities=20,
        image_size=size,
        seed=123,
        n_workers=workers,
        progress=False,
        use_cache=False,
    )
    return n / (time.perf_counter() - start)


def train_rate(
    arch: str, width: float, size: int, finetune_from: str | None, batch: int = 64, steps: int = 5
) -> float:
    net = build_backbone(
        BackboneConfig(arch=arch, width=width, input_size=size, finetune_from=finetune_from)
    )
    opt = torch.optim.Adam(net.trainable_parameters(), lr=1e-4)
    x, y = torch.randn(batch, 3, size, size), torch.randn(batch, 3)

    def step():
        opt.zero_grad()
        torch.nn.functional.mse_loss(net(x), y).backward()
        opt.step()

    step()
    start = time.perf_counter()
    for _ in range(steps):
        step()
    return steps * batch / (time.perf_counter() - start)


def main() -> None:
    profile = hw.profile(sys.argv[1] if len(sys.argv) > 1 else None)
    hw.seed_everything(0)
    cores = hw.profiles.n_cores()
    print(f"rendering synthetic heads ({cores} cores):")
    for size, n in ((64, 4000), (224, 600)):
        one, all_ = render_rate(n, size, 1), render_rate(n, size, cores)
        print(f"  {size}×{size}: {one:7.0f} images/s in one process, {all_:7.0f} with {cores}")
    R = profile.regression
    print(
        f"training steps at profile {profile.name!r} (width {R.width}, {R.image_size}×"
        f"{R.image_size}, batch 64, {torch.get_num_threads()} threads):"
    )
    for arch in ("vgg16", "resnet50"):
        full = train_rate(arch, R.width, R.image_size, "CB1")
        base = train_rate(arch, R.width, R.image_size, None)
        print(
            f"  {arch:9s} {full:7.0f} images/s training every block, "
            f"{base:7.0f} from the Table 6.1 depth"
        )


if __name__ == "__main__":
    main()
