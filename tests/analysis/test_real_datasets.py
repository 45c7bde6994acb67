"""Chapter 6 on the real data sets: the problems load a registered set when a run's config asks
for it (``dataset``), the run's key includes it, and the tables never pool real and synthetic
runs. The sets are tiny fixtures in each data set's on-disk format, registered under a temporary
$HRI_DATA (the real archives are not in CI)."""

from __future__ import annotations

import dataclasses
import os

import numpy as np
import pytest
from PIL import Image

import hri_workbench as hw
from hri_workbench.analysis import experiments as ex
from hri_workbench.analysis import runs, tables
from hri_workbench.analysis.problems import REAL_DATASETS, load_problem
from hri_workbench.data.registry import NotRegisteredError, Registry
from hri_workbench.study.grid import run_key

from .conftest import full_config

TINY = dataclasses.replace(hw.profile("ci").analysis, parse_rotation_step=12.0)

_CAL = "517.679 0 320\n0 517.679 240.5\n0 0 1\n\n0 0 0 0\n\n1 0 0\n0 1 0\n0 0 1\n\n0 0 0\n"


def _image(path, w, h, colour=(200, 40, 40)):
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.new("RGB", (w, h), colour).save(path)


def _biwi(root):
    """Five sequences of two frames, the head 1 m before the camera, yaw 0° and 20°."""
    for s in range(1, 6):
        folder = root / "hpdb" / f"{s:02d}"
        folder.mkdir(parents=True)
        (folder / "rgb.cal").write_text(_CAL)
        for f, yaw in ((3, 0.0), (4, 20.0)):
            _image(folder / f"frame_{f:05d}_rgb.png", 640, 480, (40 * s, 60, 30))
            c, n = np.cos(np.radians(yaw)), np.sin(np.radians(yaw))
            rows = f"{c} 0 {n}\n0 1 0\n{-n} 0 {c}\n"
            (folder / f"frame_{f:05d}_pose.txt").write_text(f"{rows}\n{10 * s} 0 1000\n")
    return root


def _lfw_net(root):
    """[166]'s two lists: four LFW people (training list), two NET faces (test list)."""
    pts = "100 110 150 110 125 135 105 160 145 160"
    train = []
    for person in ("Ann_A", "Bob_B", "Cy_C", "Di_D"):
        for k in (1, 2):
            _image(root / "lfw_5590" / f"{person}_{k:04d}.jpg", 250, 250)
            train.append(f"lfw_5590\\{person}_{k:04d}.jpg 80 170 90 180 {pts}")
    (root / "trainImageList.txt").write_text("\r\n".join(train) + "\r\n")
    for k in (1, 2):
        _image(root / "net_7876" / f"{k:04d}.jpg", 120, 100)
    net = "10 90 10 90 30 40 70 40 50 55 35 70 65 70"
    lines = [f"net_7876\\{k:04d}.jpg {net}\n" for k in (1, 2)]
    (root / "testImageList.txt").write_text("".join(lines))
    return root


def _parse(root):
    """Ramanan's 305 portrait images (tiny) and ``labels.mat``."""
    from scipy.io import savemat

    root.mkdir(parents=True)
    pts = np.random.default_rng(0).uniform([4, 4], [16, 26], (14, 305, 2)).transpose(0, 2, 1)
    savemat(root / "labels.mat", {"ptsAll": pts})
    for k in range(1, 306):
        _image(root / f"im{k:04d}.jpg", 20, 30)
    return root


WRITERS = {"biwi": _biwi, "lfw_net": _lfw_net, "parse": _parse}


@pytest.fixture(scope="module")
def registry_root(tmp_path_factory):
    """The three real sets of §6.2.2 registered as fixtures; tests point $HRI_DATA here."""
    root = tmp_path_factory.mktemp("hri_data")
    registry = Registry(root=root)
    for name, write in WRITERS.items():
        registry.add(name, write(tmp_path_factory.mktemp(name) / name))
    return root


@pytest.fixture
def real_data(registry_root, monkeypatch):
    monkeypatch.setenv("HRI_DATA", str(registry_root))
    return registry_root


