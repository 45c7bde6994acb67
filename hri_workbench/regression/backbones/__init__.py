"""VGG-16 and ResNet-50 written by hand, with named blocks for the variants of thesis chapter 6.

The study of chapter 6 fine-tunes two ImageNet networks for regression. In the notation of
§6.2.1, VGG-16 is

    CB¹ – CB² – CB³ – CB⁴ – CB⁵ – Fl – FC¹ – FC² – SM

and ResNet-50 is

    CB¹ – CB² – CB³ – CB⁴ – CB⁵ – GAP – SM,

where CBⁱ is the i-th convolution block (for ResNet-50, CB² to CB⁵ are its residual stages), Fl
a flatten layer, FCⁱ a fully connected layer (dropout rate 50 %), GAP global average pooling and
SM the ImageNet soft-max. For regression SM is removed and replaced by REG, a linear layer with
as many outputs as the target space has dimensions. §6.5 then varies one choice at a time around
the baselines of Table 6.1:

=========  ====  ====  =====  =========  ====
network    BN    FT    DO     RL         PL
=========  ====  ====  =====  =========  ====
VGG-16     BN    CB⁵   10-DO  ρ(FC²)     Fl
ResNet-50  none  CB³   –      ρ(GAP)     GAP
=========  ====  ====  =====  =========  ====

(batch normalisation before REG, fine-tuning depth, dropout, regressed layer, pooling layer;
Table 6.1 writes VGG-16's PL as FC², meaning the flatten layer Fl that feeds FC¹, and its
ResNet-50 BN cell, printed "BN" in the extracted text, is the overlined no-BN of §6.5.1).
:class:`BackboneConfig` has one field for each of these columns, and :func:`build_backbone`
returns a :class:`RegressionNet` whose submodules carry the thesis's block names (``cb1`` …
``cb5``, ``pool``, ``fc1``, ``fc2``, ``bn``, ``reg``), so a notebook can freeze, inspect or
regress from any of them.

The topologies are written here with plain :mod:`torch.nn` because torchvision is not usable
in this environment. They follow torchvision's definitions layer for layer (VGG-16 "model D" of
Simonyan & Zisserman, ResNet-50 v1.5 with the stride on the 3×3 convolution of a bottleneck), so
that at ``width=1.0`` the parameter counts are torchvision's (138,357,544 and 25,557,032 with a
1000-way REG and no BN) and torchvision's ImageNet weights can be copied in by
:func:`load_torchvision_weights` when its weights files are already on disk. Those weights are
optional: nothing is ever downloaded, and every network here can also be trained from scratch —
at ``width`` 0.125–0.25 and small inputs, on two CPU cores (the thesis's Keras 1.1.1 networks
differ in small details, e.g. Keras's ResNet-50 strides its first 1×1 convolution).

Examples
--------
>>> from hri_workbench.regression.backbones import BackboneConfig, build_backbone
>>> net = build_backbone(BackboneConfig("vgg16", output_dim=3, width=0.125, input_size=64))
>>> list(net.blocks())
['cb1', 'cb2', 'cb3', 'cb4', 'cb5', 'pool', 'fc1', 'fc2', 'bn', 'reg']
>>> net.frozen_blocks()
['cb1', 'cb2', 'cb3', 'cb4']

Modules: :mod:`.config` (:class:`BackboneConfig`, the choices of §6.5 and Table 6.1's
baselines), :mod:`.vgg` and :mod:`.resnet` (the two topologies' layers), :mod:`.network`
(:class:`RegressionNet`, :func:`build_backbone`, :func:`describe`) and
:mod:`.torchvision_weights` (the optional ImageNet weights); every name is importable from this
package too.
"""

from __future__ import annotations

from .config import ARCHS, BLOCK_ORDER, BackboneConfig
from .network import RegressionNet, build_backbone, describe
from .resnet import Bottleneck
from .torchvision_weights import (
    TORCHVISION_WEIGHT_FILES,
    load_torchvision_weights,
    torchvision_key_map,
)

__all__ = [
    "ARCHS",
    "BLOCK_ORDER",
    "TORCHVISION_WEIGHT_FILES",
    "BackboneConfig",
    "Bottleneck",
    "RegressionNet",
    "build_backbone",
    "describe",
    "load_torchvision_weights",
    "torchvision_key_map",
]
