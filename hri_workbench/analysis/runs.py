"""One run of chapter 6's study: a network variant trained on a problem, and what it measured.

:func:`deep_regression` is the study's run function (``"analysis.deep_regression"``): a
configuration and a seed in, the metrics and per-sample errors of one training out. It reads
top to bottom: the problem's data under its pre-processing (§6.2.2, §6.6) → the backbone variant
of §6.5 on the pretrained trunk → the optimizer and batch size of §6.3 → training with early
stopping on the validation MSE (§6.5) → the errors of the thesis's tables.

A configuration is a flat dict; every key but ``problem`` and ``network`` may be left out, and
then takes the value of the baseline of Table 6.1 and §6.3:

=================  ==========================================================================
key                meaning (default)
=================  ==========================================================================
``problem``        ``"biwi"``, ``"fld"`` or ``"parse"`` (§6.2.2)
``dataset``        ``"synthetic"`` (the rendered analogue) or the problem's registered real set
                   (:data:`~.problems.REAL_DATASETS`: ``"biwi"``, ``"lfw_net"``, ``"parse"``)
``network``        ``"vgg16"`` or ``"resnet50"`` (§6.2.1)
``batch_norm``     ``"BN"``, ``"none"``, ``"BNB"`` (Table 6.1: BN for VGG-16, none for ResNet-50)
``dropout``        ``"00"``, ``"10"``, ``"01"``, ``"11"`` (VGG-16; Table 6.1: 10)
``finetune_from``  the first trained block (Table 6.1: CB5 for VGG-16, CB3 for ResNet-50)
``regress_from``   ρ(·): ``"CB5"``, ``"FC1"``, ``"FC2"``, ``"GAP"`` (Table 6.1: FC2, GAP)
``pooling``        ``"flatten"``, ``"gap"``, ``"gmp"`` (Table 6.1: flatten, gap)
``mirror``         mirror the training images (§6.6, Table 6.9: yes)
``preprocessing``  a variant of §6.6 (:data:`~.problems.PREPROCESSING`; the baseline of §6.6)
``optimizer``      §6.3.2: ``"adadelta"`` for VGG-16, ``"adam"`` for ResNet-50
``lr``             the optimizer's Keras default (§6.3.1 uses "the default parameter values")
``batch_size``     §6.3.2: 128 for VGG-16, 64 for ResNet-50
``epochs``         the most epochs (``hw.profile().analysis.max_epochs``)
``early_stopping`` stop when the validation MSE has not improved for ``patience`` epochs (true;
                   false trains ``epochs`` epochs, as §6.3's Figs. 6.1–6.2 do)
``patience``       §6.5: 4
``profile``        whose sizes the run uses (the active profile)
=================  ==========================================================================

A run's key in a study store is the hash of its configuration (``hw.study.run_key``), so a
run on a real data set, which writes ``dataset``, never shares a key with a synthetic one. The
synthetic runs leave ``dataset`` out, as before it existed, and keep their keys (the stores
written then still read); written out, ``dataset = "synthetic"`` runs the same training under
another key (the grids and :func:`~.experiments.with_datasets` leave it out).
"""

from __future__ import annotations

import dataclasses
import functools
import time

import numpy as np

from .. import study
from ..profiles import profile
from ..regression.backbones import BackboneConfig
from ..regression.pretraining import PretrainConfig, pretrain_classification
from ..regression.sizes import RegressionSizes
from ..regression.training import TrainConfig
from ..regression.vanilla import DeepRegressor
from ..validation import check_choice, check_int
from .problems import (
    METRIC_PARTS,
    PROBLEMS,
    ProblemData,
    Split,
    check_dataset,
    load_problem,
    problem_metric,
)

__all__ = [
    "BASELINE_VARIANT",
    "KERAS_LEARNING_RATES",
    "RUN_VERSION",
    "deep_regression",
    "pretrained_trunk",
    "shared_steps",
    "trunk_config",
]

RUN_VERSION = "1"

#: Keras 1's default learning rates, which §6.3.1 trains with ("the default parameter values
#: given in [26]"); torch's other defaults are kept (e.g. AdaDelta's ρ = 0.9 where Keras has 0.95).
KERAS_LEARNING_RATES = {
    "adadelta": 1.0,
    "adam": 1e-3,
    "rmsprop": 1e-3,
    "adagrad": 1e-2,
    "sgd": 1e-2,
}

_OPTIMIZER = {"vgg16": "adadelta", "resnet50": "adam"}  # §6.3.2
_KNOWN_KEYS = frozenset(
    {
        *("problem", "network", "batch_norm", "dropout", "finetune_from", "regress_from"),
        *("pooling", "mirror", "preprocessing", "optimizer", "lr", "batch_size", "epochs"),
        *("early_stopping", "patience", "profile", "dataset"),
    }
)
_VARIANT_KEYS = ("batch_norm", "dropout", "finetune_from", "regress_from", "pooling")

