"""What a camera sees of a staged sequence: boxes, poses, tracked points and their visibility.

*Boxes*: the extent of the person's exact image outline — the body is a union of capsules and
a sphere, i.e. of the convex hulls of spheres (:func:`~.shapes.body_spheres`), and the outline
of a sphere has a closed-form extent (:func:`sphere_extents`) — widened by half a pixel
(rendered silhouettes lie within a pixel of it); clipped to the image, and NaN when the person
is absent, any part is behind the camera, or less than 30 % of the unclipped box lies in the
image (occlusion by other people does not remove a box: the real annotations keep occluded
people). *Tracks*: the points of :func:`~.shapes.sample_surface`, fixed in their links'
frames, projected every frame; ``track_visible`` is true when the point is in the image, its
surface normal faces the camera (self-occlusion, exact for each convex shape, approximate for
one limb hiding another) and the ray to it does not pass through another person's vertical
cylinder (radius 0.12 H·build, from the floor to H: approximate occlusion between people).
Tracks of absent people (and points behind the camera) are NaN; those of people out of view are
their (outside) projections. *Pose*: :func:`hri_workbench.activity.labels.pose_bin` of the
heading, relative to the viewing ray from the camera to the person.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..labels import pose_bin
from .camera import NEAR, camera_centre, project, scaled_camera
from .kinematics import frames_of, points_in_frames
from .sequence import ActivitySequence
from .shapes import body_spheres

__all__ = ["MIN_VISIBLE", "annotate", "reproject", "sphere_extents"]

#: A box is kept when at least this fraction of it lies in the image.
MIN_VISIBLE = 0.3


def sphere_extents(camera, centres, radii):
    """Exact image extents of spheres, and whether each lies wholly in front of the camera.

    The outline's leftmost and rightmost points lie on the planes x = k z through the optical
    centre that touch the sphere: (x_c − k z_c)² = r² (1 + k²) gives
    k = (x_c z_c ± r √(x_c² + z_c² − r²)) / (z_c² − r²), and u = f_x k + c_x (the same in y
    for v).

    Parameters
    ----------
    camera : dict
    centres : array (..., 3)
    radii : array (...)

    Returns
    -------
    extents : ndarray, shape (..., 4)
        [u0, v0, u1, v1].
    ahead : ndarray of bool, shape (...)
    """
    K = np.asarray(camera["K"], dtype=float)
    R = np.asarray(camera["R"], dtype=float)
    Xc = np.asarray(centres, dtype=float) @ R.T + np.asarray(camera["t"], dtype=float)
    r = np.asarray(radii, dtype=float)
    z = Xc[..., 2]
    ahead = z - r > NEAR
    den = np.where(ahead, z * z - r * r, np.nan)
    out = []
    for axis in (0, 1):
        c = Xc[..., axis]
        root = r * np.sqrt(np.maximum(c * c + z * z - r * r, 0.0))
        lo, hi = (c * z - root) / den, (c * z + root) / den
        out.append((lo, hi))
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    ext = np.stack([fx * out[0][0] + cx, fy * out[1][0] + cy, fx * out[0][1] + cx,
                    fy * out[1][1] + cy], -1)  # fmt: skip
    return ext, ahead


def _poses(seq: ActivitySequence, C: np.ndarray) -> np.ndarray:
    """(T, P) pose labels: the heading relative to the ray from the camera centre ``C``."""
    pose = np.full((seq.n_frames, seq.n_people), -1, dtype=np.int64)
    present = seq.present
    yaw = np.arctan2(seq.position[..., 1] - C[1], seq.position[..., 0] - C[0])
    pose[present] = pose_bin(seq.heading[present], yaw[present])
    return pose


def _person_boxes(seq, camera, pos, rot, i):
    """The boxes of the posed persons ``i`` (module docstring).

    Returns the unclipped boxes (N, 4) (NaN when partly behind the camera), the boxes clipped
    to the image and whether each is kept.
    """
    W, H = (int(v) for v in camera["size"])
    body = np.asarray(seq.body, dtype=float)
    frames, offsets, radii = body_spheres(body[:, 0], body[:, 1])  # per person
    centres = points_in_frames(pos, rot, frames, offsets[i])
    raw, ahead = sphere_extents(camera, centres, radii[i])
    raw = np.stack([raw[..., 0].min(1), raw[..., 1].min(1), raw[..., 2].max(1),
                    raw[..., 3].max(1)], -1)  # fmt: skip
    raw += np.array([-0.5, -0.5, 0.5, 0.5])  # rasterisation: a pixel is drawn by its corner
    ahead = ahead.all(1)
    raw[~ahead] = np.nan
    clip = np.stack(
        [np.clip(raw[:, 0], 0, W), np.clip(raw[:, 1], 0, H), np.clip(raw[:, 2], 0, W),
         np.clip(raw[:, 3], 0, H)], -1
    )  # fmt: skip
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = ((clip[:, 2] - clip[:, 0]) * (clip[:, 3] - clip[:, 1])) / (
            (raw[:, 2] - raw[:, 0]) * (raw[:, 3] - raw[:, 1])
        )
    return raw, clip, ahead & (frac >= MIN_VISIBLE)


def _track_points(seq, camera, pos, rot, i):
    """The tracked points of the posed persons ``i``.

    Returns their world positions (N, S, 3), image positions (N, S, 2; NaN behind the camera)
    and whether each is in the image with its surface facing the camera (N, S).
    """
    W, H = (int(v) for v in camera["size"])
    C = camera_centre(camera)
    fr = seq.track_link[i]
    X = points_in_frames(pos, rot, fr, seq.track_offset[i])
    Nw = np.einsum("nsab,nsb->nsa", np.take_along_axis(rot, fr[..., None, None], axis=1),
                   seq.track_normal[i])  # fmt: skip
    tuv, tz = project(camera, X)
    ok = tz > NEAR
    tuv[~ok] = np.nan
    inside = ok & (tuv[..., 0] >= 0) & (tuv[..., 0] < W) & (tuv[..., 1] >= 0) & (tuv[..., 1] < H)
    facing = np.einsum("nsa,nsa->ns", Nw, C - X) > 0
    return X, tuv, inside & facing


def _hidden_by_others(C, X, Q, Hq, rq) -> np.ndarray:
    """(m, S) whether the ray from ``C`` to each point passes through another person.

    X (m, S, 3) are the points of m persons, standing as vertical cylinders at Q (m, 2) of
    heights Hq (m,) and radii rq (m,).
    """
    D = X - C  # (m, S, 3)
    D2 = D[..., :2]
    a = (D2 * D2).sum(-1)[..., None]  # (m, S, 1)
    w = C[:2] - Q  # (m', 2)
    bq = np.einsum("msk,qk->msq", D2, w)
    cq = (w * w).sum(-1) - rq**2  # (m',)
    disc = bq**2 - a * cq
    with np.errstate(invalid="ignore", divide="ignore"):
        sq = np.sqrt(np.maximum(disc, 0.0))
        s1, s2 = (-bq - sq) / a, (-bq + sq) / a
        # heights z(s) = C_z + s D_z within [0, H_q]
        dz = D[..., 2][..., None]
        sa, sb = (0.0 - C[2]) / dz, (Hq - C[2]) / dz
        zlo, zhi = np.minimum(sa, sb), np.maximum(sa, sb)
    smax = 1.0 - 0.05 / np.linalg.norm(D, axis=-1)[..., None]
    lo = np.maximum(np.maximum(s1, zlo), 0.0)
    hi = np.minimum(np.minimum(s2, zhi), smax)
    hit = (disc > 0) & (lo < hi)
    m = len(X)
    hit[np.arange(m), :, np.arange(m)] = False
    return hit.any(-1)


def _occlude(seq, C, X, vis, t, i) -> None:
    """Hide, frame by frame, the points behind other people's cylinders (``vis`` in place)."""
    body = np.asarray(seq.body, dtype=float)
    radius = 0.12 * body[:, 0] * body[:, 1]
    for tt in np.unique(t):
        rows = np.flatnonzero(t == tt)
        if len(rows) < 2:
            continue
        Q = seq.position[tt, i[rows]]  # (m, 2)
        vis[rows] &= ~_hidden_by_others(C, X[rows], Q, body[i[rows], 0], radius[i[rows]])


