"""Speed of the gaze environments and of one DQN training.

The simulated environment (Appendix A.1), the NAO scene and one DQN training (§3.6.3).

    .venv/bin/python benchmarks/bench_gaze.py [--steps S] [--train [STEPS]]

1. Environment steps per second with random actions: the single ``gymnasium.Env`` form
   (:class:`~hri_workbench.gaze.env.SingleGazeEnv`), and :class:`SimulatedGazeEnv` with 1 and 256
   environments (one vector step of 256 environments is 256 steps). BLAS and OpenMP are held to
   one thread, so the figures are per core. The aim is ≥ 50 000 steps/s with 256 environments.
2. The NAO scene (:class:`~hri_workbench.gaze.nao.env.NaoGazeEnv`): scene steps per second with
   random actions and no rendering (perception included: projection, ray tests, speech), and
   head-camera frames per second at 640 × 480 (TinyRenderer), in the scene and in a fixed scene
   of NAO, a floor and three person-sized boxes. The aim is ≥ 200 steps/s and ≥ 10 frames/s
   (NAOLab's rate, §3.6.3).
3. The recorded environment (:class:`~hri_workbench.gaze.recorded.RecordedGazeEnv`, §3.6.3) on
   the synthetic AVDIAR analogue: steps per second with 64 environments (and 1), process CPU
   time so that the rate is per core whatever the load. The aim is ≥ 20 000 steps/s with 64.
4. ``--train``: the wall time of one LFNet training (default 150 000 environment steps, the
   thesis's length; the thesis: "approximately 45 minutes" on its CPU) with the default
   :class:`~hri_workbench.gaze.dqn.DQNConfig`, on both cores.

Timings are wall-clock and move with the machine's load (the script prints the load average).
Not part of the test suite.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import argparse
import math
import time

import numpy as np
import pybullet as p
import torch

from hri_workbench.gaze.dqn import DQNConfig, train_dqn
from hri_workbench.gaze.env import SimulatedGazeEnv, SingleGazeEnv
from hri_workbench.gaze.nao.env import NaoGazeEnv
from hri_workbench.gaze.nao.robot import IMAGE_SIZE, NaoRobot
from hri_workbench.gaze.recorded import RecordedGazeEnv


def env_rate(n_envs: int, steps: int, single: bool = False) -> float:
    """Environment steps per second (random actions)."""
    rng = np.random.default_rng(0)
    if single:
        env = SingleGazeEnv(seed=0)
        env.reset(seed=0)
        actions = rng.integers(0, 5, steps)
        start = time.perf_counter()
        for a in actions:
            _, _, _, trunc, _ = env.step(int(a))
            if trunc:
                env.reset()
        return steps / (time.perf_counter() - start)
    env = SimulatedGazeEnv(n_envs=n_envs, seed=0)
    env.reset(seed=0)
    vector_steps = max(1, steps // n_envs)
    actions = rng.integers(0, 5, (vector_steps, n_envs))
    start = time.perf_counter()
    for a in actions:
        env.step(a)
    return vector_steps * n_envs / (time.perf_counter() - start)


def recorded_rate(n_envs: int, steps: int) -> float:
    """Recorded-environment steps per CPU second of this process (random actions)."""
    env = RecordedGazeEnv(n_envs, seed=0)
    env.reset(seed=0)
    vector_steps = max(1, steps // n_envs)
    actions = np.random.default_rng(0).integers(0, 5, (vector_steps, n_envs))
    start = time.process_time()
    for a in actions:
        env.step(a)
    return vector_steps * n_envs / (time.process_time() - start)


def nao_rates(steps: int = 300, frames: int = 20) -> tuple[float, float]:
    """NAO scene steps/s (no rendering) and camera frames/s at 640 × 480."""
    env = NaoGazeEnv(reward="speaker")
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    start = time.perf_counter()
    for a in rng.integers(0, 5, steps):
        _, _, _, trunc, _ = env.step(int(a))
        if trunc:
            env.reset()
    step_rate = steps / (time.perf_counter() - start)
    start = time.perf_counter()
    for _ in range(frames):
        env.render()
    frame_rate = frames / (time.perf_counter() - start)
    env.close()
    return step_rate, frame_rate


def camera_rate(n: int = 20, width: int = IMAGE_SIZE[0], height: int = IMAGE_SIZE[1]) -> float:
    """Frames per second of :meth:`NaoRobot.camera_image` (tiny renderer).

    Over ``n`` frames after one warm-up frame, in a scene of NAO, a floor and three person-sized
    boxes 1.5–2 m in front (its own DIRECT client; the head sweeps a little between frames).
    """
    cid = p.connect(p.DIRECT)
    try:
        robot = NaoRobot(cid)
        floor = p.createVisualShape(p.GEOM_BOX, halfExtents=[5, 5, 0.005],
                                    rgbaColor=[0.5, 0.5, 0.5, 1], physicsClientId=cid)  # fmt: skip
        p.createMultiBody(0, -1, floor, basePosition=[0, 0, -0.005], physicsClientId=cid)
        person = p.createVisualShape(p.GEOM_BOX, halfExtents=[0.12, 0.22, 0.85],
                                     rgbaColor=[0.2, 0.3, 0.8, 1], physicsClientId=cid)  # fmt: skip
        for x, y in ((1.5, 0.5), (2.0, 0.0), (1.7, -0.6)):
            p.createMultiBody(0, -1, person, basePosition=[x, y, 0.85], physicsClientId=cid)
        robot.set_head(0.0, -0.3)
        robot.camera_image(width, height)
        t0 = time.perf_counter()
        for i in range(n):
            robot.set_head(0.3 * math.sin(i / 5), -0.3)
            robot.camera_image(width, height)
        return n / (time.perf_counter() - t0)
    finally:
        p.disconnect(cid)


def train_seconds(steps: int) -> None:
    """Print the wall time of one LFNet training of ``steps`` environment steps."""
    torch.set_num_threads(2)
    cfg = DQNConfig(total_steps=steps, net="LFNet", seed=0, progress=False)
    env = SimulatedGazeEnv(n_envs=cfg.n_envs, reward="face", seed=0)
    start = time.perf_counter()
    agent = train_dqn(env, cfg)
    seconds = time.perf_counter() - start
    print(
        f"LFNet, {steps} steps: {seconds:.0f} s ({steps / seconds:.0f} steps/s); "
        f"final reward {agent.final_reward:.3f}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=200_000, help="environment steps per rate")
    parser.add_argument("--train", type=int, nargs="?", const=150_000, default=None)
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}")
    # warm up: the pose set and its distance matrix are built once per process
    env_rate(16, 1_000)
    single = env_rate(1, args.steps // 20, single=True)
    one = env_rate(1, args.steps // 20)
    many = env_rate(256, args.steps)
    print(f"SingleGazeEnv            {single:10.0f} steps/s")
    print(f"SimulatedGazeEnv(1)      {one:10.0f} steps/s")
    print(f"SimulatedGazeEnv(256)    {many:10.0f} steps/s  ({many / one:.0f}x one environment)")
    recorded_rate(8, 1_000)  # warm up: the data set is generated (cached) and loaded once
    rec_one = recorded_rate(1, args.steps // 20)
    rec_many = recorded_rate(64, args.steps)
    print(f"RecordedGazeEnv(1)       {rec_one:10.0f} steps/s (CPU time)")
    print(f"RecordedGazeEnv(64)      {rec_many:10.0f} steps/s (CPU time)")
    nao_steps, nao_frames = nao_rates()
    print(f"NaoGazeEnv               {nao_steps:10.0f} steps/s (no rendering)")
    print(f"NAO head camera 640x480  {nao_frames:10.1f} frames/s (in the scene)")
    print(f"NAO head camera 640x480  {camera_rate():10.1f} frames/s (NAO and three boxes)")
    if args.train:
        train_seconds(args.train)


if __name__ == "__main__":
    main()
