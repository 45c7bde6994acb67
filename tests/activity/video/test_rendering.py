"""Frames drawn with pybullet's TinyRenderer (hri_workbench.activity.video.rendering)."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pybullet as p

from hri_workbench.activity.video.annotation import annotate, reproject
from hri_workbench.activity.video.rendering import build_scene, gl_matrices, render, snapshot
from hri_workbench.data.humanoid import Humanoid


def test_rendered_frames_show_the_people_inside_their_boxes(sim):
    seq = sim("A", seed=2, n_frames=20, activities=["talking", "crossing"])
    size = (160, 120)
    r = render(seq, size=size, frames=[4, 12])
    bg = render(seq, size=size, frames=[4], people=False).frames[0].astype(int)
    assert r.frames.shape == (2, 120, 160, 3) and r.frames.dtype == np.uint8
    assert r.validate() is r
    assert r.frames.reshape(2, -1, 3).std(axis=1).min() > 10  # not blank
    assert bg.reshape(-1, 3).std(0).min() > 5  # a textured background
    unclipped = annotate(r, r.camera)["unclipped"]
    n_checked = 0
    for k in range(2):
        diff = (r.frames[k].astype(int) != bg).any(-1)
        cover = np.zeros_like(diff)
        for i in np.flatnonzero(r.present[k]):
            x0, y0, x1, y1 = unclipped[k, i]
            cover[max(0, int(y0) - 1) : int(np.ceil(y1)) + 1,
                  max(0, int(x0) - 1) : int(np.ceil(x1)) + 1] = True  # fmt: skip
        assert not (diff & ~cover).any()  # nothing drawn outside the people's boxes
        boxes = r.boxes[k]
        for i in np.flatnonzero(r.in_view[k]):
            x0, y0, x1, y1 = boxes[i]
            if (x1 - x0) * (y1 - y0) < 30:
                continue
            sub = diff[int(y0) : int(np.ceil(y1)), int(x0) : int(np.ceil(x1))]
            assert sub.mean() > 0.2  # the person differs from the background
            n_checked += 1
        # visible tracked points fall on the people's pixels (within a pixel: limbs are thin)
        near = np.pad(diff, 1)
        near = np.stack([near[1 + dy : 121 + dy, 1 + dx : 161 + dx] for dy in (-1, 0, 1)
                         for dx in (-1, 0, 1)]).any(0)  # fmt: skip
        pts = r.tracks[k][r.track_visible[k]]
        on = near[pts[:, 1].astype(int), pts[:, 0].astype(int)]
        assert len(pts) > 50 and on.mean() > 0.97
    assert n_checked >= 3


def test_boxes_fit_the_rendered_silhouettes_to_a_pixel(sim):
    """One person alone: the box holds the silhouette with its half-pixel margin on every side
    (a principal point off by half a pixel would make the margins lopsided by a pixel)."""
    gaps = []
    for act, seed in (("walking together", 1), ("chasing", 3)):
        seq = sim("B", seed=seed, n_frames=30, n_people=(1, 1), activities=[act])
        r = render(seq, size=(160, 120), frames=list(range(0, 30, 3)))
        bg = render(seq, size=(160, 120), frames=[0], people=False).frames[0].astype(int)
        for k in range(r.n_frames):
            x0, y0, x1, y1 = r.boxes[k, 0]
            if not (x0 > 1 and y0 > 1 and x1 < 159 and y1 < 119):
                continue  # clipped
            ys, xs = np.nonzero((r.frames[k].astype(int) != bg).any(-1))
            gaps.append([xs.min() - x0, ys.min() - y0, x1 - xs.max() - 1, y1 - ys.max() - 1])
    gaps = np.array(gaps)  # left, top, right, bottom: pixels between silhouette and box
    assert len(gaps) >= 10
    assert gaps.min() > -0.1 and gaps.max() < 1.7
    left, top, right, bottom = gaps.mean(0)
    assert abs(left - right) < 0.3 and abs(top - bottom) < 0.3


def test_people_drawn_over_the_scenery_equal_the_whole_scene_drawn_at_once(sim):
    seq = reproject(sim("B", seed=0, n_frames=10), size=(64, 48))
    t = 5
    composite = render(seq, frames=[t]).frames[0]
    W, H = seq.camera["size"]
    view, proj = gl_matrices(seq.camera)
    cid = p.connect(p.DIRECT)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            build_scene(cid, np.random.default_rng([seq.seed, 5]), Path(tmp))
        for j in np.flatnonzero(seq.present[t]):
            hu = Humanoid(cid, height=seq.body[j, 0], build=seq.body[j, 1],
                          colour=tuple(seq.colour[j]), seed=int(seq.person_seed[j]))  # fmt: skip
            hu.set_pose(*seq.position[t, j], seq.heading[t, j], walk_phase=seq.walk_phase[t, j],
                        arms=seq.arms[t, j], head_yaw=seq.head_yaw[t, j],
                        stride=seq.stride[t, j])  # fmt: skip
        whole, _ = snapshot(cid, W, H, view, proj)
    finally:
        p.disconnect(cid)
    assert seq.in_view[t].any()
    np.testing.assert_array_equal(composite, whole)