@pytest.mark.parametrize("problem", ["biwi", "fld", "parse"])
def test_a_problem_loads_its_registered_real_set(problem, real_data):
    real = load_problem(problem, sizes=TINY, image_size=32, dataset=REAL_DATASETS[problem])
    synthetic = load_problem(problem, sizes=TINY, image_size=32)
    assert real.name == problem and real.output_dim == synthetic.output_dim
    assert real.image_size == 32 and real.test.images.dtype == np.uint8
    people = [set(getattr(real, p).identity) for p in ("train", "val", "test")]
    assert all(people) and not people[0] & people[1]  # the validation people are apart
    if problem != "fld":  # [166]'s partition is its own: a person may be in both of its lists
        assert not (people[0] | people[1]) & people[2]
    sizes = {p: len(getattr(real, p)) for p in ("train", "val", "test")}
    if problem == "biwi":  # 5 sequences × 2 frames, the angles read from the files
        assert sum(sizes.values()) == 10
        assert set(np.round(np.abs(real.test.targets[:, 1]))) <= {0.0, 20.0}
    elif problem == "fld":  # [166]'s lists: the training list split by person, the test list
        assert sizes["train"] + sizes["val"] == 8 and sizes["test"] == 2
        assert real.test.face_width is not None and (real.test.face_width > 0).all()
    else:  # the standard split: 100 (rotated for training) / 205
        assert sizes["test"] == 205 and len(set(real.train.identity) | people[1]) == 100
    assert not np.array_equal(real.test.images[:1], synthetic.test.images[:1])


def test_real_fld_errors_map_to_the_eps_5_space(real_data):
    wide = load_problem("fld", "eps-50", sizes=TINY, image_size=32, dataset="lfw_net")
    base = load_problem("fld", "eps-5", sizes=TINY, image_size=32, dataset="lfw_net")
    np.testing.assert_allclose(wide.test.common_scale, 2.0 / 1.1)
    np.testing.assert_allclose(base.test.common_scale, 1.0)


def test_a_real_set_must_be_registered_and_be_the_problems_own(tmp_path, monkeypatch):
    monkeypatch.setenv("HRI_DATA", str(tmp_path / "empty"))
    with pytest.raises(NotRegisteredError, match="hri-workbench data add lfw_net"):
        load_problem("fld", sizes=TINY, image_size=32, dataset="lfw_net")
    with pytest.raises(ValueError, match="data set of problem 'biwi'"):
        load_problem("biwi", sizes=TINY, image_size=32, dataset="lfw_net")
    with pytest.raises(ValueError, match="data set of problem 'parse'"):
        runs._checked({"problem": "parse", "network": "vgg16", "dataset": "biwi"})


def test_the_run_key_includes_the_data_set_and_synthetic_keys_are_unchanged():
    config = {"problem": "fld", "network": "vgg16"}
    grid = hw.study.Grid.from_configs(
        "two", run="analysis.deep_regression", configs=[config, {**config, "dataset": "lfw_net"}]
    )
    keys = [spec.key for spec in grid.runs]
    assert len(set(keys)) == 2
    assert len({spec.config_key for spec in grid.runs}) == 2
    # the key of a synthetic run, as the stores written before `dataset` existed hold it
    assert keys[0] == run_key("analysis.deep_regression", runs.RUN_VERSION, config, 0)
    assert keys[0] == "ca3babe923351bd1d6a8960214d77f5574c23c899d6dc19bc51b4258eebd42ff"
    ci = hw.study.load_grid("analysis-ci")
    assert ci.runs[0].key == "de5255f2d7b4428896c9c9e626e49a33a2354e69cacda5e2d790fb74fe2931c6"


def test_with_datasets_writes_the_set_into_the_grid_it_renames():
    grid = hw.study.load_grid("analysis-ci")
    assert ex.with_datasets(grid, None) is grid
    assert ex.with_datasets(grid, {"fld": "synthetic"}) is grid
    real = ex.with_datasets(grid, {"biwi": "biwi"})
    assert real.name == "analysis-ci@biwi=biwi" and real.seeds == grid.seeds
    for old, new in zip(grid.configs, real.configs, strict=True):
        assert new == ({**old, "dataset": "biwi"} if old["problem"] == "biwi" else old)
    assert not {s.key for s in real.runs if s.config["problem"] == "biwi"} & {
        s.key for s in grid.runs
    }
    with pytest.raises(ValueError, match="data set of problem 'fld'"):
        ex.with_datasets(grid, {"fld": "parse"})
    with pytest.raises(ValueError, match="problem"):
        ex.with_datasets(grid, {"lfw": "lfw_net"})


def test_prepare_loads_each_problem_on_each_of_its_data_sets(monkeypatch):
    grid = hw.study.Grid.from_configs(
        "mixed",
        run="analysis.deep_regression",
        configs=[
            {"problem": "fld", "network": "vgg16"},
            {"problem": "fld", "network": "vgg16", "dataset": "lfw_net"},
        ],
    )
    seen = []
    monkeypatch.setattr(ex, "pretrained_trunk", lambda *a: None)
    monkeypatch.setattr(ex, "load_problem", lambda p, **k: seen.append((p, k["dataset"])))
    ex.prepare(grid, progress=False)
    assert seen == [("fld", None), ("fld", "lfw_net")]


