"""The three regression problems of §6.2.2, synthetic: Biwi-like, FLD-like, Parse-like.

Each problem is a :class:`ProblemData`: the images of one pre-processing variant (§6.6), split
by identity into training, validation and test parts (no person in two parts, as Biwi's split
of [93] and FLD's of [166] are), the regression targets, the mirroring rule of the targets,
the map of the errors to the common space of §6.6, and the problem's own metric (§6.7):

=========  ====================================  ======  ==================================
problem    images                                 L       metric
=========  ====================================  ======  ==================================
``biwi``   rendered heads, ``biwi`` poses        3       MAE in degrees (pitch, yaw, roll)
``fld``    face crops of near-frontal heads      10      MAE in pixels; failure rate (> 5 %
           (chapter 5's crops), box + ε %                of the box width, Table 6.11)
``parse``  rendered bodies (``hw.data.bodies``)  28      MAE in pixels; strict PCP
=========  ====================================  ======  ==================================

The rendered sets are cached on disk (:mod:`hri_workbench.data.cache`); a problem built once in a
process is kept in memory (:func:`load_problem`), since every run of a grid asks for it again.
The split does not depend on the run's seed: as in the thesis, the runs of a configuration
differ by their training only, and all of them are tested on the same images.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..data.faces import (
    LANDMARK_NAMES,
    crop_faces,
    identity_split,
    landmark_mirror_targets,
    pose_mirror_targets,
    render_heads,
)
from ..profiles import profile
from ..regression.metrics import landmark_errors
from ..validation import check_choice
from .bodies_problem import PARSE_PARTS, PARSE_VARIANTS, parse_metric, parse_problem
from .preprocessing import BIWI_VARIANTS, FLD_VARIANTS, biwi_window, fld_margin, fld_to_common
from .sizes import AnalysisSizes

__all__ = [
    "BASELINE_PREPROCESSING",
    "METRIC_PARTS",
    "PREPROCESSING",
    "PROBLEMS",
    "ProblemData",
    "Split",
    "load_problem",
    "problem_metric",
]

PROBLEMS: tuple[str, ...] = ("biwi", "fld", "parse")

#: The pre-processing variants of each problem (Table 6.10) and their baselines (§6.6).
PREPROCESSING: dict[str, tuple[str, ...]] = {
    "biwi": tuple(BIWI_VARIANTS),
    "fld": tuple(FLD_VARIANTS),
    "parse": tuple(PARSE_VARIANTS),
}
BASELINE_PREPROCESSING: dict[str, str] = {"biwi": "224", "fld": "eps-5", "parse": "120x80"}

_BIWI_SEED, _FLD_SEED, _SPLIT_SEED = 61, 62, 0  # fixed: the data do not vary between runs


@dataclass
class Split:
    """One part of a problem (training, validation or test).

    Attributes
    ----------
    images : uint8 array (N, S, S, 3)
    targets : float32 array (N, L)
        In the variant's own space (degrees; pixels of the network input).
    common_scale : float array (N, L)
        Factor from an error of the variant's own space to the common space of §6.6.
    identity : int array (N,)
        The person of each image (no person is in two parts).
    face_width : float array (N,) or None
        FLD: the face box width in input pixels (the unit of the failure rate).
    """

    images: np.ndarray
    targets: np.ndarray
    common_scale: np.ndarray
    identity: np.ndarray
    face_width: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.images)


@dataclass
class ProblemData:
    """A problem of §6.2.2 under one pre-processing variant (§6.6), split for training.

    Attributes
    ----------
    name, preprocessing : str
    train, val, test : Split
    mirror_targets : callable
        The targets of horizontally mirrored images (for
        :func:`hri_workbench.regression.training.fit`).
    extra : dict
        Problem-specific data the metric needs (Parse: the limbs of strict PCP).
    """

    name: str
    preprocessing: str
    train: Split
    val: Split
    test: Split
    mirror_targets: Callable
    extra: dict

    @property
    def output_dim(self) -> int:
        """L, the number of outputs of REG."""
        return int(self.train.targets.shape[1])

    @property
    def image_size(self) -> int:
        """The side S of the network's input."""
        return int(self.train.images.shape[1])


def _shares(sizes: AnalysisSizes, val_share: float) -> tuple[float, float, float]:
    """(train, validation, test) shares of the people: validation is a share of training."""
    rest = 1.0 - sizes.test_share
    return (rest * (1 - val_share), rest * val_share, sizes.test_share)


def _biwi(sizes: AnalysisSizes, image_size: int, variant: str, progress: bool) -> ProblemData:
    heads = render_heads(
        sizes.biwi_images,
        n_identities=sizes.biwi_identities,
        pose="biwi",
        image_size=image_size,
        clutter=True,  # Biwi's heads are seen before a room: the larger windows hold context
        seed=_BIWI_SEED,
        progress=progress,
    )
    parts = identity_split(heads, _shares(sizes, sizes.val_share), seed=_SPLIT_SEED)

    def split(part) -> Split:
        return Split(
            images=biwi_window(part.images, part.bbox, variant),
            targets=part.pose.astype(np.float32),
            common_scale=np.ones(part.pose.shape),  # angles do not depend on the window
            identity=part.identity,
        )

    train, val, test = (split(p) for p in parts)
    return ProblemData("biwi", variant, train, val, test, pose_mirror_targets, {})


