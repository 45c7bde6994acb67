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


def _write_lfw_net(root):
    """[166]'s two lists: two LFW people (training list), one NET face (test list)."""
    pts = "100 110 150 110 125 135 105 160 145 160"
    train = []
    for person in ("Ann_A", "Bob_B"):
        for k in (1, 2):
            (root / "lfw_5590").mkdir(parents=True, exist_ok=True)
            Image.new("RGB", (250, 250), (90, 60, 30)).save(
                root / "lfw_5590" / f"{person}_{k:04d}.jpg"
            )
            train.append(f"lfw_5590\\{person}_{k:04d}.jpg 80 170 90 180 {pts}")
    (root / "trainImageList.txt").write_text("\n".join(train) + "\n")
    (root / "net_7876").mkdir()
    Image.new("RGB", (120, 100), (30, 60, 90)).save(root / "net_7876" / "0001.jpg")
    (root / "testImageList.txt").write_text(
        "net_7876\\0001.jpg 10 90 10 90 30 40 70 40 50 55 35 70 65 70\n"
    )
    return root


def test_notebook_06_data_cell_sends_the_registered_set_to_the_problems(tmp_path, monkeypatch):
    import dataclasses

    import hri_workbench.analysis as c6

    notebook = "06_deep_regression_study"
    monkeypatch.setenv("HRI_DATA", str(tmp_path / "registry"))
    for name in ("BIWI", "LFW_NET", "PARSE"):
        monkeypatch.delenv(f"HRI_DATASET_{name}", raising=False)
    hw.reports.set_notebook(notebook)
    source = _data_cell(notebook)

    # default: every problem synthetic, nothing for the runs' configs
    scope = {"hw": hw, "c6": c6}
    exec(source, scope)
    assert scope["datasets"] == {}

    # asked for but not registered: the error says how to register it
    monkeypatch.setenv("HRI_DATASET_LFW_NET", "lfw_net")
    with pytest.raises(NotRegisteredError, match="hri-workbench data add lfw_net"):
        exec(source, {"hw": hw, "c6": c6})

    # registered: the FLD problem runs on it (what the study's runs load), the report names it
    Registry().add("lfw_net", _write_lfw_net(tmp_path / "fixture"))
    scope = {"hw": hw, "c6": c6}
    exec(source, scope)
    assert scope["datasets"] == {"fld": "lfw_net"}
    sizes = dataclasses.replace(hw.profile("ci").analysis, fld_val_share=0.5)
    problem = c6.load_problem("fld", sizes=sizes, image_size=16, dataset=scope["datasets"]["fld"])
    assert (len(problem.train) + len(problem.val), len(problem.test)) == (4, 1)
    grid = c6.experiments.with_datasets(hw.study.load_grid("analysis-ci"), scope["datasets"])
    assert {c.get("dataset") for c in grid.configs if c["problem"] == "fld"} <= {"lfw_net"}
    saved = json.loads((hw.reports.notebook_dir() / "dataset.json").read_text())["metrics"]
    assert saved["fld"]["dataset"] == "lfw_net" and saved["fld"]["tree_sha256"]
    assert saved["biwi"]["dataset"] == "synthetic"


def _write_collective_activity(root):
    folder = root / "ActivityDataset" / "seq01"
    folder.mkdir(parents=True)
    Image.new("RGB", (72, 48)).save(folder / "frame0001.jpg")
    (folder / "annotations.txt").write_text("1\t10\t10\t20\t30\t2\t3\n1\t40\t10\t20\t30\t3\t1\n")
    return root