#: Table 6.1's baselines, written out as a grid writes them (PL: VGG-16's Fl is "flatten").
BASELINE_VARIANT = {
    "vgg16": {
        "batch_norm": "BN",
        "dropout": "10",
        "finetune_from": "CB5",
        "regress_from": "FC2",
        "pooling": "flatten",
    },
    "resnet50": {
        "batch_norm": "none",
        "dropout": "00",
        "finetune_from": "CB3",
        "regress_from": "GAP",
        "pooling": "gap",
    },
}


def trunk_config(network: str, sizes: RegressionSizes) -> BackboneConfig:
    """The trunk of ``network`` at the regression core's sizes, before any pretraining.

    VGG-16 is VGG-16-BN when ``sizes.conv_batch_norm`` (plain VGG-16 does not learn from
    scratch); ResNet-50 has its own BatchNorm layers. The baseline variant of Table 6.1.
    """
    check_choice(network, "network", ("vgg16", "resnet50"))
    return BackboneConfig(
        arch=network,
        width=sizes.width,
        conv_batch_norm=sizes.conv_batch_norm and network == "vgg16",
    )


@functools.lru_cache(maxsize=4)
def pretrained_trunk(
    network: str, sizes: RegressionSizes, resnet_epochs: int | None = None
) -> tuple[BackboneConfig, dict]:
    """The pretrained trunk of ``network`` at the regression core's sizes (cached on disk).

    ImageNet weights cannot be fetched here (:mod:`hri_workbench.regression.pretraining`), so
    both networks are pretrained on the same pretext task, telling rendered people apart, with
    ``sizes.pretrain_*`` — ResNet-50 for ``resnet_epochs`` epochs when given
    (``hw.profile().analysis.resnet_pretrain_epochs``). The trunk is :func:`trunk_config`'s.

    Returns
    -------
    (BackboneConfig, dict)
        The trunk's configuration (the baseline variant of Table 6.1) and its ``state_dict``.
    """
    backbone = trunk_config(network, sizes)
    pretext = PretrainConfig(
        n_images=sizes.pretrain_images,
        n_identities=sizes.pretrain_identities,
        epochs=resnet_epochs if network == "resnet50" and resnet_epochs else sizes.pretrain_epochs,
    )
    result = pretrain_classification(backbone, pretext, image_size=sizes.image_size, progress=False)
    return backbone, result.state_dict


def _checked(config: dict) -> dict:
    """The configuration with its keys checked (a misspelt key must not run the baseline)."""
    if not isinstance(config, dict):
        raise TypeError(f"a run's config must be a dict, got {type(config).__name__}")
    unknown = sorted(set(config) - _KNOWN_KEYS)
    if unknown:
        raise ValueError(
            f"run config has unknown keys {unknown}; known keys: {sorted(_KNOWN_KEYS)}"
        )
    for key in ("problem", "network"):
        if key not in config:
            raise ValueError(f"run config needs {key!r}; got keys {sorted(config)}")
    check_choice(config["problem"], "config['problem']", PROBLEMS)
    check_choice(config["network"], "config['network']", ("vgg16", "resnet50"))
    check_dataset(config["problem"], config.get("dataset"))
    return config


def _variant(config: dict) -> dict:
    """The §6.5 choices that differ from the arch's baseline (Table 6.1).

    A baseline value is passed as ``None``, which :class:`BackboneConfig` resolves to the
    baseline *adapted to the layers built*: a grid may write VGG-16's baseline ``dropout = "10"``
    beside ``regress_from = "CB5"``, which has no FC layer to drop out from.
    """
    baseline = BASELINE_VARIANT[config["network"]]
    return {k: config[k] for k in _VARIANT_KEYS if config.get(k) not in (None, baseline[k])}


def _per_sample_errors(pred: np.ndarray, split: Split) -> dict[str, np.ndarray]:
    """Absolute and squared errors per sample (mean over the L outputs), own and common space."""
    diff = np.asarray(pred, float) - split.targets
    return {
        "ae": np.abs(diff).mean(axis=1),
        "se": (diff**2).mean(axis=1),
        "ae_common": (np.abs(diff) * split.common_scale).mean(axis=1),
        "se_common": ((diff * split.common_scale) ** 2).mean(axis=1),
    }


