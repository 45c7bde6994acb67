"""Which data set a chapter notebook runs on: its synthetic analogue (default) or a real one.

Each chapter notebook has one cell::

    DATASET = None  # None: $HRI_DATASET_BIWI, else "synthetic"; or "biwi" (registered)
    data_choice = hw.data.choose("biwi", DATASET)
    if data_choice.real:
        heads = data_choice.load(image_size=R.image_size)

:func:`choose` reads the notebook's ``DATASET`` or, when it is None, the environment variable
``HRI_DATASET_<NAME>`` (so that ``HRI_DATASET_BIWI=biwi hri-workbench run 04`` switches without
editing the notebook); ``"synthetic"`` (or an empty value) keeps the synthetic analogue. A real
data set must be registered (:mod:`hri_workbench.data.registry`, ``hri-workbench data add``);
otherwise the error says how. The choice's :meth:`DataChoice.metrics` go into the notebook's
report (``dataset.json``), so every table of the run is traceable to the data it was computed on:
name, title, the sha256 of the files and when they were registered.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any

from .registry import Manifest, NotRegisteredError, Registry

__all__ = ["SYNTHETIC", "DataChoice", "choose", "env_variable"]

SYNTHETIC = "synthetic"


def env_variable(name: str) -> str:
    """``HRI_DATASET_<NAME>``: the environment variable that picks the data set for ``name``."""
    return f"HRI_DATASET_{name.upper()}"


@dataclass(frozen=True)
class DataChoice:
    """The data set a notebook runs on.

    Attributes
    ----------
    name : str
        ``"synthetic"`` or the real data set's manifest name.
    real : bool
    manifest : Manifest or None
        The real data set's manifest.
    registry : Registry or None
    source : str
        Where the choice came from (the notebook, the environment variable, or the default).
    """

    name: str
    real: bool
    manifest: Manifest | None = None
    registry: Registry | None = field(default=None, repr=False)
    source: str = "default"

    @property
    def title(self) -> str:
        """The data set's title, or "synthetic analogue of <title>"."""
        if self.real:
            return self.manifest.title
        return f"synthetic analogue of {self.manifest.title}" if self.manifest else SYNTHETIC

    def load(self, **kwargs) -> Any:
        """Call the manifest's loader on the registered files (real data sets only)."""
        if not self.real:
            raise ValueError("the synthetic analogue is built by the notebook, not loaded")
        return self.registry.load(self.name, **kwargs)

    def metrics(self) -> dict:
        """What the report records: name, title, and for a real set its files' sha256."""
        out = {"dataset": self.name, "title": self.title, "chosen_by": self.source}
        if self.real:
            record = self.registry.provenance(self.name)
            out.update(
                registered_at=record["registered_at"],
                tree_sha256=record["tree_sha256"],
                files={f["file"]: f["sha256"] for f in record["files"]},
                citation=self.manifest.citation,
            )
        return out

    def __str__(self) -> str:
        return f"data set: {self.title} ({self.name}; chosen by {self.source})"


def choose(name: str, dataset: str | None = None, *, registry: Registry | None = None):
    """The data set a notebook runs on (see the module's docstring).

    Parameters
    ----------
    name : str
        The real data set the notebook can use (its manifest name: ``"biwi"``, ``"lfw_net"``, …).
    dataset : str or None
        The notebook's ``DATASET``: ``"synthetic"``, ``name``, or None to read
        ``HRI_DATASET_<NAME>`` (default ``"synthetic"``).
    registry : Registry, optional
        Default: ``$HRI_DATA`` and ``data_manifests/``.

    Returns
    -------
    DataChoice

    Raises
    ------
    ValueError
        ``dataset`` (or the variable) is neither "synthetic" nor ``name``.
    NotRegisteredError
        A real data set was asked for and is not registered (the message says how to register it).
    """
    variable = env_variable(name)
    source = "the notebook's DATASET"
    if dataset is None:
        dataset = os.environ.get(variable, "").strip()
        source = f"${variable}" if dataset else "default"
    dataset = dataset or SYNTHETIC
    if dataset not in (SYNTHETIC, name):
        raise ValueError(
            f"data set {dataset!r} (from {source}) is neither {SYNTHETIC!r} nor {name!r}"
        )
    if dataset == SYNTHETIC:
        # the synthetic default needs no manifest (a package installed outside a checkout has
        # no data_manifests/ folder): the title is the manifest's when there is one
        try:
            reg = registry if registry is not None else Registry()
            manifest = reg.manifest(name)
        except (FileNotFoundError, KeyError):
            reg = manifest = None
        return DataChoice(SYNTHETIC, False, manifest, reg, source)
    reg = registry if registry is not None else Registry()
    manifest = reg.manifest(name)
    if not reg.is_registered(name):
        raise NotRegisteredError(reg._not_registered(name) + f" (asked for by {source})")
    return DataChoice(name, True, manifest, reg, source)
