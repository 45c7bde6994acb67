"""What limits the absolute accuracy of chapter 5's networks: accuracy against cost (issue 19).

The method comparisons of §5.4 are only informative on a network that has learned the task. This
module trains the **L2 baseline on clean labels** (no outliers: the accuracy ceiling of every
method) on the facial landmarks of Fig. 5.8 and varies one thing at a time around a base setting:

* ``n_train``: the share of the training people kept (the number of images);
* ``max_epochs``: the epoch budget (early stopping with the profile's patience stays on);
* ``finetune_from``: the frozen depth (§6.5.3's FT; the chapter's baseline fine-tunes from CB⁵);
* ``lr``: the learning rate (§5.4 prints 10⁻⁴);
* ``pretrained``: the pretext-pretrained trunk or a random one (the pretext pretraining);
* ``image_size``: the input side (faces rendered at twice the side and cropped, as in notebook 05;
  the trunk's convolutions are reused, FC¹ is trained from its seeded initialisation where the
  flattened size changes);
* ``width``: the channel multiplier (a trunk pretrained anew on the pretext task, cached).

Each :class:`CostPoint` records the failure rate (error > 5 % of the face width, as Fig. 5.8), the
mean landmark error (pixels and share of the face width), the epochs run, and the cost: the wall
time and the CPU time of the process that trained it (frozen prefix, training and prediction;
rendering and pretraining, which are cached, are not counted). :func:`accuracy_vs_cost` runs a
grid, :func:`grid` gives the profile's, and ``python -m hri_workbench.robust.accuracy`` writes
``reports/05_deepgum/accuracy_vs_cost.json``.

The thesis fixes none of these except §5.4's VGG-16 at 224 pixels with ImageNet weights, CB¹–CB⁴
frozen, mini-batches of 128, lr 10⁻⁴ and patience 5; here every size comes from the profile.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import time
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..data.faces import crop_faces, identity_split, landmark_mirror_targets, render_heads
from ..parallel import run_jobs
from ..regression.metrics import landmark_failure_rate
from ..regression.pretraining import pretrained_backbone
from .fits import Net, fit_robust, landmark_mirror_weights

__all__ = ["COLUMNS", "CostPoint", "accuracy_vs_cost", "grid", "main", "run_point"]

#: The columns of :func:`accuracy_vs_cost`'s table, after the point's settings.
COLUMNS = (
    "failure_rate",
    "error_px",
    "error_face_width",
    "epochs",
    "best_epoch",
    "n_train_images",
    "wall_seconds",
    "cpu_seconds",
)


@dataclass(frozen=True)
class CostPoint:
    """One setting of the accuracy-against-cost grid; ``None`` means the profile's value.

    Attributes
    ----------
    axis : str
        The factor this point varies ("base" for the base setting), for the plot.
    n_train : float
        Share of the training people kept, in (0, 1].
    max_epochs : int or None
    finetune_from : str or None
        First trained block (``BackboneConfig.finetune_from``); None: the chapter's CB5.
    lr : float or None
    pretrained : bool
        Start from the pretext-pretrained trunk (True) or a random one.
    image_size : int or None
        Input side (multiple of 32).
    width : float or None
        Channel multiplier (a trunk pretrained on the pretext at that width).
    """

    axis: str = "base"
    n_train: float = 1.0
    max_epochs: int | None = None
    finetune_from: str | None = None
    lr: float | None = None
    pretrained: bool = True
    image_size: int | None = None
    width: float | None = None

    def __post_init__(self):
        if not 0 < self.n_train <= 1:
            raise ValueError(f"CostPoint.n_train must be in (0, 1], got {self.n_train!r}")
        if self.image_size is not None and (self.image_size < 32 or self.image_size % 32):
            raise ValueError(
                "CostPoint.image_size must be a multiple of 32, at least 32, "
                f"got {self.image_size!r}"
            )


def grid(profile_name: str) -> list[CostPoint]:
    """The grid of a profile: one factor at a time around the base setting.

    ``ci``: the base and two cheap variations (to test the code); ``class``: the factors that
    need no new pretraining, at one level each (the notebook's small grid); ``full``: more levels,
    the input size and the network width included (each width pretrains a trunk, cached).
    """
    if profile_name == "ci":
        return [
            CostPoint(),
            CostPoint("n_train", n_train=0.5),
            CostPoint("pretrained", pretrained=False),
        ]
    small = [
        CostPoint(),
        CostPoint("n_train", n_train=0.5),
        CostPoint("max_epochs", max_epochs=10),
        CostPoint("finetune_from", finetune_from="CB4"),
        CostPoint("pretrained", pretrained=False),
    ]
    if profile_name == "class":
        return small
    return [
        *small,
        CostPoint("n_train", n_train=0.25),
        CostPoint("max_epochs", max_epochs=60),
        CostPoint("finetune_from", finetune_from="CB3"),
        CostPoint("finetune_from", finetune_from="CB2"),
        CostPoint("lr", lr=1e-4),
        CostPoint("lr", lr=3e-3),
        CostPoint("image_size", image_size=96),
        CostPoint("image_size", image_size=128),
        CostPoint("width", width=0.5),
    ]


#: The largest side :func:`~hri_workbench.data.faces.render_heads` renders.
_MAX_RENDER_SIDE = 224


def _faces(n_images: int, n_identities: int, image_size: int):
    """Notebook 05's landmark faces: near-frontal heads rendered at 2× the side, cropped.

    Above 112 pixels the heads are rendered at the renderer's largest side (224) instead, so the
    face crops of a 128-pixel point are up-sampled a little (the face is about 94 pixels wide in
    a 224-pixel head image).
    """
    side = min(2 * image_size, _MAX_RENDER_SIDE)
    faces = render_heads(
        n_images, n_identities=n_identities, pose="frontal", image_size=side, seed=5
    )
    return crop_faces(faces, size=image_size)


def run_point(point: CostPoint, regression, robust, seed: int = 0) -> dict:
    """Train the L2 baseline once on clean landmarks at ``point``; its row of the grid.

    Parameters
    ----------
    point : CostPoint
    regression : RegressionSizes
        ``hw.profile().regression``: backbone, image size, pretext (overridden by ``point``).
    robust : Chapter5Sizes
        ``hw.profile().robust``: the landmark set and the SGD settings (overridden by ``point``).
    seed : int
        The split, the subsample of people and the network's initialisation.

    Returns
    -------
    dict
        The point's settings (its fields, the profile's values filled in) and :data:`COLUMNS`.
    """
    reg = dataclasses.replace(
        regression,
        image_size=point.image_size or regression.image_size,
        width=point.width or regression.width,
    )
    rob = dataclasses.replace(
        robust,
        max_epochs=point.max_epochs or robust.max_epochs,
        lr=point.lr or robust.lr,
    )
    backbone, pre = pretrained_backbone(reg, progress=False)
    backbone = dataclasses.replace(backbone, finetune_from=point.finetune_from)
    faces = _faces(rob.landmark_images, rob.landmark_identities, reg.image_size)
    train, val, test = identity_split(faces, (0.6, 0.2, 0.2), seed=seed)
    if point.n_train < 1:
        people = np.unique(train.identity)
        rng = np.random.default_rng(seed)
        keep = rng.choice(people, max(1, round(point.n_train * len(people))), replace=False)
        train = train[np.flatnonzero(np.isin(train.identity, keep))]
    spec = Net(backbone, pre.state_dict if point.pretrained else None, 10, reg.image_size)
    wall, cpu = time.perf_counter(), time.process_time()
    pre_train = spec.prefix(train.images, mirror=True)
    pre_val = spec.prefix(val.images, mirror=False)
    pre_test = spec.prefix(test.images, mirror=False)
    fit, _ = fit_robust(
        "L2",
        spec,
        (pre_train, train.landmarks.reshape(len(train), -1)),
        (pre_val, val.landmarks.reshape(len(val), -1)),
        pre_test,
        rob,
        granularity="landmark",
        mirror_targets=landmark_mirror_targets(reg.image_size),
        mirror_weights=landmark_mirror_weights,
        seed=seed,
    )
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    pred = fit.predictions.reshape(len(test), -1, 2)
    err = np.linalg.norm(pred - test.landmarks, axis=2)
    history = fit.result.histories[0]
    settings = {
        **dataclasses.asdict(point),
        "max_epochs": rob.max_epochs,
        "finetune_from": point.finetune_from or "CB5",
        "lr": rob.lr,
        "image_size": reg.image_size,
        "width": reg.width,
    }
    return {
        **settings,
        "failure_rate": 100 * landmark_failure_rate(pred, test.landmarks, test.face_width),
        "error_px": float(err.mean()),
        "error_face_width": float((err / np.asarray(test.face_width)[:, None]).mean()),
        "epochs": len(history.epochs),
        "best_epoch": history.best_epoch,
        "n_train_images": len(train),
        "wall_seconds": round(wall, 2),
        "cpu_seconds": round(cpu, 2),
    }


def accuracy_vs_cost(
    points, regression, robust, *, seed: int = 0, progress: bool = True
) -> pd.DataFrame:
    """:func:`run_point` for every point, side by side in worker processes; one row each.

    The points that need a trunk pretrained anew (another ``width``) or faces rendered anew
    (another ``image_size``) build them first, in their own job (both are cached on disk).
    """
    points = list(points)
    jobs = [{"point": p, "regression": regression, "robust": robust, "seed": seed} for p in points]
    cost = [
        (p.max_epochs or robust.max_epochs) * p.n_train * (1 + 4 * (p.width is not None))
        for p in points
    ]
    rows = run_jobs(run_point, jobs, desc="accuracy vs cost", progress=progress, cost=cost)
    return pd.DataFrame(rows)


def main(argv=None) -> int:
    """``python -m hri_workbench.robust.accuracy [--profile P] [--grid G] [--skip AXIS ...]``.

    Runs the grid of ``G`` (default: the profile's) on the profile's sizes, less the ``--skip``
    axes, and saves it as notebook 05 does (``reports/05_deepgum/accuracy_vs_cost.json``, with
    ``.csv`` and ``.tex``), or as ``{"profile", "grid", "rows"}`` JSON to ``--out``.
    """
    from ..io import write_atomic
    from ..profiles import profile
    from ..reports import save_table, to_jsonable

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--profile", default=None, help="ci, class or full (default HRI_PROFILE)")
    parser.add_argument(
        "--grid", default=None, help="the grid of another profile (default: the profile's)"
    )
    parser.add_argument(
        "--skip", nargs="*", default=(), help="axes of the grid to leave out (e.g. width)"
    )
    parser.add_argument(
        "--out", default=None, help="default reports/05_deepgum/accuracy_vs_cost.json"
    )
    args = parser.parse_args(argv)
    prof = profile(args.profile)
    wall0 = time.perf_counter()
    points = [p for p in grid(args.grid or prof.name) if p.axis not in set(args.skip)]
    table = accuracy_vs_cost(points, prof.regression, prof.robust)
    if args.out is None:  # as notebook 05 saves it: reports/05_deepgum/accuracy_vs_cost.*
        os.environ["HRI_PROFILE"] = prof.name  # the profile the table records
        out = save_table("accuracy_vs_cost", table, notebook="05_deepgum")["json"]
    else:
        out = args.out
        payload = to_jsonable(
            {
                "profile": prof.name,
                "grid": args.grid or prof.name,
                "rows": table.to_dict(orient="records"),
            }
        )
        write_atomic(out, lambda tmp: tmp.write_text(json.dumps(payload, indent=1) + "\n"))
    print(table.to_string())
    print(
        f"wrote {out} ({time.perf_counter() - wall0:.0f} s wall; the trainings' CPU "
        f"{table['cpu_seconds'].sum():.0f} s)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