def test_notebook_02_data_cell_refuses_real_video_naming_what_is_missing(tmp_path, monkeypatch):
    from hri_workbench.activity import experiments as c2

    notebook = "02_group_activity"
    monkeypatch.setenv("HRI_DATA", str(tmp_path / "registry"))
    for name in ("COLLECTIVE_ACTIVITY", "COLLECTIVE_ACTIVITY_B"):
        monkeypatch.delenv(f"HRI_DATASET_{name}", raising=False)
    hw.reports.set_notebook(notebook)
    source = _data_cell(notebook)

    exec(source, {"hw": hw, "c2": c2})  # default: the synthetic videos, no error
    saved = json.loads((hw.reports.notebook_dir() / "dataset.json").read_text())["metrics"]
    assert saved["A"]["dataset"] == saved["B"]["dataset"] == "synthetic"

    monkeypatch.setenv("HRI_DATASET_COLLECTIVE_ACTIVITY", "collective_activity")
    with pytest.raises(NotRegisteredError, match="hri-workbench data add collective_activity"):
        exec(source, {"hw": hw, "c2": c2})

    # registered: it reads, and the cell stops saying what Table 2.1 lacks (no silent fallback)
    Registry().add("collective_activity", _write_collective_activity(tmp_path / "fixture"))
    with pytest.raises(c2.RealDataNotSupported) as error:
        exec(source, {"hw": hw, "c2": c2})
    message = str(error.value)
    assert "collective_activity (set A: 1 sequences, 2 boxes)" in message
    assert (
        "tracked" in message
        and "ground" in message
        and "$HRI_DATASET_COLLECTIVE_ACTIVITY" in message
    )


def _write_avdiar(root):
    """Two training and one test sequence in AVDIAR's own files (face_bb.txt, speakers.rttm).

    Written by test_avdiar's writer of the real layout, 3 s at 25 fps each (14 decisions), two
    persons, person 2 speaking for the first second; ``splits.json`` names the split.
    """
    from .test_avdiar import _real_layout

    names = ["Seq01-2P-S0M1", "Seq02-2P-S1M0", "Seq03-2P-S0M0"]
    faces = [f"{t},1,{300 + 4 * t},400,80,100" for t in range(75)]
    faces += [f"{t},2,1500,300,60,80" for t in range(75)]
    for name in names:
        _real_layout(
            root,
            name=name,
            face_lines=faces,
            rttm=f"SPEAKER {name} 1 0.00 1.00 <NA> <NA> speaker2 <NA>\n",
        )
    (root / "splits.json").write_text(json.dumps({"train": names[:2], "test": names[2:]}))
    return root


def test_notebook_03_data_cell_plays_and_trains_on_the_registered_avdiar(tmp_path, monkeypatch):
    import dataclasses

    from hri_workbench.gaze import avdiar_column as avd
    from hri_workbench.gaze import experiments as c3

    notebook = "03_gaze_control"
    monkeypatch.setenv("HRI_DATA", str(tmp_path / "registry"))
    monkeypatch.delenv("HRI_DATASET_AVDIAR", raising=False)
    hw.reports.set_notebook(notebook)
    source = _data_cell(notebook)

    # default: the synthetic analogue, nothing passed on
    scope = {"hw": hw}
    exec(source, scope)
    assert scope["avdiar_set"] is None and not scope["data_choice"].real
    saved = json.loads((hw.reports.notebook_dir() / "dataset.json").read_text())["metrics"]
    assert saved["dataset"] == "synthetic"

    # asked for but not registered: the error says how to register it
    monkeypatch.setenv("HRI_DATASET_AVDIAR", "avdiar")
    with pytest.raises(NotRegisteredError, match="hri-workbench data add avdiar"):
        exec(source, {"hw": hw})

    # registered: the cell picks it, the report names it, the recorded env plays its sequences
    Registry().add("avdiar", _write_avdiar(tmp_path / "fixture"))
    scope = {"hw": hw}
    exec(source, scope)
    assert scope["avdiar_set"] == "avdiar"
    saved = json.loads((hw.reports.notebook_dir() / "dataset.json").read_text())["metrics"]
    assert saved["dataset"] == "avdiar" and saved["tree_sha256"]
    sizes = dataclasses.replace(
        hw.profile("ci").gaze,
        avdiar_train_steps=48,
        learning_starts=16,
        n_envs=2,
        avdiar_runs=1,
    )
    test = c3.make_env("face", None, 0, sizes, env="recorded", split="test", dataset="avdiar")
    assert test.n_streams == test.num_envs == 2  # the fixture's one test sequence and its flip
    assert [s.name for s in test.sequences] == ["Seq03-2P-S0M0"] * 2
    train = c3.make_env("face", None, 0, sizes, env="recorded", dataset=scope["avdiar_set"])
    assert train.n_streams == 4 and {s.n_frames for s in train.sequences} == {75}

    # one short training through the AVDIAR column, in a worker process: its rows name the set
    monkeypatch.setenv("HRI_JOBS", "2")
    table, runs = avd.run_table_3_4(
        sizes, nets=("LFNet",), progress=False, dataset=scope["avdiar_set"]
    )
    assert len(table) == 2 and set(table["dataset"]) == {"avdiar"}
    (run,) = runs.get(net="LFNet", reward="face", **avd.row("avdiar"))
    assert run.info["dataset"] == "avdiar"
    assert len(run.episodes) == 2 * 3  # the fixture's test sequence and its flip, 3 passes
    assert runs.get(net="LFNet", reward="face", env="recorded") == []  # not the synthetic key
    assert "this run (greedy, avdiar)" in avd.table_3_4(table).columns.get_level_values(0)


