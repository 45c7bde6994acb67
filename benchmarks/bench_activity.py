"""Speed of chapter 2's pipeline (notebook 02) as rates and ratios.

    .venv/bin/python benchmarks/bench_activity.py [--sequences N]

1. Staging (:func:`~hri_workbench.activity.video.simulate`: kinematics and annotation, no
   pixels) of one dataset-A sequence of 100 frames at the ``class`` size, frames/s.
2. Rendering (pybullet TinyRenderer) of annotated frames at the ``class`` size, frames/s, and
   the one-off set-up of a sequence's scenery, seconds.
3. HOG of person boxes (scikit-image), boxes/s.
4. The linear SVM of φ1 (:class:`~hri_workbench.activity.model.CalibratedLinearSVM`) on the
   trajectory Fisher vectors of dataset A: seconds per fit with the features as they are against
   standardised (the ratio is why ``standardize`` is off for HOG and Fisher vectors).
5. Loss-augmented inference, the structured SVM's oracle (eq. 2.8), on A's frames with the full
   model's weights: calls/s by exact enumeration (M^I <= 50 000) and by ICM (larger frames).

BLAS and OpenMP are held to one thread, so the figures are per core; they move with the machine's
load (printed). Not part of the test suite.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import argparse
import dataclasses
import time

import numpy as np

import hri_workbench as hw
from hri_workbench.activity import experiments as c2
from hri_workbench.activity.energy import MAX_ENUMERATION
from hri_workbench.activity.features import hog_features
from hri_workbench.activity.model import CalibratedLinearSVM, GroupActivityModel
from hri_workbench.activity.video import render, simulate


def bench_simulate(sizes) -> None:
    start = time.perf_counter()
    simulate("A", 100, seed=0, size=tuple(sizes.image_size))
    print(f"simulate: {100 / (time.perf_counter() - start):.0f} frames/s (no pixels)")


def bench_render(seq, frames):
    start = time.perf_counter()
    render(seq, frames=frames[:1])
    setup = time.perf_counter() - start
    start = time.perf_counter()
    video = render(seq, frames=frames)
    per_frame = max((time.perf_counter() - start - setup) / max(len(frames) - 1, 1), 1e-9)
    print(
        f"render: {1 / per_frame:.1f} frames/s at {tuple(seq.camera['size'])}, "
        f"{setup:.2f} s to set up the scenery ({seq.n_people} people)"
    )
    return video


def bench_hog(seq, video, frames) -> None:
    keep = [np.all(np.isfinite(seq.boxes[t]), axis=1) for t in frames]  # persons in view
    boxes = np.concatenate([seq.boxes[t][k] for t, k in zip(frames, keep, strict=True)])
    images = np.concatenate(
        [
            np.broadcast_to(img, (int(k.sum()), *img.shape))
            for k, img in zip(keep, video.frames, strict=True)
        ]
    )
    start = time.perf_counter()
    hog_features(images, boxes)
    print(f"HOG: {len(boxes) / (time.perf_counter() - start):.0f} boxes/s")


def bench_phi1_svm(train) -> None:
    traj = np.concatenate([s["x_traj"] for s in train])
    joint = np.concatenate([s["pose"] * 5 + s["activity"] for s in train])
    fits = {}
    for standardize in (False, True):
        start = time.perf_counter()
        CalibratedLinearSVM(standardize=standardize, random_state=0).fit(traj, joint)
        fits[standardize] = time.perf_counter() - start
    print(
        f"phi1 SVM on {traj.shape[0]} x {traj.shape[1]} Fisher vectors: {fits[False]:.1f} s as "
        f"they are, {fits[True]:.1f} s standardised ({fits[True] / fits[False]:.0f}x slower)"
    )


def bench_inference(train) -> None:
    model = GroupActivityModel("full", n_words=30, n_activities=5, ssvm_max_iter=2).fit(train)
    frames_in = model.frame_inputs(train)
    problem = model.ssvm_.problem
    sizes_of = np.array([len(x["phi1"]) for x in frames_in])
    exact = [x for x, n in zip(frames_in, sizes_of, strict=True) if 5.0**n <= MAX_ENUMERATION]
    icm = [x for x, n in zip(frames_in, sizes_of, strict=True) if 5.0**n > MAX_ENUMERATION]
    for name, group in (("exact", exact), ("ICM", icm)):
        if not group:
            continue
        start = time.perf_counter()
        for x in group:
            problem.loss_augmented(x, np.zeros(len(x["phi1"]), int), model.w_)
        rate = len(group) / (time.perf_counter() - start)
        persons = np.mean([len(x["phi1"]) for x in group])
        print(f"loss-augmented inference, {name}: {rate:.0f} frames/s ({persons:.1f} persons)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sequences", type=int, default=6, help="videos of dataset A")
    args = parser.parse_args()
    sizes = dataclasses.replace(hw.profile("class").activity, sequences=args.sequences)
    print(f"load average {os.getloadavg()[0]:.2f}; dataset A, {sizes.sequences} videos")
    bench_simulate(sizes)
    seqs = c2.load_dataset("A", sizes, seed=0)
    frames = list(range(0, seqs[0].n_frames, 10))
    video = bench_render(seqs[0], frames)
    bench_hog(seqs[0], video, frames)
    train = c2.prepare("A", sizes, seed=0)["train"]
    bench_phi1_svm(train)
    bench_inference(train)


if __name__ == "__main__":
    main()