def annotate(seq: ActivitySequence, camera: dict) -> dict:
    """Boxes, poses, tracks and their visibility of ``seq``'s people seen by ``camera``.

    Returns
    -------
    dict
        ``boxes``, ``pose``, ``tracks``, ``track_visible`` (the sequence's fields) and
        ``unclipped`` (T, P, 4), the boxes before clipping to the image.
    """
    T, P = seq.n_frames, seq.n_people
    S = seq.track_link.shape[1]
    boxes = np.full((T, P, 4), np.nan)
    unclipped = np.full((T, P, 4), np.nan)
    tracks = np.full((T, P, S, 2), np.nan)
    visible = np.zeros((T, P, S), dtype=bool)
    C = camera_centre(camera)
    pose = _poses(seq, C)
    if not seq.present.any():
        return dict(boxes=boxes, pose=pose, tracks=tracks, track_visible=visible,
                    unclipped=unclipped)  # fmt: skip
    pos, rot, t, i = frames_of(seq)
    raw, clip, keep = _person_boxes(seq, camera, pos, rot, i)
    unclipped[t, i] = raw
    boxes[t[keep], i[keep]] = clip[keep]
    X, uv, vis = _track_points(seq, camera, pos, rot, i)
    tracks[t, i] = uv
    _occlude(seq, C, X, vis, t, i)
    visible[t, i] = vis
    return dict(boxes=boxes, pose=pose, tracks=tracks, track_visible=visible, unclipped=unclipped)


def reproject(seq: ActivitySequence, size=None, camera: dict | None = None) -> ActivitySequence:
    """The sequence seen at another image size (the same field of view) or by another camera.

    Boxes, poses and tracks are recomputed; the frames are dropped unless nothing changed.
    """
    if camera is None:
        camera = seq.camera if size is None else scaled_camera(seq.camera, size)
    ann = annotate(seq, camera)
    ann.pop("unclipped")
    same = tuple(int(v) for v in camera["size"]) == tuple(int(v) for v in seq.camera["size"])
    same &= all(np.array_equal(camera[k], seq.camera[k]) for k in ("K", "R", "t"))
    return dataclasses.replace(seq, camera=camera, frames=seq.frames if same else None, **ann)
