"""Throughput of the regression core: rendering heads, and training each backbone.

    make bench            (or: .venv/bin/python benchmarks/bench_regression.py [PROFILE])

Prints images per second for rendering synthetic heads at 64×64 and 224×224 (one process and
all cores), and for training steps (forward, backward, Adam) of VGG-16 and ResNet-50 at the
profile's width and image size, fine-tuning everything or from the Table 6.1 baseline depth;
then whole epochs of ``training.fit`` (uint8 images, mirroring) with and without the frozen
prefix computed once (``TrainConfig.prefix_cache_mb``), as a ratio; and Adam's steps per second
on VGG-16's Table 6.1 trainable parameters with torch's fused kernel (what
:func:`~hri_workbench.regression.training.build_optimizer` builds) against its per-tensor loop.
"""

from __future__ import annotations

import sys
import time

import numpy as np
import torch

import hri_workbench as hw
from hri_workbench.regression.backbones import BackboneConfig, build_backbone
from hri_workbench.regression.training import TrainConfig, fit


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


def fit_rate(arch: str, width: float, size: int, cache_mb: float, n: int = 1024) -> float:
    """Images per second of whole ``fit`` calls (8 epochs, mirroring, batch 64).

    Computing the prefix once costs two forward passes (the images and their mirror images), so
    the gain grows with the number of epochs.
    """
    rng = np.random.default_rng(0)
    X = rng.integers(0, 256, (n, size, size, 3), dtype=np.uint8)
    y = rng.normal(size=(n, 3)).astype(np.float32)
    net = build_backbone(BackboneConfig(arch=arch, width=width, input_size=size))
    cfg = TrainConfig(
        batch_size=64, max_epochs=8, mirror=True, progress=False, prefix_cache_mb=cache_mb
    )
    hist = fit(net, (X, y), None, cfg, mirror_targets=hw.data.faces.pose_mirror_targets)
    return 8 * n / hist.total_seconds


def adam_step_rate(arch: str, width: float, size: int, fused: bool, steps: int = 50) -> float:
    """Adam steps per second on the trainable parameters (fixed gradients), fused or not."""
    net = build_backbone(BackboneConfig(arch=arch, width=width, input_size=size))
    params = list(net.trainable_parameters())
    for p in params:
        p.grad = torch.randn_like(p)
    opt = torch.optim.Adam(params, lr=1e-4, fused=fused)
    opt.step()
    start = time.perf_counter()
    for _ in range(steps):
        opt.step()
    return steps / (time.perf_counter() - start)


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
    print("8 fit() epochs from the Table 6.1 depth (prefix computation included):")
    for arch in ("vgg16", "resnet50"):
        plain = fit_rate(arch, R.width, R.image_size, 0.0)
        cached = fit_rate(arch, R.width, R.image_size, 2048.0)
        print(
            f"  {arch:9s} {plain:7.0f} images/s through the whole net, {cached:7.0f} on the "
            f"cached frozen prefix ({cached / plain:.2f}×)"
        )
    print("Adam steps on the trainable parameters of the Table 6.1 depth:")
    for arch in ("vgg16", "resnet50"):
        loop = adam_step_rate(arch, R.width, R.image_size, fused=False)
        fused = adam_step_rate(arch, R.width, R.image_size, fused=True)
        print(
            f"  {arch:9s} {loop:7.0f} steps/s per-tensor loop, {fused:7.0f} fused "
            f"({fused / loop:.2f}×)"
        )


if __name__ == "__main__":
    main()
