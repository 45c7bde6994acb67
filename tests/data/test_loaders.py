"""The real-data loaders on small fixtures written here in each data set's on-disk format: what
they return, and their errors on a malformed line, a missing file and a wrong layout."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from hri_workbench.data import biwi, cacd, collective_activity_b, fld, lfw_net, mcgill, parse
from hri_workbench.data._real import DataFormatError
from hri_workbench.data.bodies.dataset import BodyPoseData
from hri_workbench.data.faces.dataset import HeadPoseData


def _image(path, w=80, h=60, colour=(200, 40, 40)):
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.new("RGB", (w, h), colour).save(path)
    return path


# -- Biwi ------------------------------------------------------------------------------------

_K = "517.679 0 320\n0 517.679 240.5\n0 0 1\n\n0 0 0 0\n\n1 0 0\n0 1 0\n0 0 1\n\n0 0 0\n"


def _biwi(root, matrix=None, centre=(0.0, 0.0, 1000.0)):
    matrix = np.eye(3) if matrix is None else matrix
    for seq in ("01", "02"):
        folder = root / "hpdb" / seq
        folder.mkdir(parents=True)
        (folder / "rgb.cal").write_text(_K)
        for frame in ("00003", "00004"):
            image = Image.new("RGB", (640, 480), (200, 40, 40))
            image.paste((255, 255, 255), (300, 220, 340, 260))  # the head at pixel (320, 240.5)
            image.save(folder / f"frame_{frame}_rgb.png")
            rows = "\n".join(" ".join(f"{v:.6f}" for v in r) for r in matrix)
            (folder / f"frame_{frame}_pose.txt").write_text(
                f"{rows} \n\n{' '.join(map(str, centre))} \n"
            )
    return root


def test_biwi_loads_head_pose_data(tmp_path):
    yaw = np.radians(30.0)  # a rotation about the vertical axis
    matrix = np.array([[np.cos(yaw), 0, np.sin(yaw)], [0, 1, 0], [-np.sin(yaw), 0, np.cos(yaw)]])
    data = biwi.load(_biwi(tmp_path, matrix.T), image_size=16)
    assert isinstance(data, HeadPoseData) and len(data) == 4
    assert data.images.shape == (4, 16, 16, 3)
    # the crop is centred on the projected head centre: white in the middle, red at the corners
    assert data.images[0, 8, 8].tolist() == [255, 255, 255]
    assert data.images[0, 0, 0].tolist() == [200, 40, 40]
    np.testing.assert_allclose(np.abs(data.pose[0]), [0, 30, 0], atol=1e-4)
    assert data.identity.tolist() == [1, 1, 2, 2]
    train, test = biwi.split(data, [2])
    assert train.tolist() == [0, 1] and test.tolist() == [2, 3]
    assert len(biwi.load(tmp_path / "hpdb", image_size=8, sequences=[1], limit=1)) == 1
    wide = biwi.load(tmp_path, image_size=16, window=2.0, sequences=[1])
    np.testing.assert_allclose(wide.bbox[0], [4, 4, 12, 12])  # the head: the central half


def test_biwi_errors(tmp_path):
    root = _biwi(tmp_path)
    pose = root / "hpdb" / "01" / "frame_00003_pose.txt"
    pose.write_text("1 0 0\n0 1 x\n0 0 1\n\n0 0 1000\n")
    with pytest.raises(DataFormatError, match=r"frame_00003_pose\.txt:2: .*'x' is not a number"):
        biwi.load(root, image_size=8)
    pose.write_text("1 0 0\n0 1 0\n\n0 0 1000\n")
    with pytest.raises(DataFormatError, match=r"frame_00003_pose\.txt: expected 4 lines"):
        biwi.load(root, image_size=8)
    pose.write_text("1 0 0\n0 1 0\n0 0 1\n\n0 0 1000\n")
    (root / "hpdb" / "01" / "frame_00004_rgb.png").unlink()
    with pytest.raises(FileNotFoundError, match=r"Biwi RGB frame is missing: looked for .*00004"):
        biwi.load(root, image_size=8)
    (root / "hpdb" / "02" / "rgb.cal").unlink()
    with pytest.raises(FileNotFoundError, match=r"rgb\.cal"):
        biwi.load(root, sequences=[2], image_size=8)
    with pytest.raises(FileNotFoundError, match="no sequence folder"):
        biwi.load(tmp_path / "hpdb" / "01")  # one level too deep: a wrong layout


# -- LFW + NET -------------------------------------------------------------------------------


def _lfw(root):
    _image(root / "lfw_5590" / "Aaron_Eckhart_0001.jpg", 250, 250)
    _image(root / "lfw_5590" / "Aaron_Eckhart_0002.jpg", 250, 250)
    _image(root / "net_7876" / "0001.jpg", 120, 100)
    pts = "100.0 110.0 150.0 110.0 125.0 135.0 105.0 160.0 145.0 160.0"
    (root / "trainImageList.txt").write_text(
        f"lfw_5590\\Aaron_Eckhart_0001.jpg 80 170 90 180 {pts}\r\n"
        f"lfw_5590\\Aaron_Eckhart_0002.jpg 80 170 90 180 {pts}\r\n"
    )
    (root / "testImageList.txt").write_text(
        "net_7876\\0001.jpg 10 90 10 90 30 40 70 40 50 55 35 70 65 70\n"
    )
    return root


def test_lfw_net_loads_crops(tmp_path):
    root = _lfw(tmp_path / "train")
    data = lfw_net.load(tmp_path, part="train", image_size=32, margin=0.0)
    assert isinstance(data, HeadPoseData) and len(data) == 2
    assert data.identity.tolist() == [0, 0]  # the same LFW person
    # the box 80..170 × 90..180 becomes the whole 32-pixel crop
    np.testing.assert_allclose(data.bbox[0], [0, 0, 32, 32], atol=1e-4)
    np.testing.assert_allclose(data.landmarks[0, 0], [(100 - 80) * 32 / 90, (110 - 90) * 32 / 90])
    assert data.visible.all() and np.isnan(data.pose).all()
    assert len(lfw_net.load(root, part="all", image_size=8)) == 3


def test_lfw_net_errors(tmp_path):
    root = _lfw(tmp_path)
    (root / "testImageList.txt").write_text("net_7876\\0001.jpg 10 90 10 90 30 40\n")
    with pytest.raises(DataFormatError, match=r"testImageList\.txt:1: expected 15 fields"):
        lfw_net.load(root, part="test")
    (root / "testImageList.txt").write_text("net_7876\\0002.jpg 10 90 10 90" + " 1" * 10 + "\n")
    with pytest.raises(FileNotFoundError, match=r"image is missing: looked for .*0002\.jpg"):
        lfw_net.load(root, part="test")
    (root / "trainImageList.txt").unlink()
    with pytest.raises(FileNotFoundError, match=r"trainImageList\.txt is missing \(looked for"):
        lfw_net.load(root)


# -- DeepFashion FLD -------------------------------------------------------------------------


def _fld(root, extra_line=""):
    for i in (1, 2, 3):
        _image(root / "img" / "Tee" / f"img_0000000{i}.jpg", 300, 200)
    marks = [
        "img/Tee/img_00000001.jpg 1 0 0 10 20 0 30 20 1 40 50 0 60 50 2 0 0 0 90 90",
        "img/Tee/img_00000002.jpg 2 1 0 10 20 0 30 20 0 40 50 0 60 50 0 0 0 0 0 0 0 0 0 0 0 0",
        "img/Tee/img_00000003.jpg 1 0 0 11 21 0 31 21 0 41 51 0 61 51 0 71 71 0 91 91",
    ]
    (root / "Anno").mkdir(parents=True)
    header = "image_name clothes_type variation_type landmark_visibility_1 ..."
    (root / "Anno" / "list_landmarks.txt").write_text(
        "\n".join([str(len(marks)), header, *marks, extra_line]) + "\n"
    )
    (root / "Eval").mkdir()
    parts = ["img/Tee/img_00000001.jpg train", "img/Tee/img_00000002.jpg val"]
    parts.append("img/Tee/img_00000003.jpg test")
    (root / "Eval" / "list_eval_partition.txt").write_text(
        "\n".join(["3", "image_name evaluation_status", *parts]) + "\n"
    )
    return root


def test_fld_subsets(tmp_path):
    root = _fld(tmp_path)
    upper = fld.load(root, "upper", image_size=30)
    assert isinstance(upper, fld.FashionLandmarkData) and len(upper) == 2
    assert upper.landmarks.shape == (2, 6, 2) and upper.part.tolist() == ["train", "test"]
    assert upper.visibility[0].tolist() == [0, 0, 1, 0, 2, 0]
    # a 300 × 200 image centred in a 300-pixel square, resized to 30: y shifts by 50 first
    np.testing.assert_allclose(upper.landmarks[0, 0], [1.0, 7.0])
    lower = fld.load(root, "lower", image_size=30)
    assert lower.landmarks.shape == (1, 4, 2) and lower.part.tolist() == ["val"]


def test_fld_errors(tmp_path):
    root = _fld(tmp_path / "a", extra_line="img/Tee/img_00000001.jpg 2 0 0 1")
    with pytest.raises(DataFormatError, match=r"list_landmarks\.txt:6: expected image_name"):
        fld.load(root)
    root = _fld(tmp_path / "b", extra_line="img/Tee/img_00000001.jpg 7 0")
    with pytest.raises(DataFormatError, match=r"list_landmarks\.txt:6: unknown clothes_type"):
        fld.load(root)
    root = _fld(tmp_path / "c")
    (root / "Eval" / "list_eval_partition.txt").unlink()
    with pytest.raises(FileNotFoundError, match=r"FLD partition .* is missing: looked for"):
        fld.load(root)
    with pytest.raises(FileNotFoundError, match=r"list_landmarks\.txt is missing"):
        fld.load(root / "img")


# -- CACD ------------------------------------------------------------------------------------


def _cacd(root):
    for name in (
        "14_Aaron_Johnson_0001.jpg",
        "15_Aaron_Johnson_0002.jpg",
        "53_Emma_Stone_0001.jpg",
    ):
        _image(root / "CACD2000" / name, 50, 50)
    return root


def test_cacd_ages_from_names(tmp_path):
    root = _cacd(tmp_path)
    split = tmp_path / "split.txt"
    split.write_text("Aaron_Johnson train\nEmma_Stone test\n")
    data = cacd.load(root, image_size=8, split_file=split)
    assert isinstance(data, cacd.AgeData)
    assert data.age.tolist() == [14, 15, 53] and data.identity.tolist() == [0, 0, 1]
    assert data.part.tolist() == ["train", "train", "test"]


def test_cacd_errors(tmp_path):
    root = _cacd(tmp_path)
    split = tmp_path / "split.txt"
    split.write_text("Aaron_Johnson train\nEmma_Stone exam\n")
    with pytest.raises(DataFormatError, match=r"split\.txt:2: expected"):
        cacd.load(root, split_file=split)
    _image(root / "CACD2000" / "Emma_Stone.jpg")
    with pytest.raises(DataFormatError, match=r"Emma_Stone\.jpg: not a CACD file name"):
        cacd.load(root)
    with pytest.raises(FileNotFoundError, match="CACD2000 is missing"):
        cacd.load(root / "CACD2000")


# -- McGill ----------------------------------------------------------------------------------


def _mcgill(root):
    for video in ("video01", "video02"):
        for i in (1, 2):
            _image(root / video / f"{i:05d}.png", 64, 48)
        (root / video / "yaw.txt").write_text("00001.png -45.5\n00002.png 10\n")
    return root


def test_mcgill_yaw(tmp_path):
    data = mcgill.load(_mcgill(tmp_path), image_size=8)
    assert isinstance(data, HeadPoseData) and len(data) == 4
    assert data.pose[:, 1].tolist() == [-45.5, 10, -45.5, 10]
    assert np.isnan(data.pose[:, [0, 2]]).all() and data.identity.tolist() == [0, 0, 1, 1]


def test_mcgill_errors(tmp_path):
    root = _mcgill(tmp_path)
    (root / "video02" / "yaw.txt").write_text("00001.png 10\n00002.png 120\n")
    with pytest.raises(DataFormatError, match=r"video02/yaw\.txt:2: yaw 120\.0 outside"):
        mcgill.load(root)
    (root / "video02" / "yaw.txt").write_text("00001.png 10\n00003.png 12\n")
    with pytest.raises(FileNotFoundError, match=r"McGill frame .* looked for .*00003\.png"):
        mcgill.load(root)
    with pytest.raises(FileNotFoundError, match=r"no video folder with a yaw\.txt"):
        mcgill.load(root / "video01")


# -- Parse -----------------------------------------------------------------------------------


def _parse(root, n=305):
    from scipy.io import savemat

    root.mkdir(parents=True)
    rng = np.random.default_rng(0)
    pts = rng.uniform(0, 40, (14, 2, n))
    savemat(root / "labels.mat", {"ptsAll": pts})
    for k in range(1, n + 1):
        _image(root / f"im{k:04d}.jpg", 40, 40)
    return root, pts


def test_parse_standard_split(tmp_path):
    root, pts = _parse(tmp_path / "PARSE")
    train = parse.load(tmp_path, "train", image_size=20)
    test = parse.load(root, "test", image_size=20)
    assert isinstance(train, BodyPoseData) and (len(train), len(test)) == (100, 205)
    np.testing.assert_allclose(test.joints[0], pts[:, :, 100] / 2, rtol=1e-5)
    assert test.identity[0] == 101


def test_parse_errors(tmp_path):
    from scipy.io import savemat

    root, _ = _parse(tmp_path / "p")
    (root / "im0150.jpg").unlink()
    with pytest.raises(FileNotFoundError, match=r"Parse image 150 is missing: looked for"):
        parse.load(root, "test")
    savemat(root / "labels.mat", {"ptsAll": np.zeros((14, 3, 305))})
    with pytest.raises(DataFormatError, match=r"labels\.mat: ptsAll must be \(14, 2, N\)"):
        parse.load(root)
    savemat(root / "labels.mat", {"joints": np.zeros((14, 2, 305))})
    with pytest.raises(DataFormatError, match=r"no variable 'ptsAll'"):
        parse.load(root)
    with pytest.raises(FileNotFoundError, match=r"labels\.mat is missing \(looked for"):
        parse.load(tmp_path)  # the folder above: a wrong layout


# -- Collective Activity, dataset B ----------------------------------------------------------


def test_collective_activity_b(tmp_path):
    seq = tmp_path / "dataset_B" / "seq02"
    seq.mkdir(parents=True)
    (seq / "annotations.txt").write_text("1\t10\t20\t30\t60\t4\t3\n4 12 20 30 60 4 3\n")
    (tmp_path / "dataset_B" / "seq01").mkdir()
    (tmp_path / "dataset_B" / "seq01" / "annotations.txt").write_text("1 0 0 5 5 1 8\n")
    out = collective_activity_b.load(tmp_path)
    assert list(out) == ["seq01", "seq02"]
    assert out["seq02"]["action"].tolist() == ["walking together"] * 2
    assert out["seq01"]["pose"].tolist() == ["back-right"]
    (seq / "annotations.txt").write_text("1 10 20 30 60 9 3\n")
    with pytest.raises(DataFormatError, match=r"seq02/annotations\.txt:1: unknown activity"):
        collective_activity_b.load(tmp_path)
    (seq / "annotations.txt").unlink()
    with pytest.raises(FileNotFoundError, match=r"looked for .*seq02/annotations\.txt"):
        collective_activity_b.load(tmp_path)
