"""The data of chapter 5's experiments: the synthetic analogue, or the registered real set.

Notebook 05 chooses each experiment's data set in its data cell (``hw.data.choose``, see
:mod:`hri_workbench.data.choice`); one function per experiment turns the choice into the object
its experiment takes:

========================  ===========  ========================================================
experiment                real set     function → object
========================  ===========  ========================================================
Fig. 5.8 (§5.4.4)         ``lfw_net``  :func:`landmark_faces` → :class:`LandmarkFaces`
Table 5.4 (§5.4.3)        ``mcgill``   :func:`yaw_heads` → :class:`YawHeads`
Tables 5.1–5.2 (§5.4.1)   ``fld``      :func:`fashion_bodies` → {subset: FashionLandmarkData}
Table 5.3 (§5.4.2)        ``cacd``     :func:`aged_heads` → (AgeData, ages)
========================  ===========  ========================================================

On the synthetic analogue each function renders exactly what notebook 05 rendered before the data
sets could be chosen (same sizes and seeds), so a synthetic run gives the same numbers. On a real
set every image of the set is used (the profile's image counts are for the rendered sets) and the
images are read at ``R.image_size``. What the experiments do differently on a real set (§5.4):

* **Fig. 5.8**: LFW + NET's annotations are clean, so they are corrupted with the synthetic
  outliers exactly as the rendered faces' are; the split is [166]'s partition (§5.4.4: "the same
  data partition as in [166]"): the test list is the test set, the training list's people are
  split into training and validation (a quarter of them validate, as 20 of the synthetic split's
  60 + 20 %).
* **Table 5.4**: McGill's labels come from a two-step labelling and are already noisy: no
  simulated corruption; the errors are against the given labels; the k-fold cross-validation is
  by video (the loader's ``identity``), ``S.folds`` folds (the thesis: 7).
* **Tables 5.1–5.2**: FLD's labels are crowd-made: no simulated crowd noise; FLD's official
  split (``part``). Landmark visibility: the thesis does not say how occluded (1) or truncated
  (2) landmarks are treated, nor does the authors' code (Stephlat/DeepGUM reads one line of
  targets per image, no visibility). Here every landmark is trained on as given (§A.2, Fig. A.3:
  DeepGUM called occluded training landmarks outliers, so they were in the training labels), and
  the test score counts the landmarks of visibility 0 or 1 (:data:`~.experiments.
  FLD_SCORED_VISIBILITY`): a truncated landmark lies outside the image and its file position
  (0, 0) is no location to be measured against.
* **Table 5.3**: CACD's training ages are web-noisy: no simulated corruption; the split is the
  loader's ``part`` when a split file was given, else by celebrity as on the synthetic heads
  (:data:`~.experiments.TABLE_5_3_SPLIT`); test errors against the given ages.

The experiments recognise a real set by its type (:func:`real_dataset`) and then take its labels
as given (their ``labels`` option, default ``None``: "given" on a real set, "simulated" on the
synthetic one); their rows get a ``dataset`` column naming the set.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..data.faces.dataset import HeadPoseData

__all__ = [
    "REAL_DATASETS",
    "LandmarkFaces",
    "YawHeads",
    "aged_heads",
    "fashion_bodies",
    "landmark_faces",
    "real_dataset",
    "yaw_heads",
]

#: Each experiment's real data set (its manifest name, ``data_manifests/<name>.toml``).
REAL_DATASETS = {
    "figure_5_8": "lfw_net",
    "table_5_4": "mcgill",
    "tables_5_1_5_2": "fld",
    "table_5_3": "cacd",
}


@dataclass
class LandmarkFaces(HeadPoseData):
    """LFW + NET face crops (:func:`hri_workbench.data.lfw_net.load`) with [166]'s partition.

    Attributes
    ----------
    part : str array (N,)
        ``"train"`` (the training list) or ``"test"`` (the test list).
    """

    part: np.ndarray
    dataset: ClassVar[str] = "lfw_net"


@dataclass
class YawHeads(HeadPoseData):
    """McGill frames (:func:`hri_workbench.data.mcgill.load`): ``pose[:, 1]`` the given yaw."""

    dataset: ClassVar[str] = "mcgill"


def real_dataset(data) -> str | None:
    """The real data set ``data`` was loaded from (its manifest name), None for a synthetic one.

    ``data``: an experiment's input, as the functions of this module return it (for Tables
    5.1–5.2 the dict of subsets).
    """
    from ..data.cacd import AgeData
    from ..data.fld import FashionLandmarkData

    if isinstance(data, Mapping):
        kinds = {real_dataset(v) for v in data.values()}
        return kinds.pop() if len(kinds) == 1 else None
    if isinstance(data, FashionLandmarkData):
        return "fld"
    if isinstance(data, AgeData):
        return "cacd"
    return getattr(type(data), "dataset", None)


def _check(choice, name: str) -> None:
    if choice.real and choice.name != name:
        raise ValueError(f"this experiment's real data set is {name!r}, not {choice.name!r}")


def landmark_faces(choice, R, S, *, progress: bool = True):
    """Fig. 5.8's faces: near-frontal rendered face crops, or LFW + NET (:class:`LandmarkFaces`).

    Parameters
    ----------
    choice : DataChoice
        ``hw.data.choose("lfw_net", ...)``.
    R : RegressionSizes
        ``hw.profile().regression`` (the image size).
    S : Chapter5Sizes
        ``hw.profile().robust`` (the synthetic set's sizes).
    progress : bool
    """
    from ..data import faces

    _check(choice, "lfw_net")
    if not choice.real:
        # near-frontal faces rendered at twice the input size, then cut to the face box: face
        # crops, as LFW and NET are
        heads = faces.render_heads(
            S.landmark_images,
            n_identities=S.landmark_identities,
            pose="frontal",
            image_size=2 * R.image_size,
            seed=5,
            progress=progress,
        )
        return faces.crop_faces(heads, size=R.image_size)
    train = choice.load(part="train", image_size=R.image_size, progress=progress)
    test = choice.load(part="test", image_size=R.image_size, progress=progress)
    # [166]'s two lists may hold one LFW person each: the test list's people are numbered apart
    identity = np.concatenate([train.identity, test.identity + train.identity.max() + 1])
    fields = {
        k: np.concatenate([getattr(train, k), getattr(test, k)])
        for k in ("images", "pose", "landmarks", "visible", "bbox")
    }
    part = np.array(["train"] * len(train) + ["test"] * len(test), dtype="<U5")
    return LandmarkFaces(**fields, identity=identity.astype(np.int32), part=part)


def yaw_heads(choice, R, S, *, progress: bool = True):
    """Table 5.4's heads: rendered with yaw in [−90°, 90°], or McGill's (:class:`YawHeads`)."""
    from ..data import faces

    _check(choice, "mcgill")
    if not choice.real:
        return faces.render_heads(
            S.yaw_images,
            n_identities=S.yaw_identities,
            pose="yaw",
            image_size=R.image_size,
            seed=6,
            progress=progress,
        )
    heads = choice.load(image_size=R.image_size, progress=progress)
    return YawHeads(**heads.to_arrays())


def fashion_bodies(choice, R, S, *, progress: bool = True):
    """Tables 5.1–5.2's data: rendered bodies, or FLD's three subsets (a dict by subset).

    The synthetic bodies are cut to each subset by the experiment
    (:func:`hri_workbench.data.bodies.fashion.fashion_subset`); FLD's images already show their
    subset's clothes and are read at ``R.image_size``.
    """
    from ..data import bodies
    from .experiments import FASHION_SUBSETS

    _check(choice, "fld")
    if not choice.real:
        return bodies.render_bodies(
            S.fashion_images,
            n_identities=S.fashion_identities,
            image_size=2 * R.image_size,
            seed=7,
            progress=progress,
        )
    return {
        s: choice.load(subset=s, image_size=R.image_size, progress=progress)
        for s in FASHION_SUBSETS
    }


def aged_heads(choice, R, S, *, split_file=None, progress: bool = True):
    """Table 5.3's data: rendered heads that age, or CACD; (images, ages in years).

    ``split_file``: CACD's celebrity split (one ``<name> train|val|test`` line each, §5.4.2's
    1800 / 80 / 120; :func:`hri_workbench.data.cacd.load`); without it the experiment splits by
    celebrity.
    """
    from ..data import faces

    _check(choice, "cacd")
    if not choice.real:
        return faces.render_aged_heads(
            S.age_images,
            n_people=S.age_people,
            years=S.age_years,
            image_size=R.image_size,
            seed=8,
            progress=progress,
        )
    data = choice.load(image_size=R.image_size, split_file=split_file, progress=progress)
    return data, data.age.astype(np.float64)
