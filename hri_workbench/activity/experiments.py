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
``hw.profile().activity`` (:class:`Chapter2Sizes`); the thesis's numbers and the claims checked
against a run are in :mod:`.thesis`, the figures in :mod:`.plots`.

**The real data sets** (Collective Activity [25] for A and A′, Choi 2011's set for B; registered
with ``hri-workbench data add``) cannot feed this pipeline yet: their archives give frames and
annotated boxes, but the features of §2.6 need what only the synthetic scenes carry
(:data:`MISSING_FOR_REAL_VIDEO`). Notebook 02's data cell calls :func:`check_datasets`, which
says so rather than fall back silently on the synthetic videos.
"""

from __future__ import annotations

import tempfile
import time
import warnings
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd
from sklearn.metrics import balanced_accuracy_score
from tqdm.auto import tqdm

from ..parallel import run_jobs
from ..validation import check_int
from .features import SceneEncoder, extract, hog_features
from .model import GroupActivityModel, causal_mode_filter
from .sizes import Chapter2Sizes
from .thesis import THESIS_TABLE_2_1
from .video import dominant_sequence, make_dataset, render

__all__ = [
    "MISSING_FOR_REAL_VIDEO",
    "REAL_DATASETS",
    "THESIS_TABLE_2_1",
    "VARIANTS_BY_DATASET",
    "Chapter2Run",
    "Chapter2Sizes",
    "RealDataNotSupported",
    "busiest_test_frames",
    "check_datasets",
    "hog_pose_accuracy",
    "load_dataset",
    "per_class_accuracy",
    "prepare",
    "run_dataset",
    "run_table_2_1",
    "split_videos",
    "summary",
    "table_2_1",
    "table_2_1_cell",
]

# Table 2.1's cells: no regularisation only matters with several activities per frame (A);
# smoothing needs one label per frame (A', B)
VARIANTS_BY_DATASET = {
    "A": ("single", "static_pairwise", "no_regularisation", "full", "threshold_4m"),
    "A'": ("single", "static_pairwise", "full", "threshold_4m", "temporal_smoothing"),
    "B": ("single", "static_pairwise", "full", "threshold_4m", "temporal_smoothing"),
}
WORDS = {"A": 30, "A'": 12, "B": 12}  # K of §2.7

#: The real data set of each of Table 2.1's data sets (manifest names); A′ is A relabelled.
REAL_DATASETS = {"A": "collective_activity", "B": "collective_activity_b"}

#: What the features of §2.6 need of a video that the real archives (frames and annotated boxes)
#: do not give and the workbench does not build from real frames.
MISSING_FOR_REAL_VIDEO = (
    "the densely sampled points tracked through the frames from which x_traj and y_ij are built "
    "(the improved trajectories of [179], Δt = 7, §2.6): no optical-flow point tracker is built; "
    "the synthetic videos carry their tracked points as `tracks`",
    "each person's position on the ground, from which the pairwise descriptor's d_ij (§2.4) and "
    "the 4 m threshold are computed: the synthetic scenes cast the box's foot point through "
    "their `camera`; the real videos come without a calibration, and no ground-plane "
    "estimation is built",
)


class RealDataNotSupported(NotImplementedError):
    """A real data set was chosen for an experiment that cannot run on it yet (says why)."""


def check_datasets(choices: Mapping) -> None:
    """Refuse real data sets for Table 2.1, naming what is missing (no silent fallback).

    Parameters
    ----------
    choices : mapping
        Table 2.1's data set ("A", "B") → :class:`hri_workbench.data.choice.DataChoice`.

    Raises
    ------
    RealDataNotSupported
        When a choice is a real (registered) set: the message says which, that its annotations
        read (sequences and boxes counted), and what the pipeline needs that is not built.
    """
    real = {k: c for k, c in choices.items() if c.real}
    if not real:
        return
    read = []
    for key, choice in real.items():
        sequences = choice.load()  # the annotations read: the registration is not the problem
        boxes = sum(len(table) for table in sequences.values())
        read.append(f"{choice.name} (set {key}: {len(sequences)} sequences, {boxes} boxes)")
    missing = "; ".join(f"({i}) {m}" for i, m in enumerate(MISSING_FOR_REAL_VIDEO, start=1))
    raise RealDataNotSupported(
        f"Table 2.1 cannot run on the real data yet: {', '.join(read)} read, but the features "
        f"of §2.6 need what the archives do not give and the workbench does not build: "
        f"{missing}. Set DATASETS back to None (or unset {_variables(real)}) to run on the "
        "synthetic videos; the annotations alone load with "
        "hw.data.choose(...).load() (hw.activity.loaders)."
    )


def _variables(real: Mapping) -> str:
    from ..data.choice import env_variable

    return ", ".join("$" + env_variable(c.name) for c in real.values())


def load_dataset(dataset: str, sizes: Chapter2Sizes, seed: int = 0, progress: bool = False):
    """The videos of ``dataset`` ("A", "A'" or "B"), frames not rendered yet.

    The kinematics come from the cache; A′ is derived from A's videos by
    :func:`~.video.dominant_sequence`.
    """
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


def _with_hog(seqs, scenes) -> dict:
    """Render the frames the scenes describe and add each scene's ``x_hog``.

    Returns the rendered images by (sequence, frame), for the notebook's figures.
    """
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


def split_videos(seqs, n_test: int, seed: int = 0) -> list[str]:
    """Names of ``n_test`` test videos, drawn so that both sides see every activity they can.

    The thesis splits by video ([22]'s split). With few videos of one or two activities each (B),
    a plain random draw can leave an activity out of the test set (its per-class accuracy is
    then undefined) or out of the training set (never learnt). Videos are visited in a random
    order; a video goes to the test set when it brings an activity the test set lacks and the
    remaining videos still hold all of its activities; the test set is then filled up at random
    with videos whose removal leaves the training set every activity.
    """
    rng = np.random.default_rng(seed)
    acts = [set(np.unique(s.activity[s.activity >= 0]).tolist()) for s in seqs]
    check_int(n_test, "n_test", low=1, high=len(seqs) - 1)
    order = list(rng.permutation(len(seqs)))
    test: list[int] = []

    def train_keeps_all(extra: int) -> bool:
        rest = [acts[k] for k in range(len(seqs)) if k not in test and k != extra]
        return set().union(*acts) == set().union(*rest) if rest else False

    covered: set = set()
    for k in order:
        if len(test) < n_test and acts[k] - covered and train_keeps_all(k):
            test.append(k)
            covered |= acts[k]
    for keep_train in (True, False):  # fill up; give up the training coverage only if forced
        for k in order:
            if len(test) < n_test and k not in test and (train_keeps_all(k) or not keep_train):
                test.append(k)
    return [seqs[k].name for k in sorted(test)]


def prepare(dataset: str, sizes: Chapter2Sizes, seed: int = 0, progress: bool = False) -> dict:
    """Videos, the train/test split by video and the encoded scenes of one data set.

    Returns
    -------
    dict
        ``sequences``, ``train`` and ``test`` (scene lists), ``images`` (rendered annotated
        frames by (sequence, frame)), ``seconds`` (``simulate``, ``render+hog``,
        ``trajectories``, ``encode``).
    """
    t0 = time.perf_counter()
    seqs = load_dataset(dataset, sizes, seed, progress)
    t1 = time.perf_counter()
    n_test = max(1, round(sizes.test_fraction * len(seqs)))
    test_names = set(split_videos(seqs, n_test, seed))
    scenes = extract(seqs, hog=False)
    t2 = time.perf_counter()
    images = _with_hog(seqs, scenes)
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
) -> tuple[pd.DataFrame, dict, dict]:
    """Table 2.1's column for one prepared data set (:func:`prepare`).

    Returns
    -------
    (pandas.DataFrame, dict, dict)
        One row per variant: ``dataset``, ``variant``, ``run``, ``accuracy`` (per-class average
        over the activities of the test set, %), ``seconds`` (training and prediction; the first
        variant's includes the first- and second-stage fits that later variants take from the
        cache), ``ssvm_seconds`` (eq. 2.8's training); the test predictions by variant (lists of
        label arrays, aligned with ``data["test"]``); the fitted models by variant.
    """
    dataset = data["dataset"]
    variants = tuple(variants or VARIANTS_BY_DATASET[dataset])
    truth = np.concatenate([s["activity"] for s in data["test"]])
    n_act = 1 + max(int(np.max(s["activity"])) for s in data["train"] + data["test"])
    rows, predictions, models = [], {}, {}
    # the variants share their first- and second-stage fits (GroupActivityModel's memory)
    with tempfile.TemporaryDirectory(prefix="hri-activity-") as cache:
        for variant in tqdm(variants, desc=f"Table 2.1, {dataset}", disable=not progress):
            start = time.perf_counter()
            ssvm_seconds = 0.0
            if variant == "temporal_smoothing":
                predictions[variant] = _smoothed(data["test"], predictions.get("full"))
            else:
                model = GroupActivityModel(
                    variant=variant,
                    n_words=WORDS[dataset],
                    n_activities=n_act,
                    single_activity=dataset != "A",
                    ssvm_max_iter=sizes.ssvm_max_iter,
                    memory=cache,
                    random_state=seed,
                ).fit(data["train"])
                predictions[variant] = model.predict(data["test"])
                models[variant] = model
                ssvm_seconds = model.seconds_["ssvm"]
            rows.append(
                {
                    "dataset": dataset,
                    "variant": variant,
                    "run": seed,
                    "accuracy": per_class_accuracy(truth, np.concatenate(predictions[variant])),
                    "seconds": time.perf_counter() - start,
                    "ssvm_seconds": ssvm_seconds,
                }
            )
    return pd.DataFrame(rows), predictions, models


def _smoothed(test, full):
    """*Temporal smoothing*: the full model's test predictions through the causal filter."""
    if full is None:
        raise ValueError("temporal_smoothing needs the full model first")
    return causal_mode_filter([s["sequence"] for s in test], [s["frame"] for s in test], full)


def per_class_accuracy(truth, predicted) -> float:
    """Average per-class accuracy (§2.7.2), in %.

    The recall of each activity of ``truth``, averaged (scikit-learn's balanced accuracy;
    predicted labels absent from ``truth`` count as errors only).
    """
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="y_pred contains classes not in y_true")
        warnings.filterwarnings("ignore", message="A single label was found")
        return 100 * float(balanced_accuracy_score(truth, predicted))


