"""Collective Activity annotations (hri_workbench.activity.loaders) and their manifest (§2.7).

The fixtures are written here in the data set's format: ``seqNN/annotations.txt``, one line
``frame x y w h action pose`` per box, tab-separated.
"""

from __future__ import annotations

import importlib
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

from hri_workbench.activity.loaders import (
    AnnotationError,
    annotation_boxes,
    load_sequence_annotations,
    read_annotations,
)

MANIFEST = Path(__file__).resolve().parents[2] / "data_manifests" / "collective_activity.toml"

# (frame, x, y, w, h, action code, pose code)
ROWS = [
    (1, 120, 85, 40, 110, 3, 3),
    (1, 300, 90, 38, 104, 1, 8),
    (11, 122, 86, 40, 110, 2, 1),
    (11, 305, 91, 37, 103, 6, 5),
    (21, 0, 0, 0, 0, 5, 7),
]
ACTION_NAMES = {1: "NA", 2: "crossing", 3: "waiting", 4: "queueing", 5: "walking", 6: "talking"}
POSE_NAMES = {
    1: "right",
    2: "front-right",
    3: "front",
    4: "front-left",
    5: "left",
    6: "back-left",
    7: "back",
    8: "back-right",
}
CONTRACT_A = ("crossing", "waiting", "queueing", "walking", "talking")
CONTRACT_POSES = tuple(POSE_NAMES.values())


def _write(path: Path, rows, *, newline="\n", blank_lines=False, trailing="") -> Path:
    lines = ["\t".join(str(v) for v in row) + trailing for row in rows]
    if blank_lines:
        lines = [lines[0], "", *lines[1:3], "   ", *lines[3:], ""]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes((newline.join(lines) + newline).encode())
    return path


def _check_table(df, rows):
    assert list(df.columns) == [
        "frame", "x", "y", "w", "h", "action", "pose", "action_index", "pose_index"
    ]  # fmt: skip
    assert len(df) == len(rows)
    arr = np.array(rows)
    for k, col in enumerate(["frame", "x", "y", "w", "h"]):
        np.testing.assert_array_equal(df[col].to_numpy(), arr[:, k])
    assert list(df["action"]) == [ACTION_NAMES[c] for c in arr[:, 5]]
    assert list(df["pose"]) == [POSE_NAMES[c] for c in arr[:, 6]]
    expected_a = [CONTRACT_A.index(ACTION_NAMES[c]) if c != 1 else -1 for c in arr[:, 5]]
    assert list(df["action_index"]) == expected_a
    assert list(df["pose_index"]) == [CONTRACT_POSES.index(POSE_NAMES[c]) for c in arr[:, 6]]


@pytest.mark.parametrize(
    "newline, blank_lines, trailing",
    [("\n", False, ""), ("\r\n", True, " \t"), ("\r\n", False, ""), ("\n", True, "  ")],
)
def test_round_trip_in_the_real_format(tmp_path, newline, blank_lines, trailing):
    path = _write(
        tmp_path / "seq01" / "annotations.txt",
        ROWS,
        newline=newline,
        blank_lines=blank_lines,
        trailing=trailing,
    )
    _check_table(read_annotations(path), ROWS)


def test_labels_follow_the_contract(tmp_path):
    rows = [
        (1, 0, 0, 5, 5, a, p) for a, p in zip([1, 2, 3, 4, 5, 6, 2, 2], range(1, 9), strict=True)
    ]
    df = read_annotations(_write(tmp_path / "annotations.txt", rows))
    assert list(df["action_index"]) == [-1, 0, 1, 2, 3, 4, 0, 0]
    assert list(df["action"][1:6]) == list(CONTRACT_A)
    assert list(df["pose_index"]) == list(range(8))
    assert tuple(df["pose"]) == CONTRACT_POSES


def test_boxes_in_contract_layout(tmp_path):
    df = read_annotations(_write(tmp_path / "annotations.txt", ROWS[:2]))
    np.testing.assert_array_equal(annotation_boxes(df), [[120, 85, 160, 195], [300, 90, 338, 194]])


def test_empty_file_gives_an_empty_table(tmp_path):
    path = tmp_path / "annotations.txt"
    path.write_bytes(b"\r\n\r\n")
    df = read_annotations(path)
    assert len(df) == 0
    assert "action_index" in df.columns


