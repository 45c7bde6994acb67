"""The data cell of each chapter notebook (tagged ``dataset``) switches to a registered real data
set: run here on its own with a fixture data set registered under a temporary $HRI_DATA (the
experiments themselves need the real data and do not run in CI)."""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest
from PIL import Image

import hri_workbench as hw
from hri_workbench.data.faces.dataset import HeadPoseData
from hri_workbench.data.registry import NotRegisteredError, Registry
from hri_workbench.paths import notebooks_root

_CAL = "517.679 0 320\n0 517.679 240.5\n0 0 1\n\n0 0 0 0\n\n1 0 0\n0 1 0\n0 0 1\n\n0 0 0\n"


def _write_biwi(root):
    folder = root / "hpdb" / "01"
    folder.mkdir(parents=True)
    (folder / "rgb.cal").write_text(_CAL)
    Image.new("RGB", (640, 480), (90, 60, 30)).save(folder / "frame_00003_rgb.png")
    (folder / "frame_00003_pose.txt").write_text("1 0 0\n0 1 0\n0 0 1\n\n0 0 1000\n")
    return root


#: notebook → (the real data set, the fixture writer, the names the cell reads, the one it sets)
CELLS = {
    "04_inverse_regression": ("biwi", _write_biwi, {"R": SimpleNamespace(image_size=16)}, "heads"),
}


def _data_cell(notebook: str) -> str:
    nb = json.loads((notebooks_root() / f"{notebook}.ipynb").read_text())
    cells = [c for c in nb["cells"] if "dataset" in c.get("metadata", {}).get("tags", [])]
    assert len(cells) == 1, f"{notebook}: expected one cell tagged 'dataset', found {len(cells)}"
    return "".join(cells[0]["source"])


@pytest.mark.parametrize("notebook", list(CELLS))
def test_data_cell_switches_to_the_registered_set(notebook, tmp_path, monkeypatch):
    name, write, names, target = CELLS[notebook]
    monkeypatch.setenv("HRI_DATA", str(tmp_path / "registry"))
    hw.reports.set_notebook(notebook)
    source = _data_cell(notebook)
    synthetic = ["a synthetic set"]

    # default: the synthetic analogue stays
    monkeypatch.delenv(f"HRI_DATASET_{name.upper()}", raising=False)
    scope = {"hw": hw, **names, target: synthetic}
    exec(source, scope)
    assert scope[target] is synthetic and not scope["data_choice"].real

    # asked for but not registered: the error says how to register it
    monkeypatch.setenv(f"HRI_DATASET_{name.upper()}", name)
    with pytest.raises(NotRegisteredError, match=f"hri-workbench data add {name}"):
        exec(source, {"hw": hw, **names, target: synthetic})

    # registered: the cell loads it, and the report names it
    Registry().add(name, write(tmp_path / "fixture"))
    scope = {"hw": hw, **names, target: synthetic}
    exec(source, scope)
    data = scope[target]
    assert isinstance(data, HeadPoseData) and len(data) == 1 and data.image_size == 16
    assert np.isfinite(data.pose).all()
    saved = json.loads((hw.reports.notebook_dir() / "dataset.json").read_text())
    assert saved["metrics"]["dataset"] == name and saved["metrics"]["tree_sha256"]