@dataclass
class Chapter2Run:
    """What :func:`run_table_2_1` measured.

    Attributes
    ----------
    rows : pandas.DataFrame
        One row per (dataset, variant, run) (:func:`run_dataset`'s columns).
    data, predictions, models : dict
        By dataset, from the first run: :func:`prepare`'s output, the test predictions by variant
        and the fitted models by variant (for the figures).
    seconds : pandas.DataFrame
        Per (dataset, run): ``simulate``, ``trajectories``, ``render+hog``, ``encode``
        (:func:`prepare`), ``ssvm`` (eq. 2.8's training, summed over the variants) and
        ``models`` (all the variants' training and prediction, SSVM included).
    """

    rows: pd.DataFrame
    data: dict
    predictions: dict
    models: dict
    seconds: pd.DataFrame


def table_2_1_cell(dataset: str, run: int, sizes: Chapter2Sizes) -> dict:
    """One data set's column of Table 2.1 in one run: :func:`prepare` then :func:`run_dataset`.

    Returns
    -------
    dict
        ``prepared``, ``table``, ``predictions``, ``models`` (as :func:`run_dataset` gives them)
        and ``seconds`` (:func:`prepare`'s, ``ssvm`` and ``models``).
    """
    prepared = prepare(dataset, sizes, seed=run)
    table, predictions, models = run_dataset(prepared, sizes, seed=run, progress=False)
    seconds = {
        "dataset": dataset,
        "run": run,
        **prepared["seconds"],
        "ssvm": float(table["ssvm_seconds"].sum()),
        "models": float(table["seconds"].sum()),
    }
    return {
        "prepared": prepared,
        "table": table,
        "predictions": predictions,
        "models": models,
        "seconds": seconds,
    }