@pytest.mark.parametrize(
    "bad_line, message",
    [
        ("11\t122\t86\t40\t110\t2", r"expected 7 fields .* got 6"),
        ("11\t122\t86\t40\t110\t2\t1\t4", r"expected 7 fields .* got 8"),
        ("11\t12.5\t86\t40\t110\t2\t1", r"field 'x' is not an integer: '12\.5'"),
        ("11\t122\t86\t40\t110\twalk\t1", r"field 'action' is not an integer: 'walk'"),
        ("11\t122\t86\t-40\t110\t2\t1", r"negative box size w=-40"),
        ("11\t122\t86\t40\t-1\t2\t1", r"negative box size .*h=-1"),
        ("11\t122\t86\t40\t110\t7\t1", r"unknown action code 7 \(known: 1=NA, 2=crossing"),
        ("11\t122\t86\t40\t110\t0\t1", r"unknown action code 0"),
        ("11\t122\t86\t40\t110\t2\t9", r"unknown pose code 9 \(known: 1=right"),
        ("-3\t122\t86\t40\t110\t2\t1", r"negative frame number -3"),
    ],
)
@pytest.mark.parametrize("newline", ["\n", "\r\n"])
def test_malformed_lines_name_file_and_line(tmp_path, bad_line, message, newline):
    good = ["\t".join(map(str, r)) for r in ROWS[:2]]
    path = tmp_path / "seq07" / "annotations.txt"
    path.parent.mkdir()
    # a blank line before the bad one: the line number counts it (1-based)
    path.write_bytes(newline.join([good[0], "", good[1], bad_line, good[0]]).encode())
    with pytest.raises(AnnotationError, match=re.escape(f"{path}:4: ") + message):
        read_annotations(path)


def test_load_sequence_annotations_over_the_layout(tmp_path):
    root = tmp_path / "ActivityDataset"
    for name, rows in [("seq10", ROWS[:1]), ("seq02", ROWS[1:3]), ("seq01", ROWS[3:])]:
        _write(root / name / "annotations.txt", rows, newline="\r\n")
        (root / name / "frame0001.jpg").write_bytes(b"")
    (root / "README").write_text("not a sequence")
    (root / "tracks").mkdir()
    for where in (root, tmp_path):  # the ActivityDataset folder or the one above it
        data = load_sequence_annotations(where)
        assert list(data) == ["seq01", "seq02", "seq10"]
        _check_table(data["seq02"], ROWS[1:3])
        _check_table(data["seq10"], ROWS[:1])


def test_missing_annotations_are_named(tmp_path):
    _write(tmp_path / "seq01" / "annotations.txt", ROWS)
    (tmp_path / "seq02").mkdir()
    with pytest.raises(FileNotFoundError, match=re.escape(str(tmp_path / "seq02"))):
        load_sequence_annotations(tmp_path)
    with pytest.raises(FileNotFoundError, match="no seqNN folder"):
        load_sequence_annotations(tmp_path / "seq01")
    with pytest.raises(FileNotFoundError, match="no such folder"):
        load_sequence_annotations(tmp_path / "absent")


def test_errors_in_a_tree_name_the_sequence_file(tmp_path):
    _write(tmp_path / "seq01" / "annotations.txt", ROWS)
    bad = _write(tmp_path / "seq03" / "annotations.txt", [(1, 2, 3, 4, 5, 6, 10)])
    with pytest.raises(AnnotationError, match=re.escape(f"{bad}:1: unknown pose code 10")):
        load_sequence_annotations(tmp_path)


def test_manifest_names_the_data_set_and_its_loader():
    manifest = tomllib.loads(MANIFEST.read_text())
    for key in ("name", "title", "homepage", "licence", "citation", "loader", "files"):
        assert manifest[key], key
    assert manifest["name"] == "collective_activity"
    assert manifest["homepage"] == "http://vhosts.eecs.umich.edu/vision//activity-dataset.html"
    assert "not redistributable" in manifest["licence"]
    module, _, function = manifest["loader"].partition(":")
    assert getattr(importlib.import_module(module), function) is load_sequence_annotations
    (archive,) = manifest["files"]
    assert archive["unpack"] in ("tar", "zip", "none")
    # the real archive's hash is unknown: a placeholder that can match no sha256, flagged
    assert not re.fullmatch(r"[0-9a-f]{64}", archive["sha256"])
    assert archive["sha256_known"] is False