def test_a_real_sets_data_is_its_own_shared_step(monkeypatch):
    configs = [
        {"problem": "fld", "network": "vgg16"},
        {"problem": "fld", "network": "vgg16", "dataset": "lfw_net"},
    ]
    data = [(s.args, users) for s, users in runs.shared_steps(configs) if s.args[0] == "fld"]
    assert data == [(("fld", None, None), [0]), (("fld", None, None, "lfw_net"), [1])]
    seen = []
    monkeypatch.setattr(runs, "load_problem", lambda *a, **k: seen.append(k["dataset"]))
    runs._data_step("fld", None, "ci", "lfw_net")
    assert seen == ["lfw_net"]


def test_the_config_travels_to_the_run(real_data, monkeypatch, tiny_backbone):
    # what a study's worker runs: the run function with the stored config
    asked = []

    def problem(name, preprocessing=None, *, dataset=None, **_):
        asked.append(dataset)
        return load_problem(name, preprocessing, sizes=TINY, image_size=32, dataset=dataset)

    def trunk(network, sizes, resnet_epochs=None):
        return dataclasses.replace(tiny_backbone, arch=network), None

    monkeypatch.setattr(runs, "load_problem", problem)
    monkeypatch.setattr(runs, "pretrained_trunk", trunk)
    config = {"problem": "fld", "network": "vgg16", "epochs": 1, "dataset": "lfw_net"}
    out = runs.deep_regression(config, seed=0)
    assert asked == ["lfw_net"]
    assert (out.info["n_train"] + out.info["n_val"], out.info["n_test"]) == (8, 2)


def test_tables_read_one_data_set_per_problem(hand_made_store):
    hand_store = hand_made_store()
    base = full_config("vgg16", "fld")
    for seed in range(3):
        hand_store.add(base, seed, np.full(4, 1.0))
        hand_store.add({**base, "batch_norm": "none"}, seed, np.full(4, 2.0))
        hand_store.add({**base, "dataset": "lfw_net"}, seed, np.full(4, 5.0))
        hand_store.add({**base, "batch_norm": "none", "dataset": "lfw_net"}, seed, np.full(4, 7.0))
    spec = tables.FACTOR_TABLES["table_6_2"]
    synthetic = tables.compare_factor(hand_store, spec)
    real = tables.compare_factor(hand_store, spec, datasets={"fld": "lfw_net"})
    fld = synthetic[synthetic["network"] == "vgg16"]
    assert sorted(fld["median"]) == [1.0, 2.0] and set(fld["dataset"]) == {"synthetic"}
    fld = real[real["network"] == "vgg16"]
    assert sorted(fld["median"]) == [5.0, 7.0] and set(fld["dataset"]) == {"lfw_net"}
    assert (fld["runs"] == 3).all()
    # the table in the thesis's layout names the real set in its problem rows
    named = ex.name_datasets(tables.layout(real, spec), {"fld": "lfw_net"})
    assert "fld (lfw_net)" in named.index.get_level_values("problem")
    with pytest.raises(ValueError, match="data set of problem 'fld'"):
        tables.compare_factor(hand_store, spec, datasets={"fld": "biwi"})


PROBE_RUNS = """
import dataclasses
import os
import os

import hri_workbench as hw
from hri_workbench.analysis.problems import load_problem


@hw.study.register("probe.real_data", version="1")
def run(config, seed):
    sizes = dataclasses.replace(hw.profile("ci").analysis, fld_val_share=0.5)
    dataset = config.get("dataset")
    problem = load_problem(config["problem"], sizes=sizes, image_size=16, dataset=dataset)
    return hw.study.RunResult(
        metrics={"n_test": float(len(problem.test))}, info={"pid": os.getpid()}
    )
"""


def test_the_data_set_travels_to_the_studys_workers(real_data, tmp_path, monkeypatch):
    # through the engine's worker processes: the config carries the set, each gets its own key
    (tmp_path / "probe_runs.py").write_text(PROBE_RUNS)
    monkeypatch.syspath_prepend(tmp_path)
    monkeypatch.setenv("PYTHONPATH", f"{tmp_path}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    config = {"problem": "fld", "network": "vgg16"}
    grid = ex.with_datasets(
        hw.study.Grid.from_configs(
            "probe", run="probe.real_data", configs=[config], modules=["probe_runs"]
        ),
        {"fld": "lfw_net"},
    )
    synthetic = hw.study.Grid.from_configs(
        "probe", run="probe.real_data", configs=[config], modules=["probe_runs"]
    )
    store = hw.study.Store(tmp_path / "study.sqlite")
    for g in (synthetic, grid):
        summary = hw.study.run(g, store, workers=1, progress=False)
        assert (summary.ran, summary.failed) == (1, 0), summary
    results = store.results().set_index("key")
    assert len(results) == 2
    real_key, synthetic_key = grid.runs[0].key, synthetic.runs[0].key
    assert results.loc[real_key, "n_test"] == 2  # [166]'s test list of the fixture
    assert results.loc[synthetic_key, "n_test"] > 2
    assert store.finished([real_key])[real_key]["info"]["pid"] != os.getpid()
    store.close()
