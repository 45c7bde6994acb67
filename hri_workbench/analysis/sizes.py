"""Experiment sizes of notebook 06 per profile (DESIGN §3): ``hw.profile().analysis``.

The backbone (width, VGG-16-BN, image side) and the pretext pretraining that stands in for
ImageNet come from the regression core's sizes, ``hw.profile().regression``; what is set here is
what chapter 6 adds: the three problems' sizes, the protocol of §6.5 and the study's grid.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..profiles import register_sizes

__all__ = ["AnalysisSizes"]


@dataclass(frozen=True)
class AnalysisSizes:
    """Sizes of notebook 06 (``hw.profile().analysis``).

    Attributes
    ----------
    biwi_images, biwi_identities : int
        The Biwi-like head-pose set (§6.2.2; Biwi: 15 000 images of 20 people).
    fld_images, fld_identities : int
        The FLD-like face crops (§6.2.2; LFW + NET: 13 466 faces).
    parse_images, parse_identities : int
        The Parse-like body-pose set (§6.2.2; Parse: 305 images of different people).
    parse_rotation_step : float
        Step in degrees of the rotations in [−12°, 12°] that augment Parse's training images
        (§6.2.2: 0.5°, 49 angles).
    test_share : float
        Share of the people (images, for Parse) held out for test.
    val_share, fld_val_share : float
        Share of the training people kept for validation: 20 %, 26 % for FLD (§6.5).
    max_epochs : int
        Upper bound of a training with early stopping (§6.5 gives none; ``full`` takes the 50
        epochs of §6.3.1's trainings).
    patience : int
        Early stopping, §6.5: "a patience equal to four epochs".
    curve_epochs : int
        Epochs of the fixed-length trainings of §6.3 (Figs. 6.1, 6.2; the thesis: 50).
    batch_size_vgg, batch_size_resnet : int
        Mini-batch sizes chosen in §6.3.2: 128 for VGG-16 and 64 for ResNet-50 (``full``). The
        small profiles have about a tenth of the thesis's images, so their batches are a
        quarter (32 and 16, the same ratio): with 128 an epoch of 780 images is six steps.
    resnet_pretrain_epochs : int
        Epochs of ResNet-50's pretext pretraining (:func:`~.runs.pretrained_trunk`); VGG-16's
        is the regression core's (``hw.profile().regression.pretrain_epochs``, cached by
        notebook 01). In ``class`` one epoch: the six of VGG-16 would take about 20 minutes on
        2 cores (measured: 208 s per epoch of the 8000 pretext images).
    runs : int
        Trainings per configuration (seeds) in the profile's grid: 5 in §6.9 (§6.3.1's curves
        had three; the grid runs them five times too); 1 in the small profiles.
    grid : str
        The study grid of this profile (``hri_workbench/study/grids/<grid>.toml``).
    """

    biwi_images: int
    biwi_identities: int
    fld_images: int
    fld_identities: int
    parse_images: int
    parse_identities: int
    parse_rotation_step: float
    test_share: float
    val_share: float
    fld_val_share: float
    max_epochs: int
    patience: int
    curve_epochs: int
    batch_size_vgg: int
    batch_size_resnet: int
    resnet_pretrain_epochs: int
    runs: int
    grid: str


register_sizes(
    "analysis",
    {
        "ci": AnalysisSizes(
            biwi_images=240,
            biwi_identities=10,
            fld_images=240,
            fld_identities=10,
            parse_images=120,
            parse_identities=10,
            parse_rotation_step=12.0,
            test_share=0.2,
            val_share=0.2,
            fld_val_share=0.26,
            max_epochs=2,
            patience=4,
            curve_epochs=2,
            batch_size_vgg=32,
            batch_size_resnet=16,
            resnet_pretrain_epochs=2,
            runs=1,
            grid="analysis-ci",
        ),
        "class": AnalysisSizes(
            biwi_images=1200,
            biwi_identities=20,
            fld_images=1200,
            fld_identities=30,
            parse_images=305,
            parse_identities=40,
            parse_rotation_step=4.0,
            test_share=0.2,
            val_share=0.2,
            fld_val_share=0.26,
            max_epochs=12,
            patience=4,
            curve_epochs=8,
            batch_size_vgg=32,
            batch_size_resnet=16,
            resnet_pretrain_epochs=1,
            runs=1,
            grid="analysis-class",
        ),
        "full": AnalysisSizes(
            biwi_images=15_000,
            biwi_identities=20,
            fld_images=13_466,
            fld_identities=200,
            parse_images=305,
            parse_identities=100,
            parse_rotation_step=0.5,
            test_share=0.2,
            val_share=0.2,
            fld_val_share=0.26,
            max_epochs=50,
            patience=4,
            curve_epochs=50,
            batch_size_vgg=128,
            batch_size_resnet=64,
            resnet_pretrain_epochs=30,
            runs=5,
            grid="analysis-full",
        ),
    },
)
