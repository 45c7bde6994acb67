"""torch's OpenMP threads on a busy machine: spinning (ACTIVE) or sleeping (PASSIVE) waits.

Runs a small ConvNet's training steps for 20 s in a fresh process per setting and prints the
rate and the CPU seconds per step. The package sets ``OMP_WAIT_POLICY=PASSIVE`` when it is
imported (``hri_workbench/__init__.py``); run this once idle and once beside other work (e.g.
``python3 -c "while True: pass"``) to see why.
"""

from __future__ import annotations

import os
import subprocess
import sys

STEP = """
import sys, time, torch
torch.set_num_threads(int(sys.argv[1]))
torch.manual_seed(0)
net = torch.nn.Sequential(
    torch.nn.Conv2d(3, 32, 3, padding=1), torch.nn.ReLU(),
    torch.nn.Conv2d(32, 32, 3, padding=1), torch.nn.ReLU(),
    torch.nn.AdaptiveAvgPool2d(1), torch.nn.Flatten(), torch.nn.Linear(32, 3),
)
opt = torch.optim.SGD(net.parameters(), lr=0.01)
x, y = torch.randn(32, 3, 64, 64), torch.randn(32, 3)
t0, c0, n = time.perf_counter(), time.process_time(), 0
while time.perf_counter() - t0 < float(sys.argv[2]):
    opt.zero_grad()
    torch.nn.functional.mse_loss(net(x), y).backward()
    opt.step()
    n += 1
wall = time.perf_counter() - t0
print(f"{n / wall:.2f} steps/s, {(time.process_time() - c0) / n:.3f} CPU-s a step")
"""


def main(seconds: float = 20.0) -> None:
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    threads = os.cpu_count() or 1
    for policy in (None, "ACTIVE", "PASSIVE"):  # None: the OpenMP runtime's default
        env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
        if policy is not None:
            env["OMP_WAIT_POLICY"] = policy
        out = subprocess.run(
            [sys.executable, "-c", STEP, str(threads), str(seconds)],
            env=env,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        print(f"{threads} threads, OMP_WAIT_POLICY={policy or '(unset)'}: {out}")
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 20.0)
