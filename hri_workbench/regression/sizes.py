"""Experiment sizes of the regression core, per profile (DESIGN §3): ``hw.profile().regression``."""

from __future__ import annotations

from dataclasses import dataclass

from ..profiles import register_sizes

__all__ = ["RegressionSizes"]


@dataclass(frozen=True)
class RegressionSizes:
    """Sizes of the vanilla deep regression of ``01_introduction`` and the shared baselines.

    Attributes
    ----------
    n_images, n_identities : int
        Rendered ``biwi`` heads for regression, and the people they show (the thesis used 50
        MakeHuman models, §4.5).
    image_size : int
        Input side in pixels (the thesis: 224; here smaller, for 2 CPU cores).
    arch : str
        Backbone topology, ``"vgg16"`` (the thesis's VGG-FCL-FT, §4.5) or ``"resnet50"``.
    width : float
        Channel multiplier of the backbone.
    conv_batch_norm : bool
        VGG-16 with a BatchNorm after every convolution (VGG-16-BN). The thesis fine-tunes
        ImageNet weights; our trunks are trained from scratch on the pretext task, and plain
        VGG-16 does not learn from scratch there (measured: chance accuracy after 6 epochs).
    pretrain_images, pretrain_identities, pretrain_epochs : int
        The classification pretext task that stands in for ImageNet pretraining
        (:mod:`hri_workbench.regression.pretraining`).
    max_epochs, patience, batch_size : int
        Regression training (§5.4: patience 5, mini-batch 128).
    """

    n_images: int
    n_identities: int
    image_size: int
    arch: str
    width: float
    conv_batch_norm: bool
    pretrain_images: int
    pretrain_identities: int
    pretrain_epochs: int
    max_epochs: int
    patience: int
    batch_size: int


register_sizes(
    "regression",
    {
        "ci": RegressionSizes(
            n_images=600,
            n_identities=10,
            image_size=64,
            arch="vgg16",
            width=0.125,
            conv_batch_norm=True,
            pretrain_images=600,
            pretrain_identities=10,
            pretrain_epochs=2,
            max_epochs=3,
            patience=2,
            batch_size=64,
        ),
        "class": RegressionSizes(
            n_images=8000,
            n_identities=50,
            image_size=64,
            arch="vgg16",
            width=0.25,
            conv_batch_norm=True,
            pretrain_images=8000,
            pretrain_identities=100,
            pretrain_epochs=6,
            max_epochs=25,
            patience=5,
            batch_size=64,
        ),
        "full": RegressionSizes(
            n_images=100_000,
            n_identities=50,
            image_size=224,
            arch="vgg16",
            width=1.0,
            conv_batch_norm=True,
            pretrain_images=200_000,
            pretrain_identities=500,
            pretrain_epochs=30,
            max_epochs=100,
            patience=5,
            batch_size=128,
        ),
    },
)
