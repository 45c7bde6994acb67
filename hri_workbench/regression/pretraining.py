"""Classification pretraining on rendered heads: our stand-in for ImageNet weights (thesis §4.5).

Every ConvNet of chapters 4–6 starts from weights learned on ImageNet classification, and the
thesis leans on what that brings: features that recognise *what* is in an image whatever its
pose — which is also why VGG-SVR does badly without fine-tuning (§4.5, Table 4.1). ImageNet
weights cannot be fetched here, so :func:`pretrain_classification` trains the backbone on a
classification pretext task of the same kind: telling apart rendered people (identities) seen
under random poses (``uniform`` sampler), lights and backgrounds. The people are drawn with
another seed than any regression data set, so no test person is ever seen in pretraining.

The trained trunk (every block up to ρ(·); not BN nor REG) is cached under
``<cache>/pretrained/`` keyed by the backbone and the pretext task, and loaded into regression
networks with :func:`load_pretrained`. This loop is written out here rather than reusing
:func:`hri_workbench.regression.training.fit` because it is a classification (cross-entropy,
accuracy), not a regression.
"""

from __future__ import annotations

import dataclasses
import json
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import torch
import torch.nn.functional as F

from ..data.cache import cache_key
from ..data.faces import RENDERER_VERSION, render_heads
from ..io import write_atomic
from ..paths import cache_root
from ..profiles import profile, seed_everything
from ..progress import progress_bar
from .backbones import BackboneConfig, RegressionNet, build_backbone
from .sizes import RegressionSizes
from .training import images_to_tensor

__all__ = [
    "PretrainConfig",
    "PretrainResult",
    "build_pretrained",
    "load_pretrained",
    "pretrain_classification",
    "pretrained_backbone",
]

_IDENTITY_SEED_OFFSET = 10_000  # pretext people are drawn apart from every regression set


@dataclass(frozen=True)
class PretrainConfig:
    """The classification pretext task.

    Attributes
    ----------
    n_images, n_identities : int
        Rendered heads and the classes (people) to tell apart.
    epochs, batch_size, lr : int, int, float
        Adam on the cross-entropy.
    pose : str
        Pose sampler of the pretext images: ``uniform``, so that the classes must be recognised
        across poses (the pose invariance of ImageNet features that §4.5 discusses).
    clutter : bool
        Cluttered backgrounds, as natural images have.
    val_fraction : float
        Share of the images held out to measure the classification accuracy.
    seed : int
    """

    n_images: int = 8000
    n_identities: int = 100
    epochs: int = 6
    batch_size: int = 64
    lr: float = 1e-3
    pose: str = "uniform"
    clutter: bool = True
    val_fraction: float = 0.1
    seed: int = 0


@dataclass
class PretrainResult:
    """Pretrained trunk weights, the per-epoch history and where they are cached."""

    state_dict: dict[str, torch.Tensor]
    history: pd.DataFrame
    path: object

    @property
    def accuracy(self) -> float:
        """Held-out classification accuracy after the last epoch."""
        return float(self.history["val_accuracy"].iloc[-1])


def _trunk_config(backbone: BackboneConfig, n_classes: int, image_size: int) -> BackboneConfig:
    # the whole trunk learns (nothing frozen); the classifier is REG without BN before it
    return dataclasses.replace(
        backbone,
        output_dim=n_classes,
        input_size=image_size,
        finetune_from="CB1",
        batch_norm="none",
    ).resolved()


def _trunk_state(net: RegressionNet) -> dict[str, torch.Tensor]:
    return {
        k: v.detach().clone()
        for k, v in net.state_dict().items()
        if not (k.startswith("reg.") or k.startswith("bn."))
    }


