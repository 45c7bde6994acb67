"""Scene frames recorded as a meshcat animation (hri_workbench.gaze.nao.recording)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hri_workbench.gaze.nao import recording

ROOT = "/meshcat/nao"


def _quat_of(rot: np.ndarray) -> np.ndarray:
    """(x, y, z, w) of a rotation matrix (three.js order), for comparing keyframes."""
    m = rot[:3, :3]
    w = math.sqrt(max(0.0, 1.0 + np.trace(m))) / 2.0
    x = math.copysign(
        math.sqrt(max(0.0, 1.0 + m[0, 0] - m[1, 1] - m[2, 2])) / 2.0, m[2, 1] - m[1, 2]
    )
    y = math.copysign(
        math.sqrt(max(0.0, 1.0 - m[0, 0] + m[1, 1] - m[2, 2])) / 2.0, m[0, 2] - m[2, 0]
    )
    z = math.copysign(
        math.sqrt(max(0.0, 1.0 - m[0, 0] - m[1, 1] + m[2, 2])) / 2.0, m[1, 0] - m[0, 1]
    )
    return np.array([x, y, z, w])


def _same_rotation(q1, q2, atol=1e-4) -> bool:
    q1, q2 = np.asarray(q1, dtype=float), np.asarray(q2, dtype=float)
    return bool(np.allclose(q1, q2, atol=atol) or np.allclose(q1, -q2, atol=atol))


def test_the_static_page_holds_one_keyframe_per_frame(viewer, demo_frames, meshcat_commands):
    viewer.clear()
    viewer.record(demo_frames)
    animations = [c for c in meshcat_commands(viewer.static_html()) if c["type"] == "set_animation"]
    assert len(animations) == 1
    clips = {a["path"]: a["clip"] for a in animations[0]["animations"]}
    times = [f["time"] - demo_frames[0]["time"] for f in demo_frames]

    def track(path, name):
        tracks = {t["name"]: t for t in clips[path]["tracks"]}
        return tracks[name]["keys"]

    head = f"{ROOT}/shapes/body0/link0/0"
    for name in (".position", ".quaternion"):
        keys = track(head, name)
        assert [k["time"] for k in keys] == pytest.approx(times)  # one keyframe per frame
    poses = [{s["name"]: s["pose"] for s in f["shapes"]}["body0/link0/0"] for f in demo_frames]
    for key, pose in zip(track(head, ".quaternion"), poses, strict=True):
        assert _same_rotation(key["value"], _quat_of(pose))
    assert not _same_rotation(track(head, ".quaternion")[0]["value"],
                              track(head, ".quaternion")[-1]["value"])  # fmt: skip
    # the gaze ray: scaled to its length; the speaker marker: at the speaker's head, shown
    gaze_scale = track(f"{ROOT}/gaze", ".scale")
    assert len(gaze_scale) == len(demo_frames)
    lengths = [np.linalg.norm(np.subtract(*f["gaze"])) for f in demo_frames]
    assert [k["value"][0] for k in gaze_scale] == pytest.approx(lengths)
    marker = track(f"{ROOT}/speakers/0", ".position")
    for key, f in zip(marker, demo_frames, strict=True):
        np.testing.assert_allclose(key["value"], f["speakers"][0], atol=1e-9)
    assert all(k["value"] is True for k in track(f"{ROOT}/speakers/0", ".visible"))
    assert len(track(f"{ROOT}/camera", ".quaternion")) == len(demo_frames)
    # shapes that never move keep their drawn transform and get no track
    assert f"{ROOT}/shapes/body1/link-1/0" not in clips


def test_absent_speakers_and_shapes_are_keyed_invisible(viewer, demo_frames):
    viewer.clear()
    person = "body1/link-1/0"  # still in the demo: keyed only because it comes and goes
    frames = [
        dict(
            f,
            speakers=f["speakers"] if k % 2 else [],
            shapes=[s for s in f["shapes"] if k % 3 or s["name"] != person],
        )
        for k, f in enumerate(demo_frames)
    ]
    anim = viewer.record(frames)
    assert viewer.animation is anim
    clips = {path.lower(): clip for path, clip in anim.clips.items()}
    marker = clips[f"{ROOT}/speakers/0"].tracks["visible"].values
    assert marker == [bool(k % 2) for k in range(len(frames))]
    shown = clips[f"{ROOT}/shapes/{person}"].tracks["visible"].values
    assert shown == [bool(k % 3) for k in range(len(frames))]


def test_frames_must_be_a_timed_sequence_of_steady_shapes(demo_frames):
    with pytest.raises(ValueError, match="non-empty"):
        recording.check_frames([])
    with pytest.raises(ValueError, match="non-empty"):
        recording.check_frames(demo_frames[0])
    frames = [dict(demo_frames[0]), dict(demo_frames[1], time=demo_frames[0]["time"])]
    with pytest.raises(ValueError, match=r"frames\[1\]\['time'\]"):
        recording.check_frames(frames)
    grown = [dict(s, size=[2 * v for v in s["size"]]) for s in demo_frames[1]["shapes"]]
    with pytest.raises(ValueError, match=r"frames\[1\]\['shapes'\]: 'body0/link-1/0' changes"):
        recording.check_frames([demo_frames[0], dict(demo_frames[1], shapes=grown)])


def test_only_shapes_that_move_or_vanish_get_tracks(demo_frames):
    checked, shapes = recording.check_frames(demo_frames)
    moving = recording.moving_shapes(checked, shapes)
    assert "body0/link0/0" in moving and "body1/link-1/0" not in moving  # the head; a person
    assert all(len(poses) == len(demo_frames) for poses in moving.values())
