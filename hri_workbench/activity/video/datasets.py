"""Synthetic data sets: many sequences, simulated (and rendered) once and cached on disk."""

from __future__ import annotations

import dataclasses

import numpy as np

from ...data.cache import cached_arrays
from ...validation import check_choice, check_int
from ..labels import ACTIVITIES
from .rendering import render as render_sequence
from .sequence import FPS, ActivitySequence
from .simulation import N_TRACK_POINTS, simulate

__all__ = ["GENERATOR_VERSION", "make_dataset"]

#: Version of the generator, part of the cache key: bump it when the output changes.
GENERATOR_VERSION = 1

# the array fields, stored as they are (the others are scalars or the camera dict)
_SEQ_FIELDS = tuple(
    f.name for f in dataclasses.fields(ActivitySequence)
    if f.name not in ("name", "dataset", "camera", "frames", "fps", "seed")
)  # fmt: skip


def _to_arrays(seqs: list[ActivitySequence]) -> dict[str, np.ndarray]:
    out = {"n": np.array(len(seqs))}
    for k, s in enumerate(seqs):
        pre = f"s{k:04d}_"
        out[pre + "name"] = np.array(s.name)
        out[pre + "dataset"] = np.array(s.dataset)
        out[pre + "fps"] = np.array(s.fps)
        out[pre + "seed"] = np.array(s.seed)
        for key in ("K", "R", "t", "size"):
            out[pre + "camera_" + key] = np.asarray(s.camera[key])
        if s.frames is not None:
            out[pre + "frames"] = s.frames
        for name in _SEQ_FIELDS:
            out[pre + name] = np.asarray(getattr(s, name))
    return out


def _from_arrays(arrays) -> list[ActivitySequence]:
    seqs = []
    for k in range(int(arrays["n"])):
        pre = f"s{k:04d}_"
        cam = {key: np.asarray(arrays[pre + "camera_" + key]) for key in ("K", "R", "t")}
        cam["size"] = tuple(int(v) for v in arrays[pre + "camera_size"])
        seqs.append(
            ActivitySequence(
                name=str(arrays[pre + "name"]),
                dataset=str(arrays[pre + "dataset"]),
                frames=arrays.get(pre + "frames"),
                camera=cam,
                fps=float(arrays[pre + "fps"]),
                seed=int(arrays[pre + "seed"]),
                **{name: arrays[pre + name] for name in _SEQ_FIELDS},
            )
        )
    return seqs


def make_dataset(
    dataset: str,
    n_sequences: int,
    n_frames: int,
    seed: int = 0,
    render: bool = True,
    size=(320, 240),
    n_people=None,
    fps: float = FPS,
    n_points: int = N_TRACK_POINTS,
    progress: bool = False,
    use_cache: bool = True,
) -> list[ActivitySequence]:
    """``n_sequences`` synthetic sequences of a data set, cached on disk.

    Sequence ``k`` is :func:`~.simulation.simulate` of ``dataset`` and ``n_frames`` with the
    seed drawn from ``SeedSequence([seed, k])``, named ``A000``, ``Ap000`` (A') or ``B000`` and
    so on, rendered when ``render``. The arrays are cached under ``<cache>/activity/``
    (:func:`hri_workbench.data.cache.cached_arrays`: keyed by every argument but ``progress``
    and by :data:`GENERATOR_VERSION`, written under a temporary name and renamed; frames are
    stored uncompressed, 230 kB a 320 × 240 frame).

    Parameters
    ----------
    dataset : {"A", "A'", "B"}
    n_sequences, n_frames : int
    seed : int
    render : bool
        Draw the frames (on one core about 10 ms a 320 × 240 frame and 0.3–0.6 s a sequence to
        set up; ``benchmarks/bench_activity.py`` measures it).
    size : (int, int)
    n_people : (int, int), optional
        See :func:`~.simulation.simulate`.
    fps : float
    n_points : int
    progress : bool
    use_cache : bool

    Returns
    -------
    list of ActivitySequence
    """
    check_int(n_sequences, "n_sequences", low=1)
    check_choice(dataset, "dataset", tuple(ACTIVITIES))
    params = dict(
        version=GENERATOR_VERSION,
        dataset=dataset,
        n_sequences=int(n_sequences),
        n_frames=int(n_frames),
        seed=int(seed),
        render=bool(render),
        size=[int(v) for v in size],
        n_people=None if n_people is None else [int(v) for v in n_people],
        fps=float(fps),
        n_points=int(n_points),
    )

    def build():
        seqs = []
        for k in range(int(n_sequences)):
            s = int(np.random.SeedSequence([int(seed), k]).generate_state(1)[0])
            letter = dataset.replace("'", "p")
            seq = simulate(dataset, n_frames, seed=s, n_people=n_people, size=size, fps=fps,
                           n_points=n_points, name=f"{letter}{k:03d}")  # fmt: skip
            if render:
                seq = render_sequence(seq, progress=progress)
            seqs.append(seq)
        return _to_arrays(seqs)

    arrays = cached_arrays("activity", params, build, use_cache=use_cache)
    return [s.validate() for s in _from_arrays(arrays)]