def _train_config(config: dict, sizes, seed: int):
    network = config["network"]
    optimizer = config.get("optimizer") or _OPTIMIZER[network]
    epochs = check_int(config.get("epochs", sizes.max_epochs), "config['epochs']", low=1)
    early = bool(config.get("early_stopping", True))
    patience = int(config.get("patience", sizes.patience)) if early else epochs
    default_batch = sizes.batch_size_vgg if network == "vgg16" else sizes.batch_size_resnet
    return TrainConfig(
        optimizer=optimizer,
        lr=float(config.get("lr") or KERAS_LEARNING_RATES[optimizer]),
        batch_size=int(config.get("batch_size") or default_batch),
        max_epochs=epochs,
        patience=patience,
        mirror=bool(config.get("mirror", True)),
        seed=int(seed),
        progress=False,
    )


def _problem_metrics(name: str, part_metric: np.ndarray) -> dict[str, float]:
    """``metric_test`` and one ``part_<name>`` per part (Tables 6.11–6.13), from the samples."""
    scale = 1.0 if name == "biwi" else 100.0  # percentages (Tables 6.11, 6.12)
    parts = scale * part_metric.mean(axis=0)
    out = {f"part_{p}": float(v) for p, v in zip(METRIC_PARTS[name], parts, strict=True)}
    # Parse's last part is the full body; the others' overall score is the mean of the parts
    out["metric_test"] = float(parts[-1] if name == "parse" else parts.mean())
    return out


def _metrics(problem: ProblemData, model: DeepRegressor, prefix: dict) -> tuple[dict, dict]:
    """The scalars and per-sample arrays of a trained model on the three parts.

    ``prefix``: the frozen blocks' outputs for the training and validation images that the
    training computed (``DeepRegressor.fit(..., prefix_out=)``), used instead of the images
    where there (the same predictions, without running the frozen blocks again).
    """
    metrics, arrays = {}, {}
    for part in ("train", "val", "test"):
        split = getattr(problem, part)
        pred = model.predict(prefix.get(part, split.images))
        errors = _per_sample_errors(pred, split)
        metrics[f"mae_{part}"] = float(errors["ae"].mean())
        metrics[f"mse_{part}"] = float(errors["se"].mean())
        arrays[f"{part}_se"] = errors["se"].astype(np.float32)
        arrays[f"{part}_se_common"] = errors["se_common"].astype(np.float32)
        if part == "test":
            metrics["mae_test_common"] = float(errors["ae_common"].mean())
            arrays["test_ae"] = errors["ae"].astype(np.float32)
            arrays["test_ae_common"] = errors["ae_common"].astype(np.float32)
            part_metric = problem_metric(problem, pred, split)
            arrays["test_metric"] = part_metric.astype(np.float32)
            metrics.update(_problem_metrics(problem.name, part_metric))
    return metrics, arrays


_PHASES = ("load", "trunk", "fit", "eval")


def _now() -> tuple[float, float]:
    return time.perf_counter(), time.process_time()


def _phases(clock: list[tuple[float, float]]) -> dict[str, float]:
    """Where a run's time went (``benchmarks/bench_study.py``), wall and CPU seconds per phase.

    The phases: ``load`` (the data, generated or read from the cache), ``trunk`` (the pretrained
    trunk, pretrained on a worker's first run of a network unless cached, and the model),
    ``fit`` (the training: the batches, mirroring included), ``eval`` (the metrics). The CPU
    time is the process's (one thread in a study's worker): on a loaded machine it is about
    what the phase would take on an idle core.
    """
    out = {}
    for name, (w0, c0), (w1, c1) in zip(_PHASES, clock[:-1], clock[1:], strict=True):
        out[f"{name}_seconds"] = w1 - w0
        out[f"{name}_cpu_seconds"] = c1 - c0
    out["seconds"] = clock[-1][0] - clock[0][0]
    out["cpu_seconds"] = clock[-1][1] - clock[0][1]
    return out


def _pretrain_step(network: str, profile_name: str | None) -> None:
    """One shared step: the pretrained trunk of ``network`` under a profile, into the cache."""
    active = profile(profile_name)
    pretrained_trunk(network, active.regression, active.analysis.resnet_pretrain_epochs)


def _data_step(
    problem: str, preprocessing: str | None, profile_name: str | None, dataset: str | None = None
) -> None:
    """One shared step: a problem's images under a pre-processing variant, into the cache."""
    active = profile(profile_name)
    load_problem(
        problem,
        preprocessing,
        sizes=active.analysis,
        image_size=active.regression.image_size,
        dataset=dataset,
    )