def _write_mcgill(root):
    """Two videos of two annotated frames each (the layout ``hw.data.mcgill`` reads)."""
    for video in ("video01", "video02"):
        (root / video).mkdir(parents=True)
        for i in (1, 2):
            Image.new("RGB", (64, 48), (90, 60, 30)).save(root / video / f"{i:05d}.png")
        (root / video / "yaw.txt").write_text("00001.png -45.5\n00002.png 10\n")
    return root


def _write_fld(root):
    """FLD's landmark list and official partition: three upper-body, one lower, one full image."""
    marks = {
        "img/Tee/img_00000001.jpg": "1 0 0 10 20 0 30 20 1 40 50 0 60 50 2 0 0 0 90 90",
        "img/Tee/img_00000002.jpg": "1 0 0 11 21 0 31 21 0 41 51 0 61 51 0 71 71 0 91 91",
        "img/Tee/img_00000003.jpg": "1 0 0 12 22 0 32 22 0 42 52 0 62 52 0 72 72 0 92 92",
        "img/Jeans/img_00000004.jpg": "2 0 0 10 20 0 30 20 0 40 50 0 60 50",
        "img/Dress/img_00000005.jpg": "3 0" + " 0 20 20" * 8,
    }
    parts = ["train", "val", "test", "train", "test"]
    for name in marks:
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        Image.new("RGB", (300, 200), (200, 40, 40)).save(root / name)
    (root / "Anno").mkdir()
    lines = [f"{name} {m}" for name, m in marks.items()]
    (root / "Anno" / "list_landmarks.txt").write_text(
        "\n".join([str(len(lines)), "image_name clothes_type variation_type ...", *lines]) + "\n"
    )
    (root / "Eval").mkdir()
    lines = [f"{name} {p}" for name, p in zip(marks, parts, strict=True)]
    (root / "Eval" / "list_eval_partition.txt").write_text(
        "\n".join([str(len(lines)), "image_name evaluation_status", *lines]) + "\n"
    )
    return root


def _write_cacd(root):
    """Three CACD images of two celebrities (the age and the name are in the file name)."""
    (root / "CACD2000").mkdir(parents=True)
    for name in (
        "14_Aaron_Johnson_0001.jpg",
        "15_Aaron_Johnson_0002.jpg",
        "53_Emma_Stone_0001.jpg",
    ):
        Image.new("RGB", (50, 50), (90, 60, 30)).save(root / "CACD2000" / name)
    return root


#: notebook 05's real data sets and their fixture writers
CHAPTER_5 = {
    "lfw_net": _write_lfw_net,
    "mcgill": _write_mcgill,
    "fld": _write_fld,
    "cacd": _write_cacd,
}


