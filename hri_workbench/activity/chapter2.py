"""The experiments of notebook 02 (thesis §2.7): Table 2.1 on synthetic collective-activity video.

For each data set — *A* (several groups with different activities at once), *A′* (the same
videos, every person labelled with the dominant activity, annotated every third frame) and *B*
(one activity per frame) — the pipeline is the thesis's:

1. videos (:func:`~.video.make_dataset`, kinematics cached; only the annotated frames are
   rendered, since only they need pixels);
2. features (§2.6): HOG of each box crop, trajectory sets of each box and pair over
   [t − Δt, t + Δt], Fisher-vector encoded by a :class:`~.features.SceneEncoder` fitted on the
   training sequences only;
3. :class:`~.model.GroupActivityModel` in the variants of Table 2.1, trained on the training
   sequences and scored on the test sequences by the per-class average accuracy (§2.7.2).

*Temporal smoothing* is the full model's predictions passed through the causal 12-frame filter
(:func:`~.model.causal_mode_filter`), as §2.7.1 defines it, so it reuses the full model's fit.
On A′ and B the inference uses the prior that everyone in a frame does the same activity
(§2.7.1 says so for B; A′ has one activity per frame by construction). Sizes are
``hw.profile().activity`` (:class:`Chapter2Sizes`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..profiles import register_sizes

__all__ = [
    "THESIS_TABLE_2_1",
    "VARIANTS_BY_DATASET",
    "Chapter2Sizes",
    "load_dataset",
    "prepare",
    "run_dataset",
]

THESIS_TABLE_2_1 = pd.DataFrame(
    {
        "A": [56.3, 66.6, 73.3, 74.5, 74.8, np.nan],
        "A'": [59.6, 73.8, np.nan, 79.8, 78.9, 81.5],
        "B": [74.6, 75.4, np.nan, 78.8, 78.4, 80.2],
    },
    index=pd.Index(
        [
            "single",
            "static_pairwise",
            "no_regularisation",
            "full",
            "threshold_4m",
            "temporal_smoothing",
        ],
        name="variant",
    ),
)
# Table 2.1's cells: no regularisation only matters with several activities per frame (A);
# smoothing needs one label per frame (A', B)
VARIANTS_BY_DATASET = {
    "A": ("single", "static_pairwise", "no_regularisation", "full", "threshold_4m"),
    "A'": ("single", "static_pairwise", "full", "threshold_4m", "temporal_smoothing"),
    "B": ("single", "static_pairwise", "full", "threshold_4m", "temporal_smoothing"),
}
WORDS = {"A": 30, "A'": 12, "B": 12}  # K of §2.7


@dataclass(frozen=True)
class Chapter2Sizes:
    """Sizes of notebook 02 (``hw.profile().activity``).

    Attributes
    ----------
    sequences, frames : int
        Videos per data set (A′ shares A's) and frames per video (10 frames/s).
    image_size : (int, int)
        Rendered frames (W, H).
    test_fraction : float
        Share of the videos held out for testing (split by video, as the thesis splits [22]).
    fisher_components : int
        κ of the Fisher vectors (§2.7: 128).
    ssvm_max_iter : int
        Passes of the structured SVM's solver.
    runs : int
        Seeds (videos, split and fits) per cell of Table 2.1.
    """

    sequences: int
    frames: int
    image_size: tuple[int, int]
    test_fraction: float
    fisher_components: int
    ssvm_max_iter: int
    runs: int

    def __post_init__(self) -> None:
        if not 0.0 < self.test_fraction < 1.0:
            raise ValueError(f"test_fraction must be in (0, 1), got {self.test_fraction}")
        if self.sequences < 3:
            raise ValueError(f"sequences must be >= 3 (train and test), got {self.sequences}")


register_sizes(
    "activity",
    {
        "ci": Chapter2Sizes(
            sequences=4,
            frames=40,
            image_size=(160, 120),
            test_fraction=0.25,
            fisher_components=4,
            ssvm_max_iter=5,
            runs=1,
        ),
        "class": Chapter2Sizes(
            sequences=24,
            frames=90,
            image_size=(320, 240),
            test_fraction=0.3,
            fisher_components=16,
            ssvm_max_iter=20,
            runs=1,
        ),
        "full": Chapter2Sizes(
            sequences=44,
            frames=300,
            image_size=(320, 240),
            test_fraction=0.3,
            fisher_components=128,
            ssvm_max_iter=100,
            runs=5,
        ),
    },
)


def load_dataset(dataset: str, sizes: Chapter2Sizes, seed: int = 0, progress: bool = False):
    """The videos of ``dataset`` ("A", "A'" or "B"): kinematics from the cache (A′ derived from
    A's videos by :func:`~.video.dominant_sequence`), frames not rendered yet."""
    from .video import dominant_sequence, make_dataset

    base = "B" if dataset == "B" else "A"
    seqs = make_dataset(
        base,
        sizes.sequences,
        sizes.frames,
        seed=seed,
        render=False,
        size=tuple(sizes.image_size),
        progress=progress,
    )
    if dataset == "A'":
        seqs = [dominant_sequence(s) for s in seqs]
    return seqs


def _with_hog(seqs, scenes, progress: bool = False) -> dict:
    """Render the frames the scenes describe and add each scene's ``x_hog``; returns the
    rendered images by (sequence, frame) for the notebook's figures."""
    from .features import hog_features
    from .video import render

    wanted: dict[str, list[int]] = {}
    for s in scenes:
        wanted.setdefault(s["sequence"], []).append(int(s["frame"]))
    images = {}
    by_name = {seq.name: seq for seq in seqs}
    for name, frames in wanted.items():
        frames = sorted(set(frames))
        drawn = render(by_name[name], frames=frames).frames
        images.update({(name, t): img for t, img in zip(frames, drawn, strict=True)})
    for s in scenes:
        img = images[(s["sequence"], int(s["frame"]))]
        frames = np.broadcast_to(img, (len(s["boxes"]), *img.shape))  # one image, no copies
        s["x_hog"] = hog_features(frames, s["boxes"])
    return images


def prepare(dataset: str, sizes: Chapter2Sizes, seed: int = 0, progress: bool = False) -> dict:
    """Videos, the train/test split by video and the encoded scenes of one data set.

    Returns
    -------
    dict
        ``sequences``, ``train`` and ``test`` (scene lists), ``images`` (rendered annotated
        frames by (sequence, frame)), ``seconds`` (``simulate``, ``render+hog``,
        ``trajectories``, ``encode``).
    """
    from .features import SceneEncoder, extract

    t0 = time.perf_counter()
    seqs = load_dataset(dataset, sizes, seed, progress)
    t1 = time.perf_counter()
    rng = np.random.default_rng(seed)
    order = rng.permutation(len(seqs))
    n_test = max(1, round(sizes.test_fraction * len(seqs)))
    test_names = {seqs[i].name for i in order[:n_test]}
    scenes = extract(seqs, hog=False)
    t2 = time.perf_counter()
    images = _with_hog(seqs, scenes, progress)
    t3 = time.perf_counter()
    train = [s for s in scenes if s["sequence"] not in test_names]
    test = [s for s in scenes if s["sequence"] in test_names]
    encoder = SceneEncoder(sizes.fisher_components, random_state=seed).fit(train)
    train, test = encoder.transform(train), encoder.transform(test)
    t4 = time.perf_counter()
    return {
        "dataset": dataset,
        "sequences": seqs,
        "train": train,
        "test": test,
        "images": images,
        "seconds": {
            "simulate": t1 - t0,
            "trajectories": t2 - t1,
            "render+hog": t3 - t2,
            "encode": t4 - t3,
        },
    }


def run_dataset(
    data: dict, sizes: Chapter2Sizes, seed: int = 0, variants=None, progress: bool = True
) -> tuple[pd.DataFrame, dict]:
    """Table 2.1's column for one prepared data set (:func:`prepare`).

    Returns
    -------
    (pandas.DataFrame, dict)
        One row per variant: ``dataset``, ``variant``, ``run``, ``accuracy`` (per-class average,
        %), ``seconds`` (training); and the test predictions by variant (lists of label arrays,
        aligned with ``data["test"]``).
    """
    from sklearn.metrics import balanced_accuracy_score
    from tqdm.auto import tqdm

    from .model import GroupActivityModel, causal_mode_filter

    dataset = data["dataset"]
    variants = tuple(variants or VARIANTS_BY_DATASET[dataset])
    truth = np.concatenate([s["activity"] for s in data["test"]])
    n_act = 1 + max(int(np.max(s["activity"])) for s in data["train"] + data["test"])
    rows, predictions = [], {}
    for variant in tqdm(variants, desc=f"Table 2.1, {dataset}", disable=not progress):
        start = time.perf_counter()
        if variant == "temporal_smoothing":
            base = predictions.get("full")
            if base is None:
                raise ValueError("temporal_smoothing needs the full model first")
            pred = causal_mode_filter(
                [s["sequence"] for s in data["test"]], [s["frame"] for s in data["test"]], base
            )
        else:
            model = GroupActivityModel(
                variant=variant,
                n_words=WORDS[dataset],
                n_activities=n_act,
                single_activity=dataset != "A",
                ssvm_max_iter=sizes.ssvm_max_iter,
                random_state=seed,
            ).fit(data["train"])
            pred = model.predict(data["test"])
        seconds = time.perf_counter() - start
        predictions[variant] = pred
        acc = 100 * balanced_accuracy_score(truth, np.concatenate(pred))
        rows.append(
            {
                "dataset": dataset,
                "variant": variant,
                "run": seed,
                "accuracy": acc,
                "seconds": seconds,
            }
        )
    return pd.DataFrame(rows), predictions
