"""AVDIAR's layout and loader, and the synthetic analogue (hri_workbench.data.avdiar)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hri_workbench.data import avdiar
from hri_workbench.data.avdiar_synth import make_synthetic


def _real_layout(root, name="Seq01-2P-S0M1", face_lines=None, rttm=None):
    """A tiny sequence in AVDIAR's own files only (face_bb.txt, speakers.rttm), 1920 × 1080."""
    gt = root / name / "GroundTruth"
    gt.mkdir(parents=True)
    lines = face_lines or [
        "0,1,100,200,80,100",
        "0,2,1500,300,60,80",
        "1,1,104,200,80,100",
        "3,2,1510,300,60,80",
    ]
    (gt / "face_bb.txt").write_text("\n".join(lines) + "\n")
    (gt / "speakers.rttm").write_text(
        rttm
        or "SPKR-INFO Seq01 1 <NA> <NA> <NA> unknown speaker1 <NA>\n"
        "SPEAKER Seq01 1 0.00 0.08 <NA> <NA> speaker2 <NA>\n"
    )
    return root


def test_reads_avdiars_own_files_rescaled_to_the_downsampled_frames(tmp_path):
    _real_layout(tmp_path)
    (seq,) = avdiar.load(tmp_path, "train")
    assert seq.name == "Seq01-2P-S0M1" and (seq.width, seq.height) == avdiar.SIZE
    assert seq.n_frames == 4 and seq.n_persons == 2
    sx, sy = 1024 / 1920, 640 / 1080
    np.testing.assert_allclose(seq.faces[0, 0], [100 * sx, 200 * sy, 80 * sx, 100 * sy], rtol=1e-5)
    assert np.isnan(seq.faces[1, 1]).all() and np.isnan(seq.faces[2]).all()
    # no poses.csv: the face landmarks inside the boxes, no limbs
    assert seq.detected[0, 0, [0, 14, 15, 16, 17]].all() and not seq.detected[0, 0, 1:14].any()
    # speech of person 2 over frames 0-1 (0.08 s at 25 fps), heard at their face (oracle)
    np.testing.assert_array_equal(seq.speaking[:, 1], [True, True, False, False])
    assert not seq.speaking[:, 0].any()
    centre = seq.faces[0, 1, :2] + seq.faces[0, 1, 2:] / 2
    np.testing.assert_allclose(np.nanmax(seq.sources[0], axis=0), centre, rtol=1e-5)
    assert np.isnan(seq.sources[2]).all()


def test_flip_mirrors_x_and_swaps_left_and_right():
    rng = np.random.default_rng(0)
    T, P = 3, 2
    lm = rng.uniform(0, 600, (T, P, 18, 2)).astype(np.float32)
    seq = avdiar.Sequence(
        name="Seq02-2P-S0M0", width=1024, height=640, fps=25.0, landmarks=lm,
        detected=np.ones((T, P, 18), bool), faces=np.full((T, P, 4), 10, np.float32),
        speaking=np.zeros((T, P), bool), sources=np.full((T, 1, 2), 100, np.float32),
        persons=np.array([1, 2]),
    )  # fmt: skip
    f = seq.flip()
    assert f.flipped and not seq.flipped
    np.testing.assert_allclose(f.landmarks[:, :, 5, 0], 1024 - lm[:, :, 2, 0])  # l ↔ r shoulder
    np.testing.assert_allclose(f.landmarks[:, :, 0, 1], lm[:, :, 0, 1])
    np.testing.assert_allclose(f.faces[..., 0], 1024 - 10 - 10)
    np.testing.assert_allclose(f.sources[..., 0], 924)
    np.testing.assert_allclose(f.flip().landmarks, lm, atol=1e-3)


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("2,1,10,20,30", "expected 6"),
        ("2,1,10,abc,30,40", "not a number"),
        ("2.5,1,1,1,1,1", "frame"),
    ],
)
def test_malformed_face_annotation_names_the_file_and_line(tmp_path, line, message):
    _real_layout(tmp_path, face_lines=["0,1,100,200,80,100", "", line])
    with pytest.raises(avdiar.AnnotationError, match=rf"face_bb\.txt:3: .*{message}"):
        avdiar.load(tmp_path, "train")


def test_malformed_rttm_names_the_file_and_line(tmp_path):
    _real_layout(
        tmp_path, rttm="SPEAKER Seq01 1 0.00 0.08 <NA> <NA> speaker2 <NA>\nSPEAKER x 1 a b\n"
    )
    with pytest.raises(avdiar.AnnotationError, match=r"speakers\.rttm:2: "):
        avdiar.load(tmp_path, "train")


def test_missing_root_and_missing_face_file_are_reported(tmp_path):
    with pytest.raises(FileNotFoundError, match="no AVDIAR root"):
        avdiar.load(tmp_path / "nowhere")
    (tmp_path / "Seq03-1P-S0M0" / "GroundTruth").mkdir(parents=True)
    with pytest.raises(FileNotFoundError, match=r"face_bb\.txt"):
        avdiar.load(tmp_path, "train")


def test_splits_file_selects_and_is_checked(tmp_path):
    for i in (1, 2):
        _real_layout(tmp_path, name=f"Seq0{i}-2P-S0M1")
    (tmp_path / "splits.json").write_text(
        json.dumps({"train": ["Seq02-2P-S0M1"], "test": ["Seq01-2P-S0M1"]})
    )
    assert [s.name for s in avdiar.load(tmp_path, "test")] == ["Seq01-2P-S0M1"]
    assert len(avdiar.load(tmp_path, "all", flip=True)) == 4
    (tmp_path / "splits.json").write_text(json.dumps({"train": ["Seq09-2P-S0M1"], "test": []}))
    with pytest.raises(avdiar.AnnotationError, match="Seq09"):
        avdiar.load(tmp_path, "train")


def test_synthetic_analogue_round_trips_through_the_loader(tmp_path):
    root = make_synthetic(tmp_path / "synth", n_train=2, n_test=1, seconds=2.0, seed=3)
    assert make_synthetic(tmp_path / "synth", n_train=2, n_test=1, seconds=2.0, seed=3) == root
    train, test = avdiar.load(root, "train"), avdiar.load(root, "test")
    assert len(train) == 2 and len(test) == 1
    for s in train + test:
        assert s.n_frames == 50 and 2 <= s.n_persons <= 6
        assert s.landmarks.shape == (50, s.n_persons, 18, 2)
        inside = s.landmarks[s.detected]
        assert (inside >= 0).all() and (inside[:, 0] < 1024).all() and (inside[:, 1] < 640).all()
        assert np.isnan(s.landmarks[~s.detected]).all()
        # a face box wherever the nose or an eye is detected
        np.testing.assert_array_equal(
            ~np.isnan(s.faces[..., 0]), s.detected[..., [0, 14, 15]].any(-1)
        )
        assert s.speaking.any()
    # the sequences' names follow AVDIAR's SeqNN-kP-SxMy with k the persons
    assert all(int(s.name.split("-")[1][:-1]) == s.n_persons for s in train + test)