def pretrain_classification(
    backbone: BackboneConfig,
    config: PretrainConfig = PretrainConfig(),
    *,
    image_size: int = 64,
    progress: bool = True,
    use_cache: bool = True,
) -> PretrainResult:
    """Pretrain a backbone's trunk by classifying rendered identities; cached on disk.

    Parameters
    ----------
    backbone : BackboneConfig
        The architecture to pretrain (its ``output_dim``, ``batch_norm`` and ``finetune_from``
        do not matter here).
    config : PretrainConfig
        The pretext task.
    image_size : int
        Side of the rendered images, the input size of the network.
    progress : bool
        Progress bars (rendering, epochs).
    use_cache : bool
        Read and write the cached weights (and rendered images).

    Returns
    -------
    PretrainResult
    """
    cfg = _trunk_config(backbone, config.n_identities, image_size)
    key_params = _cache_key_params(cfg, config)
    path = cache_root() / "pretrained" / f"{cfg.arch}-{cache_key(key_params)}.pt"
    meta_path = path.with_suffix(".json")
    if use_cache:
        cached = _load_cached(path, meta_path, key_params)
        if cached is not None:
            return cached

    data = render_heads(
        config.n_images,
        n_identities=config.n_identities,
        pose=config.pose,
        image_size=image_size,
        clutter=config.clutter,
        seed=config.seed + _IDENTITY_SEED_OFFSET,
        progress=progress,
        use_cache=use_cache,
    )
    seed_everything(config.seed)
    gen = torch.Generator().manual_seed(config.seed)
    order = torch.randperm(len(data), generator=gen).numpy()
    n_val = max(1, round(config.val_fraction * len(data)))
    val_idx, train_idx = order[:n_val], order[n_val:]
    labels = torch.from_numpy(data.identity.astype(np.int64))
    net = build_backbone(cfg)
    optimizer = torch.optim.Adam(net.trainable_parameters(), lr=config.lr)
    rows = []
    bar = progress_bar(
        range(1, config.epochs + 1), desc="pretraining (identities)", disable=not progress
    )
    for epoch in bar:
        start = time.perf_counter()
        perm = train_idx[torch.randperm(len(train_idx), generator=gen).numpy()]
        loss_sum, correct, total = _train_epoch(
            net, optimizer, (data.images, labels), perm, config.batch_size, gen
        )
        rows.append(
            {
                "epoch": epoch,
                "loss": loss_sum / max(total, 1),
                "train_accuracy": correct / max(total, 1),
                "val_accuracy": _accuracy(net, data.images, labels, val_idx),
                "seconds": time.perf_counter() - start,
            }
        )
        bar.set_postfix(loss=f"{rows[-1]['loss']:.3f}", acc=f"{rows[-1]['val_accuracy']:.2f}")
    state = _trunk_state(net)
    if use_cache:
        write_atomic(path, lambda tmp: torch.save(state, tmp))
        meta = {"params": key_params, "history": rows}
        write_atomic(meta_path, lambda tmp: tmp.write_text(json.dumps(meta, indent=1)))
    return PretrainResult(state, pd.DataFrame(rows), path)


def _cache_key_params(cfg: BackboneConfig, config: PretrainConfig) -> dict:
    """What the cached weights depend on: the trunk's topology, the pretext, the versions."""
    trunk = {
        k: v
        for k, v in dataclasses.asdict(cfg).items()
        if k not in ("output_dim", "batch_norm", "finetune_from")
    }
    return {
        "backbone": trunk,
        "pretext": dataclasses.asdict(config),
        "renderer": RENDERER_VERSION,
        "torch": torch.__version__.split("+")[0],
    }


def _load_cached(path: Path, meta_path: Path, key_params: dict) -> PretrainResult | None:
    """The cached pretraining of ``key_params``, or None (missing, stale or unreadable)."""
    if not (path.exists() and meta_path.exists()):
        return None
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
        meta = json.loads(meta_path.read_text())
        if meta.get("params") == json.loads(json.dumps(key_params)):
            return PretrainResult(state, pd.DataFrame(meta["history"]), path)
    except (OSError, RuntimeError, ValueError, KeyError) as exc:
        warnings.warn(
            f"pretrained weights {path} cannot be used ({exc}); pretraining again", stacklevel=3
        )
    return None