def shared_steps(configs: list[dict]) -> list[tuple[functools.partial, list[int]]]:
    """What the runs of ``configs`` share, computed once before them (the run's ``setup``).

    Each network's pretrained trunk (:func:`pretrained_trunk`: minutes of pretext training that
    every run of the network starts from; ResNet-50's, then VGG-16's), then each
    problem's data under each pre-processing variant (§6.2.2, §6.6), each with the positions of
    the configurations that need it. Without this, the first runs of a study, one per worker,
    would each pretrain the same trunk side by side. Both are
    cached on disk (``HRI_CACHE_DIR``), where the runs find them; on a cluster, the workers
    share them only if they share that folder.
    """
    trunks: dict[tuple, list[int]] = {}
    data: dict[tuple, list[int]] = {}
    for i, config in enumerate(configs):
        name = config.get("profile")
        trunks.setdefault((config["network"], name), []).append(i)
        step = (config["problem"], config.get("preprocessing"), name)
        step += (config["dataset"],) if config.get("dataset") else ()  # a real set's own step
        data.setdefault(step, []).append(i)
    order = {"resnet50": 0, "vgg16": 1}
    return [
        *(
            (functools.partial(_pretrain_step, *key), trunks[key])
            for key in sorted(trunks, key=lambda t: (order.get(t[0], 2), str(t[1])))
        ),
        *((functools.partial(_data_step, *key), users) for key, users in data.items()),
    ]


@study.register("analysis.deep_regression", version=RUN_VERSION, setup=shared_steps)
def deep_regression(config: dict, seed: int) -> study.RunResult:
    """Train one configuration of chapter 6 with one seed (the study's run function).

    Parameters
    ----------
    config : dict
        See the module's table; unknown keys are refused.
    seed : int
        Seeds the initial weights of the layers the pretext task did not train, the shuffling
        and the mirroring coin flips.

    Returns
    -------
    hri_workbench.study.RunResult
        ``metrics``: ``mae_train``, ``mae_val``, ``mae_test`` (own space), ``mae_test_common``
        (§6.6's common space), ``mse_train``, ``mse_val``, ``mse_test`` (own space, the
        training loss's units before standardisation), ``metric_test`` (Biwi: MAE in degrees;
        FLD: failure rate in %; Parse: strict PCP in %) and its parts ``part_<name>``
        (:data:`~.problems.METRIC_PARTS`), ``epochs_trained``, ``best_epoch``.
        ``arrays``: ``test_ae``, ``test_ae_common``, ``train_se``, ``val_se``, ``test_se`` per
        sample, and the same squared errors in the common space (``*_se_common``);
        ``test_metric`` (N, K) per sample and part (:func:`~.problems.problem_metric`);
        ``train_loss``, ``val_loss`` per epoch (standardised targets). ``info``: the resolved
        backbone and training settings, the split sizes, and where the time went:
        ``load_seconds`` (the data), ``trunk_seconds`` (the pretrained trunk and the model),
        ``fit_seconds`` (the training), ``eval_seconds`` (the metrics), ``seconds`` (all), and
        the same as CPU time (``load_cpu_seconds``, ..., ``cpu_seconds``).
    """
    clock = [_now()]
    config = _checked(config)
    active = profile(config.get("profile"))
    sizes, reg = active.analysis, active.regression
    problem = load_problem(
        config["problem"],
        config.get("preprocessing"),
        sizes=sizes,
        image_size=reg.image_size,
        dataset=config.get("dataset"),
    )
    clock.append(_now())  # the data
    trunk, state = pretrained_trunk(config["network"], reg, sizes.resnet_pretrain_epochs)
    backbone = dataclasses.replace(trunk, **_variant(config))  # validated against the arch
    train = _train_config(config, sizes, seed)
    model = DeepRegressor(
        backbone, train, pretrained=state, standardize=True, mirror_targets=problem.mirror_targets
    )
    clock.append(_now())  # the pretrained trunk and the model
    prefix: dict = {}
    model.fit(
        problem.train.images,
        problem.train.targets,
        problem.val.images,
        problem.val.targets,
        prefix_out=prefix,
    )
    clock.append(_now())  # the training
    metrics, arrays = _metrics(problem, model, prefix)
    del prefix
    curve = model.history_.to_frame()
    arrays["train_loss"] = curve["train_loss"].to_numpy(np.float32)
    arrays["val_loss"] = curve["val_loss"].to_numpy(np.float32)
    metrics["epochs_trained"] = float(len(curve))
    metrics["best_epoch"] = float(model.history_.best_epoch)
    info = {
        "backbone": dataclasses.asdict(backbone.resolved()),
        "train": dataclasses.asdict(train),
        "n_train": len(problem.train),
        "n_val": len(problem.val),
        "n_test": len(problem.test),
        **_phases([*clock, _now()]),  # the evaluation ends the run
    }
    return study.RunResult(metrics=metrics, arrays=arrays, info=info)