def run_table_2_1(
    sizes: Chapter2Sizes, datasets=("A", "A'", "B"), progress: bool = True
) -> Chapter2Run:
    """Table 2.1: every variant on every data set, ``sizes.runs`` times (seeds 0, 1, ...).

    Each run draws new videos (seed), a new split and new fits. The first run's data,
    predictions and models are kept for the notebook's figures. The (run, data set) cells are
    independent and run side by side (:func:`hri_workbench.parallel.run_jobs`).
    """
    jobs = [
        {"dataset": dataset, "run": run, "sizes": sizes}
        for run in range(sizes.runs)
        for dataset in datasets
    ]
    cells = run_jobs(table_2_1_cell, jobs, desc="Table 2.1", progress=progress)
    data, predictions, models = {}, {}, {}
    for job, cell in zip(jobs, cells, strict=True):
        if job["run"] == 0:
            dataset = job["dataset"]
            data[dataset], predictions[dataset] = cell["prepared"], cell["predictions"]
            models[dataset] = cell["models"]
    return Chapter2Run(
        rows=pd.concat([cell["table"] for cell in cells], ignore_index=True),
        data=data,
        predictions=predictions,
        models=models,
        seconds=pd.DataFrame([cell["seconds"] for cell in cells]),
    )


def table_2_1(rows: pd.DataFrame) -> pd.DataFrame:
    """Table 2.1 laid out as the thesis's, ours beside it.

    One row per variant; per data set the mean and std over runs of the per-class accuracy (%)
    and the thesis's number.
    """
    stats = rows.groupby(["variant", "dataset"])["accuracy"].agg(["mean", "std", "count"])
    out = pd.DataFrame(index=THESIS_TABLE_2_1.index)
    for dataset in THESIS_TABLE_2_1.columns:
        if dataset not in set(rows["dataset"]):
            continue
        part = stats.xs(dataset, level="dataset")
        out[f"{dataset} mean"] = part["mean"].reindex(out.index)
        out[f"{dataset} std"] = part["std"].reindex(out.index)
        out[f"{dataset} runs"] = part["count"].reindex(out.index)
        out[f"{dataset} thesis"] = THESIS_TABLE_2_1[dataset]
    return out