def _fld(sizes: AnalysisSizes, image_size: int, variant: str, progress: bool) -> ProblemData:
    faces = render_heads(
        sizes.fld_images,
        n_identities=sizes.fld_identities,
        pose="frontal",  # faces found by a face detector, as in chapter 5 (§5.4.4)
        image_size=2 * image_size,  # rendered larger than the input, so crops are not blurred
        seed=_FLD_SEED,
        progress=progress,
    )
    parts = identity_split(faces, _shares(sizes, sizes.fld_val_share), seed=_SPLIT_SEED)

    def split(part) -> Split:
        crops = crop_faces(part, size=image_size, margin=fld_margin(variant))
        scale = fld_to_common(part.bbox, variant)
        return Split(
            images=crops.images,
            targets=crops.landmark_targets.astype(np.float32),
            common_scale=np.repeat(scale[:, None], crops.landmark_targets.shape[1], axis=1),
            identity=part.identity,
            face_width=crops.face_width.astype(float),
        )

    train, val, test = (split(p) for p in parts)
    mirror = landmark_mirror_targets(float(image_size))
    return ProblemData("fld", variant, train, val, test, mirror, {})


def _parse(sizes: AnalysisSizes, image_size: int, variant: str, progress: bool) -> ProblemData:
    built = parse_problem(sizes, image_size, variant, progress)

    def split(part) -> Split:
        images, targets, to_original, identity = part
        scale = np.tile(to_original, targets.shape[1] // 2)  # x, y, x, y, ...
        return Split(images, targets, np.tile(scale, (len(targets), 1)), identity)

    train, val, test = (split(built[p]) for p in ("train", "val", "test"))
    extra = {"metric": lambda pred, part: parse_metric(pred, part.targets)}
    return ProblemData("parse", variant, train, val, test, built["mirror_targets"], extra)


_BUILDERS: dict[str, Callable[..., ProblemData]] = {"biwi": _biwi, "fld": _fld, "parse": _parse}

#: The parts of each problem's own metric (Tables 6.11–6.13), the columns of
#: :func:`problem_metric`.
METRIC_PARTS: dict[str, tuple[str, ...]] = {
    "biwi": ("pitch", "yaw", "roll"),
    "fld": LANDMARK_NAMES,
    "parse": PARSE_PARTS,
}


def load_problem(
    name: str,
    preprocessing: str | None = None,
    *,
    sizes: AnalysisSizes | None = None,
    image_size: int | None = None,
    progress: bool = False,
) -> ProblemData:
    """A problem of §6.2.2 under a pre-processing variant of §6.6, kept in memory once built.

    Parameters
    ----------
    name : {"biwi", "fld", "parse"}
    preprocessing : str, optional
        A variant of :data:`PREPROCESSING` ``[name]``; default the baseline of §6.6.
    sizes : AnalysisSizes, optional
        Default ``hw.profile().analysis``.
    image_size : int, optional
        The network's input side; default ``hw.profile().regression.image_size``.
    progress : bool
        Progress bars while rendering (the first time only: renders are cached).

    Returns
    -------
    ProblemData
        Shared between calls: do not modify its arrays.
    """
    check_choice(name, "problem", tuple(_BUILDERS))
    variant = BASELINE_PREPROCESSING[name] if preprocessing is None else preprocessing
    check_choice(variant, f"pre-processing of problem {name!r}", PREPROCESSING[name])
    sizes = sizes if sizes is not None else profile().analysis
    image_size = image_size if image_size is not None else profile().regression.image_size
    return _cached_problem(name, variant, sizes, int(image_size), bool(progress))


@functools.lru_cache(maxsize=4)
def _cached_problem(name, variant, sizes, image_size, progress) -> ProblemData:
    return _BUILDERS[name](sizes, image_size, variant, progress)


def problem_metric(problem: ProblemData, pred: np.ndarray, split: Split) -> np.ndarray:
    """The problem's own metric per test sample and part (§6.7), before averaging.

    Returns
    -------
    float array (N, K)
        Biwi: the absolute error of each angle (pitch, yaw, roll; Table 6.13). FLD: 1 where a
        landmark's error exceeds 5 % of the face box width (Table 6.11). Parse: the share of
        each part's limbs correctly estimated (strict PCP, Table 6.12), then the full body's.
        The columns are :data:`METRIC_PARTS` ``[problem.name]``.
    """
    pred = np.asarray(pred, dtype=float)
    if problem.name == "biwi":
        return np.abs(pred - split.targets)
    if problem.name == "fld":
        err = landmark_errors(
            pred.reshape(len(pred), -1, 2), split.targets.reshape(len(pred), -1, 2)
        )
        return (err > 0.05 * split.face_width[:, None]).astype(float)
    return problem.extra["metric"](pred, split)