def test_notebook_05_data_cell_gives_each_experiment_its_registered_set(tmp_path, monkeypatch):
    import hri_workbench.robust as c5
    from hri_workbench.data.cacd import AgeData
    from hri_workbench.data.fld import FashionLandmarkData

    notebook = "05_deepgum"
    monkeypatch.setenv("HRI_DATA", str(tmp_path / "registry"))
    for name in CHAPTER_5:
        monkeypatch.delenv(f"HRI_DATASET_{name.upper()}", raising=False)
    hw.reports.set_notebook(notebook)
    source = _data_cell(notebook)
    assert set(c5.datasets.REAL_DATASETS.values()) == set(CHAPTER_5)

    # default: every experiment on its synthetic analogue
    scope = {"hw": hw, "c5": c5}
    exec(source, scope)
    assert set(scope["choices"]) == set(CHAPTER_5)
    assert not any(choice.real for choice in scope["choices"].values())
    saved = json.loads((hw.reports.notebook_dir() / "dataset.json").read_text())["metrics"]
    assert {saved[name]["dataset"] for name in CHAPTER_5} == {"synthetic"}

    # asked for but not registered: the error says how to register it
    for name in CHAPTER_5:
        monkeypatch.setenv(f"HRI_DATASET_{name.upper()}", name)
        with pytest.raises(NotRegisteredError, match=f"hri-workbench data add {name}"):
            exec(source, {"hw": hw, "c5": c5})
        monkeypatch.delenv(f"HRI_DATASET_{name.upper()}")

    # registered: the cell chooses them, the report names them
    for name, write in CHAPTER_5.items():
        Registry().add(name, write(tmp_path / name))
        monkeypatch.setenv(f"HRI_DATASET_{name.upper()}", name)
    scope = {"hw": hw, "c5": c5}
    exec(source, scope)
    saved = json.loads((hw.reports.notebook_dir() / "dataset.json").read_text())["metrics"]
    for name in CHAPTER_5:
        assert scope["choices"][name].real
        assert saved[name]["dataset"] == name and saved[name]["tree_sha256"]

    # the notebook's data lines (the experiment cells' `= c5.datasets.` lines) load the objects
    # each experiment takes
    nb = json.loads((notebooks_root() / f"{notebook}.ipynb").read_text())
    lines = [
        line
        for cell in nb["cells"]
        if cell["cell_type"] == "code"
        for line in "".join(cell["source"]).splitlines()
        if " = c5.datasets." in line
    ]
    assert len(lines) == 4, lines
    scope.update(R=SimpleNamespace(image_size=16), S=hw.profile("ci").robust)
    for line in lines:
        exec(line, scope)
    faces = scope["faces"]
    assert isinstance(faces, c5.datasets.LandmarkFaces) and len(faces) == 5
    assert faces.landmarks.shape == (5, 5, 2) and faces.image_size == 16
    assert faces.part.tolist() == ["train"] * 4 + ["test"]
    train, val, test = c5.figure_5_8_split(faces)
    assert (len(train) + len(val), len(test)) == (4, 1)
    heads = scope["yaw_heads"]
    assert isinstance(heads, c5.datasets.YawHeads) and len(heads) == 4
    assert heads.pose[:, 1].tolist() == [-45.5, 10, -45.5, 10]
    assert heads.identity.tolist() == [0, 0, 1, 1]  # the video
    bodies = scope["bodies"]
    assert list(bodies) == list(c5.experiments.FASHION_SUBSETS)
    assert all(isinstance(b, FashionLandmarkData) for b in bodies.values())
    assert bodies["upper"].landmarks.shape == (3, 6, 2)
    assert bodies["upper"].part.tolist() == ["train", "val", "test"]
    assert (len(bodies["lower"]), len(bodies["full"])) == (1, 1)
    assert bodies["full"].landmarks.shape == (1, 8, 2)
    aged, ages = scope["aged"], scope["ages"]
    assert isinstance(aged, AgeData) and aged.image_size == 16
    assert ages.tolist() == [14, 15, 53] and aged.identity.tolist() == [0, 0, 1]
    assert {c5.datasets.real_dataset(x) for x in (faces, heads, bodies, aged)} == set(CHAPTER_5)
