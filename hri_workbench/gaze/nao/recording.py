"""Scene frames recorded as a meshcat animation (:meth:`~.viewer.Viewer.record`).

One keyframe per frame, at the frame's ``"time"`` minus the first one's, in seconds (the clip's
``fps`` is 1, so meshcat's frame numbers are seconds). Every moving shape, the frustum, the gaze
ray and the speaker markers get one key per frame: a transform (position, quaternion and, for
the frustum and the ray, a scale) and a ``visible`` flag. A shape that never moves nor
disappears keeps the transform it was drawn with and gets no track. Where an overlay or a shape
is missing from a frame, its key repeats the last transform it had (or its first one) and hides
it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ._meshcat import Animation
from .scene_frames import check_frame, frustum_matrix, gaze_matrix, split_scale

__all__ = ["ROOT", "build_animation", "check_frames", "moving_shapes"]

ROOT = "nao"  # every object the viewer draws lives under /meshcat/nao


def check_frames(frames: Sequence[dict]) -> tuple[list[dict], dict[str, dict]]:
    """Checked copies of ``frames`` and the shapes they hold by name (each name's first).

    Raises
    ------
    ValueError
        When ``frames`` is empty or not a sequence, a frame has no ``"time"``, times do not
        increase, or a shape changes its kind or size from one frame to another.
    """
    if isinstance(frames, dict) or not isinstance(frames, Sequence) or len(frames) == 0:
        raise ValueError("frames must be a non-empty sequence of scene frames")
    checked = [check_frame(fr, f"frames[{i}]", need_time=True) for i, fr in enumerate(frames)]
    for i in range(1, len(checked)):
        now, before = checked[i]["time"], checked[i - 1]["time"]
        if not now > before:
            raise ValueError(
                f"frames[{i}]['time'] = {now} does not follow frames[{i - 1}]['time'] = "
                f"{before}: times must increase"
            )
    shapes: dict[str, dict] = {}
    for i, fr in enumerate(checked):
        for s in fr["shapes"]:
            first = shapes.setdefault(s["name"], s)
            if (first["kind"], first["size"]) != (s["kind"], s["size"]):
                raise ValueError(
                    f"frames[{i}]['shapes']: {s['name']!r} changes from a {first['kind']} "
                    f"{first['size']} to a {s['kind']} {s['size']}"
                )
    return checked, shapes


def moving_shapes(checked: list[dict], shapes: dict[str, dict]) -> dict[str, list]:
    """The pose of each drawn shape in every frame, for the shapes that move or disappear.

    None where a shape is absent from a frame.
    """
    poses: dict[str, list] = {name: [] for name in shapes}
    for fr in checked:
        here = {s["name"]: s["pose"] for s in fr["shapes"]}
        for name in shapes:
            poses[name].append(here.get(name))
    return {
        name: seq
        for name, seq in poses.items()
        if shapes[name]["kind"] != "mesh-skip"
        and (any(p is None for p in seq) or any(not np.allclose(p, seq[0]) for p in seq))
    }


def _key_scaled(node, matrix: np.ndarray, visible: bool) -> None:
    rigid, scale = split_scale(matrix)
    node.set_transform(rigid)
    node.set_property("scale", "vector3", scale)
    node.set_property("visible", "boolean", visible)


def _key_shapes(frame, moving: dict[str, list], k: int, last: dict) -> None:
    for name, seq in moving.items():
        pose = seq[k] if seq[k] is not None else last.get(name, _first(seq))
        last[name] = pose
        node = frame[f"{ROOT}/shapes/{name}"]
        node.set_transform(pose)
        node.set_property("visible", "boolean", seq[k] is not None)


def _key_camera(frame, fr: dict, last: dict, first_camera) -> None:
    if fr["camera"] is not None:
        last["camera"] = frustum_matrix(fr["camera"])
    matrix = last.get("camera", first_camera)
    node = frame[f"{ROOT}/camera"]
    if matrix is None:  # no frame has a camera: only keep it hidden
        node.set_property("visible", "boolean", False)
    else:
        _key_scaled(node, matrix, fr["camera"] is not None)


def _key_gaze(frame, fr: dict, last: dict) -> None:
    gaze = None if fr["gaze"] is None else gaze_matrix(*fr["gaze"])
    if gaze is not None:
        last["gaze"] = gaze
    _key_scaled(frame[f"{ROOT}/gaze"], last.get("gaze", np.eye(4)), gaze is not None)


def _key_speakers(frame, fr: dict, last: dict, n_markers: int) -> None:
    for j in range(n_markers):
        if j < len(fr["speakers"]):
            last[f"speaker{j}"] = fr["speakers"][j]
        m = np.eye(4)
        m[:3, 3] = last.get(f"speaker{j}", np.zeros(3))
        marker = frame[f"{ROOT}/speakers/{j}"]
        marker.set_transform(m)
        marker.set_property("visible", "boolean", j < len(fr["speakers"]))


def build_animation(vis, checked: list[dict], moving: dict[str, list], n_markers: int):
    """The meshcat animation of checked frames (module docstring).

    Parameters
    ----------
    vis : meshcat.Visualizer
        The scene whose nodes the keys address.
    checked : list of dict
        Frames from :func:`check_frames`.
    moving : dict
        :func:`moving_shapes` of them.
    n_markers : int
        Speaker markers drawn (at least the most speakers of a frame).

    Returns
    -------
    meshcat.animation.Animation
    """
    first_camera = next(
        (frustum_matrix(fr["camera"]) for fr in checked if fr["camera"] is not None), None
    )
    anim = Animation(default_framerate=1)
    last: dict[str, np.ndarray] = {}
    start = checked[0]["time"]
    for k, fr in enumerate(checked):
        with anim.at_frame(vis, fr["time"] - start) as frame:
            _key_shapes(frame, moving, k, last)
            _key_camera(frame, fr, last, first_camera)
            _key_gaze(frame, fr, last)
            _key_speakers(frame, fr, last, n_markers)
    return anim


def _first(seq):
    return next(p for p in seq if p is not None)
