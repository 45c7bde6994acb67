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

Each problem also runs on its real data set of §6.2.2 once registered (``hri-workbench data add``,
:mod:`hri_workbench.data.registry`): ``dataset`` = :data:`REAL_DATASETS` ``[name]`` (``"biwi"``,
``"lfw_net"``, ``"parse"``) instead of ``"synthetic"``, the default. The real images go through
the same pre-processing variants, split and metric; see :func:`load_problem` for what differs.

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

from ..data.choice import SYNTHETIC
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
from .bodies_problem import (
    PARSE_PARTS,
    PARSE_VARIANTS,
    parse_metric,
    parse_parts,
    parse_problem,
)
from .preprocessing import BIWI_VARIANTS, FLD_VARIANTS, biwi_window, fld_margin, fld_to_common
from .sizes import AnalysisSizes

__all__ = [
    "BASELINE_PREPROCESSING",
    "METRIC_PARTS",
    "PREPROCESSING",
    "PROBLEMS",
    "REAL_DATASETS",
    "ProblemData",
    "Split",
    "check_dataset",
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

#: The real data set of each problem (§6.2.2): Biwi [49], the LFW + NET points of [166], Parse
#: [138] — the names of their manifests (``data_manifests/``).
REAL_DATASETS: dict[str, str] = {"biwi": "biwi", "fld": "lfw_net", "parse": "parse"}

#: The Biwi crop of the ``224`` variant, in head widths (``hw.data.biwi.load``'s ``window``):
#: the thesis cuts 224 × 224 pixels around the face from the 640 × 480 frames; the loader's crop
#: is fx · 200 mm · window / z pixels, so 2.16 head widths is 224 pixels at 1 m (fx = 517.7),
#: the distance of Biwi's people, and follows the head when it is nearer or farther.
BIWI_REAL_WINDOW = 2.16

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
    return _parse_data(parse_problem(sizes, image_size, variant, progress), variant)


def _parse_data(built: dict, variant: str) -> ProblemData:
    def split(part) -> Split:
        images, targets, to_original, identity = part
        scale = np.tile(to_original, targets.shape[1] // 2)  # x, y, x, y, ...
        return Split(images, targets, np.tile(scale, (len(targets), 1)), identity)

    train, val, test = (split(built[p]) for p in ("train", "val", "test"))
    extra = {"metric": lambda pred, part: parse_metric(pred, part.targets)}
    return ProblemData("parse", variant, train, val, test, built["mirror_targets"], extra)


def _registry():
    from ..data.registry import Registry

    return Registry()


def _biwi_real(sizes: AnalysisSizes, image_size: int, variant: str, progress: bool) -> ProblemData:
    """Real Biwi: the registered frames cut around the head, split by sequence."""
    heads = _registry().load(
        "biwi", image_size=image_size, window=BIWI_REAL_WINDOW, progress=progress
    )
    parts = identity_split(heads, _shares(sizes, sizes.val_share), seed=_SPLIT_SEED)

    def split(part) -> Split:
        return Split(
            images=biwi_window(part.images, part.bbox, variant),
            targets=part.pose.astype(np.float32),
            common_scale=np.ones(part.pose.shape),
            identity=part.identity,
        )

    train, val, test = (split(p) for p in parts)
    return ProblemData("biwi", variant, train, val, test, pose_mirror_targets, {})


def _fld_real(sizes: AnalysisSizes, image_size: int, variant: str, progress: bool) -> ProblemData:
    """Real LFW + NET: [166]'s training list and its test list, boxes expanded by ε %.

    The training list is split by person into training and validation; ε is the loader's
    ``margin``.
    """
    registry, margin = _registry(), fld_margin(variant)
    # §6.6: every crop side is the box's larger side times 1 + 2ε, so the map to ε-5 is one factor
    to_common = (1 + 2 * margin) / (1 + 2 * fld_margin(BASELINE_PREPROCESSING["fld"]))
    faces = {
        part: registry.load(
            "lfw_net", part=part, image_size=image_size, margin=margin, progress=progress
        )
        for part in ("train", "test")
    }
    val_share = sizes.fld_val_share
    fit, val = identity_split(faces["train"], (1 - val_share, val_share), seed=_SPLIT_SEED)

    def split(part) -> Split:
        targets = part.landmark_targets.astype(np.float32)
        return Split(
            images=part.images,
            targets=targets,
            common_scale=np.full(targets.shape, to_common),
            identity=part.identity,
            face_width=part.face_width.astype(float),
        )

    test = split(faces["test"])
    # [166]'s partition as published: its test list numbers its people on its own
    test.identity = test.identity + int(faces["train"].identity.max()) + 1
    mirror = landmark_mirror_targets(float(image_size))
    return ProblemData("fld", variant, split(fit), split(val), test, mirror, {})


def _parse_real(sizes: AnalysisSizes, image_size: int, variant: str, progress: bool) -> ProblemData:
    """Real Parse: the standard 100 / 205 split, validation people drawn from the 100."""
    from ..data.bodies import identity_split as bodies_split

    registry = _registry()
    first = registry.load("parse", part="train", image_size=image_size, progress=progress)
    test = registry.load("parse", part="test", image_size=image_size, progress=progress)
    val_share = sizes.val_share
    train, val = bodies_split(first, (1 - val_share, val_share), seed=_SPLIT_SEED)
    built = parse_parts(train, val, test, sizes, image_size, variant)
    return _parse_data(built, variant)


_BUILDERS: dict[tuple[str, bool], Callable[..., ProblemData]] = {
    ("biwi", False): _biwi,
    ("fld", False): _fld,
    ("parse", False): _parse,
    ("biwi", True): _biwi_real,
    ("fld", True): _fld_real,
    ("parse", True): _parse_real,
}


def check_dataset(problem: str, dataset: str | None) -> str:
    """``dataset`` checked for ``problem``: ``"synthetic"`` (also for None) or its real set."""
    check_choice(problem, "problem", PROBLEMS)
    dataset = SYNTHETIC if dataset in (None, "") else dataset
    check_choice(dataset, f"data set of problem {problem!r}", (SYNTHETIC, REAL_DATASETS[problem]))
    return dataset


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
    dataset: str | None = None,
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
    dataset : str, optional
        ``"synthetic"`` (default, also for None) or the problem's real data set
        (:data:`REAL_DATASETS`), read from the registry (``$HRI_DATA``; a set not registered
        raises :class:`~hri_workbench.data.registry.NotRegisteredError` saying how to add it).
        On the real sets the profile's sizes do not apply (every image is used) and:

        - Biwi: the crops of ``hw.data.biwi.load`` (:data:`BIWI_REAL_WINDOW`), split by
          sequence with the profile's shares, since the split of [93] is not published;
        - LFW + NET: [166]'s training list, split by person into training and validation
          (``fld_val_share``), and its test list;
        - Parse: the standard first 100 / last 205 images, the validation people drawn from the
          100 (``val_share``); each image centred in a square by the loader, then cut to the
          central 2 : 3 strip as the rendered people are (:mod:`.bodies_problem`).

    Returns
    -------
    ProblemData
        Shared between calls: do not modify its arrays.
    """
    check_choice(name, "problem", PROBLEMS)
    variant = BASELINE_PREPROCESSING[name] if preprocessing is None else preprocessing
    check_choice(variant, f"pre-processing of problem {name!r}", PREPROCESSING[name])
    real = check_dataset(name, dataset) != SYNTHETIC
    sizes = sizes if sizes is not None else profile().analysis
    image_size = image_size if image_size is not None else profile().regression.image_size
    where = ""
    if real:  # kept per registration: another $HRI_DATA, or the set registered again, reloads
        registry = _registry()
        record = registry.provenance(REAL_DATASETS[name])
        where = f"{registry.root}:{record['tree_sha256']}"
    return _cached_problem(name, variant, sizes, int(image_size), bool(progress), real, where)


@functools.lru_cache(maxsize=4)
def _cached_problem(name, variant, sizes, image_size, progress, real, where) -> ProblemData:
    return _BUILDERS[name, real](sizes, image_size, variant, progress)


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