def hog_pose_accuracy(run: Chapter2Run) -> dict[str, float]:
    """Accuracy (%) of the *static pairwise* variant's HOG pose SVM on the test persons.

    One entry per data set where that variant was trained (the 8 poses of §2.7): what the
    static pairwise terms rest on.
    """
    accuracy = {}
    for dataset, models in run.models.items():
        if "static_pairwise" not in models:
            continue
        test = run.data[dataset]["test"]
        pose_svm = models["static_pairwise"].pose_svm_
        estimated = np.concatenate([pose_svm.predict(s["x_hog"]) for s in test])
        truth = np.concatenate([s["pose"] for s in test])
        accuracy[dataset] = float(100 * np.mean(estimated == truth))
    return accuracy


def busiest_test_frames(run: Chapter2Run, dataset: str = "A", n: int = 3) -> list[int]:
    """Indices in ``run.data[dataset]["test"]`` of the ``n`` most crowded test frames.

    At most one per video (its most crowded frame, the latest of a tie), most crowded first.
    """
    test = run.data[dataset]["test"]
    size = {k: len(scene["boxes"]) for k, scene in enumerate(test)}
    busiest = {}
    for k in sorted(size, key=size.get):  # the largest frame of a video is written last
        busiest[test[k]["sequence"]] = k
    return sorted(busiest.values(), key=size.get, reverse=True)[:n]


def summary(run: Chapter2Run, profile_name: str) -> dict:
    """The metrics notebook 02 saves: Table 2.1, the HOG pose accuracy and the time per stage."""
    return {
        "profile": profile_name,
        "table_2_1": table_2_1(run.rows).to_dict(),
        "pose_accuracy_from_hog": hog_pose_accuracy(run),
        "seconds": run.seconds.groupby("dataset").sum(numeric_only=True).to_dict(),
    }