def _train_epoch(
    net: RegressionNet,
    optimizer: torch.optim.Optimizer,
    data: tuple[np.ndarray, torch.Tensor],
    perm: np.ndarray,
    batch_size: int,
    gen: torch.Generator,
) -> tuple[float, int, int]:
    """One pass of Adam on the cross-entropy over the images ``perm``, mirrored at random.

    Returns the summed loss, the correct predictions and the samples seen (a last mini-batch
    of one image is skipped: BatchNorm needs two).
    """
    images, labels = data
    net.train()
    total, correct, loss_sum = 0, 0, 0.0
    for s in range(0, len(perm) - 1, batch_size):
        idx = perm[s : s + batch_size]
        if len(idx) < 2:
            continue
        x, y = images_to_tensor(images[idx]), labels[idx]
        flip = torch.rand(len(idx), generator=gen) < 0.5  # mirroring keeps the identity
        x[flip] = x[flip].flip(-1)
        logits = net(x)
        loss = F.cross_entropy(logits, y)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        loss_sum += loss.item() * len(idx)
        correct += int((logits.argmax(1) == y).sum())
        total += len(idx)
    return loss_sum, correct, total


def _accuracy(net: RegressionNet, images: np.ndarray, labels: torch.Tensor, idx) -> float:
    """Classification accuracy on the images ``idx``, in eval mode, by mini-batches of 256."""
    net.eval()
    with torch.no_grad():
        correct = sum(
            int(
                (
                    net(images_to_tensor(images[idx[s : s + 256]])).argmax(1)
                    == labels[idx[s : s + 256]]
                ).sum()
            )
            for s in range(0, len(idx), 256)
        )
    return correct / len(idx)


def pretrained_backbone(
    sizes: RegressionSizes | None = None, *, progress: bool = True
) -> tuple[BackboneConfig, PretrainResult]:
    """The backbone of a profile's regression sizes and its pretext pretraining (cached).

    What notebooks 01, 04 and 05 start from: Table 6.1's baseline topology (``sizes.arch`` at
    ``sizes.width``, BN in the convolutions as ``sizes.conv_batch_norm`` says) and its trunk
    trained by :func:`pretrain_classification` on ``sizes.pretrain_images`` rendered people.

    Parameters
    ----------
    sizes : RegressionSizes, optional
        Default: ``hw.profile().regression``.
    progress : bool, default True

    Returns
    -------
    (BackboneConfig, PretrainResult)
    """
    sizes = sizes if sizes is not None else profile().regression
    backbone = BackboneConfig(
        arch=sizes.arch, width=sizes.width, conv_batch_norm=sizes.conv_batch_norm
    )
    pretext = PretrainConfig(
        n_images=sizes.pretrain_images,
        n_identities=sizes.pretrain_identities,
        epochs=sizes.pretrain_epochs,
    )
    result = pretrain_classification(
        backbone, pretext, image_size=sizes.image_size, progress=progress
    )
    return backbone, result


def load_pretrained(net: RegressionNet, state_dict: dict[str, torch.Tensor]) -> list[str]:
    """Copy the pretrained tensors whose names and shapes match into ``net``; returns their names.

    The regression head (BN, REG) is never taken from the pretext network. A network that takes
    fewer blocks (ρ(CB5) after a pretext with FC layers) takes what it has.

    Raises
    ------
    ValueError
        When no tensor matches: the weights belong to another architecture or width.
    """
    own = net.state_dict()
    taken = {
        k: v
        for k, v in state_dict.items()
        if k in own and own[k].shape == v.shape and not k.startswith(("reg.", "bn."))
    }
    if not taken:
        raise ValueError(
            "none of the pretrained tensors fits this network: another "
            "architecture, width or input size?"
        )
    own.update(taken)
    net.load_state_dict(own)
    return sorted(taken)


def build_pretrained(
    backbone: BackboneConfig,
    state_dict: dict[str, torch.Tensor] | None,
    *,
    input_size: int,
    output_dim: int,
    seed: int | None = None,
) -> RegressionNet:
    """A fresh network of ``backbone`` for ``input_size`` images and ``output_dim`` targets.

    The pretrained trunk ``state_dict`` is loaded (:func:`load_pretrained`; None: none).
    ``seed`` (if given) seeds everything first, so that the layers the pretext task did not
    train (BN, REG) start alike.
    """
    if seed is not None:
        seed_everything(seed)
    cfg = dataclasses.replace(backbone, input_size=input_size, output_dim=output_dim)
    net = build_backbone(cfg)
    if state_dict is not None:
        load_pretrained(net, state_dict)
    return net
