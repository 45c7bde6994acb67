"""torchvision's ImageNet weights, copied into a :class:`~.network.RegressionNet` (optional).

Only when their file is already on disk: nothing is ever downloaded, and torchvision itself is
not needed. :func:`torchvision_key_map` says which torchvision tensor goes where.
"""

from __future__ import annotations

from pathlib import Path

import torch

from .network import RegressionNet
from .vgg import VGG_BLOCKS

__all__ = ["TORCHVISION_WEIGHT_FILES", "load_torchvision_weights", "torchvision_key_map"]

#: Standard file names of torchvision's ImageNet weights, looked up (never downloaded) in
#: ``torch.hub.get_dir()/checkpoints`` by :func:`load_torchvision_weights`, in this order.
TORCHVISION_WEIGHT_FILES: dict[str, tuple[str, ...]] = {
    "vgg16": ("vgg16-397923af.pth",),
    "vgg16_bn": ("vgg16_bn-6c64b313.pth",),
    "resnet50": ("resnet50-0676ba61.pth", "resnet50-11ad3fa6.pth"),
}


def _vgg_feature_offsets(conv_batch_norm: bool) -> list[int]:
    """Index in torchvision's ``features`` Sequential of the first layer of each CB."""
    per_conv = 3 if conv_batch_norm else 2  # conv [bn] relu
    offsets, i = [], 0
    for channels in VGG_BLOCKS:
        offsets.append(i)
        i += per_conv * len(channels) + 1  # + max pooling
    return offsets


def torchvision_key_map(net: RegressionNet) -> dict[str, str]:
    """Map torchvision's state-dict keys to this net's, for every tensor that comes from ImageNet.

    VGG-16 (``vgg16`` / ``vgg16_bn``): ``features.{k}.*`` → ``cb{i}.{k - offset_i}.*`` (our
    CB Sequentials keep torchvision's layer order), ``classifier.0.*`` → ``fc1.linear.*`` and
    ``classifier.3.*`` → ``fc2.linear.*`` when those layers are built. ResNet-50: ``conv1.*`` →
    ``cb1.conv.*``, ``bn1.*`` → ``cb1.bn.*``, ``layer{j}.*`` → ``cb{j+1}.*`` (same bottleneck
    attribute names).

    Not mapped, on purpose, so they keep their initialisation: the ImageNet classifier SM
    (``classifier.6.*``, ``fc.*``) that §6.2.1 removes; ``reg`` and ``bn`` (new layers of the
    regression head) and the BNB BatchNorm of ``fc2``; and ``classifier.0`` / ``classifier.3``
    when ``regress_from`` does not build FC¹ / FC².
    """
    cfg = net.config
    ours = [
        k
        for k in net.state_dict()
        if k.split(".", 1)[0] in {"cb1", "cb2", "cb3", "cb4", "cb5", "fc1", "fc2"}
    ]
    mapping: dict[str, str] = {}
    if cfg.arch == "vgg16":
        offsets = _vgg_feature_offsets(cfg.conv_batch_norm)
        for key in ours:
            block, rest = key.split(".", 1)
            if block.startswith("cb"):
                index, param = rest.split(".", 1)
                tv = f"features.{offsets[int(block[2]) - 1] + int(index)}.{param}"
            elif rest.startswith("linear."):
                tv = f"classifier.{0 if block == 'fc1' else 3}.{rest.removeprefix('linear.')}"
            else:  # fc2.bn.* of BNB: new layer
                continue
            mapping[tv] = key
    else:
        for key in ours:
            block, rest = key.split(".", 1)
            if block == "cb1":
                part, param = rest.split(".", 1)
                tv = f"{'conv1' if part == 'conv' else 'bn1'}.{param}"
            else:
                tv = f"layer{int(block[2]) - 1}.{rest}"
            mapping[tv] = key
    return mapping


def _weights_file(net: RegressionNet) -> Path | None:
    cfg = net.config
    name = "vgg16_bn" if cfg.arch == "vgg16" and cfg.conv_batch_norm else cfg.arch
    folder = Path(torch.hub.get_dir()) / "checkpoints"
    for filename in TORCHVISION_WEIGHT_FILES[name]:
        if (folder / filename).is_file():
            return folder / filename
    return None


def load_torchvision_weights(net: RegressionNet) -> bool:
    """Copy torchvision's ImageNet weights into ``net`` if their file is already on disk.

    Looks only in ``torch.hub.get_dir()/checkpoints`` for the standard file names of
    :data:`TORCHVISION_WEIGHT_FILES` (``vgg16-397923af.pth``, ``vgg16_bn-6c64b313.pth`` when
    ``conv_batch_norm``, ``resnet50-0676ba61.pth`` then ``resnet50-11ad3fa6.pth``), and never
    downloads; torchvision itself is not needed. The file is read with
    ``torch.load(path, map_location="cpu", weights_only=True)`` and copied by
    :func:`torchvision_key_map`; the tensors that it leaves out (SM, BN, REG, BNB) keep their
    initialisation. ``num_batches_tracked`` buffers, absent from some older files, are copied
    when present and otherwise left at 0. ``requires_grad`` and the train/eval modes are left
    as they are.

    Returns
    -------
    bool
        True if weights were copied, False (and ``net`` untouched) when no file is found.

    Raises
    ------
    ValueError
        If the net cannot hold the ImageNet weights: ``width`` ≠ 1.0 or ``in_channels`` ≠ 3;
        for VGG-16 with FC¹ built, ``input_size`` ≠ 224 or ``pooling`` ≠ "flatten" (FC¹
        expects the 7×7×512 flattened maps). The convolutions alone (ResNet-50, VGG-16 ρ(CB⁵))
        accept any input size. Also if the file lacks a needed tensor or has a wrong shape
        (then nothing is copied).
    """
    cfg = net.config
    if cfg.width != 1.0:
        raise ValueError(f"ImageNet weights need width=1.0, got width={cfg.width!r}")
    if cfg.in_channels != 3:
        raise ValueError(f"ImageNet weights need in_channels=3, got {cfg.in_channels!r}")
    if cfg.arch == "vgg16" and hasattr(net, "fc1"):
        if cfg.input_size != 224 or cfg.pooling != "flatten":
            raise ValueError(
                "ImageNet weights of VGG-16's FC1 expect the flattened 7x7x512 maps of a "
                "224x224 input: need input_size=224 and pooling='flatten', got "
                f"input_size={cfg.input_size!r}, pooling={cfg.pooling!r}"
            )
    path = _weights_file(net)
    if path is None:
        return False
    source = torch.load(path, map_location="cpu", weights_only=True)
    target = net.state_dict()
    pairs = []
    for tv_key, key in torchvision_key_map(net).items():
        if tv_key not in source:
            if tv_key.endswith("num_batches_tracked"):
                continue
            raise ValueError(f"{path.name} has no tensor {tv_key!r} (needed for {key!r})")
        if tuple(source[tv_key].shape) != tuple(target[key].shape):
            raise ValueError(
                f"{path.name}: {tv_key!r} has shape {tuple(source[tv_key].shape)}, "
                f"{key!r} needs {tuple(target[key].shape)}"
            )
        pairs.append((target[key], source[tv_key]))
    with torch.no_grad():
        for dst, src in pairs:
            dst.copy_(src)
    return True
