"""The static pinhole camera of the synthetic videos and the projection of world points.

The ground region of the activities is x ∈ [−4, 4], y ∈ [3.5, 9.5] (8 × 6 m). A static pinhole
camera stands at (0, 0) at a height of 2.6–3.4 m (uniform per sequence), looks along +y within
±5° of yaw, pitched down by 20–30°, with a 45° vertical field of view and square pixels (the
principal point at the image centre). It sees the region's far end whole and its near corners
not (the view is about ±(0.5 y + 0.7) m wide at depth y), so people walk in and out of view;
with the middle camera (3 m, 25°) a person of 1.72 m is 114 px tall at 3.5 m, 73 px at 6.5 m
and 54 px at 9.5 m in a 320 × 240 image. The camera dict follows the contract: ``K``, ``R``
(world → camera, OpenCV axes x right, y down, z forward), ``t`` (a world point X is at
R X + t) and ``size`` (W, H); image coordinates are continuous with (0, 0) the top-left corner
of the image.
"""

from __future__ import annotations

import numpy as np

from ...validation import check_int, check_real

__all__ = ["FAR", "NEAR", "camera_centre", "make_camera", "project", "scaled_camera"]

#: Near and far planes (metres): nothing nearer than NEAR is projected or drawn.
NEAR, FAR = 0.1, 100.0


def make_camera(
    size=(320, 240),
    height: float = 3.0,
    pitch_deg: float = 25.0,
    yaw_deg: float = 90.0,
    fov_deg: float = 45.0,
    position=(0.0, 0.0),
) -> dict:
    """A static pinhole camera (module docstring).

    Parameters
    ----------
    size : (int, int)
        Image width and height, pixels (at least 8 each).
    height : float
        Optical centre above the ground, metres.
    pitch_deg : float
        Downward tilt of the optical axis.
    yaw_deg : float
        World yaw of the optical axis (90: looking along +y).
    fov_deg : float
        Vertical field of view, in (0, 170) (square pixels; principal point at the image
        centre).
    position : (float, float)
        Ground position of the camera.

    Returns
    -------
    dict
        ``K``, ``R`` (world → camera), ``t``, ``size``.
    """
    W, H = (check_int(v, f"size[{k}]", low=8) for k, v in enumerate(size))
    check_real(fov_deg, "fov_deg", low=0.0, high=170.0, low_open=True, high_open=True)
    f = (H / 2.0) / np.tan(np.radians(fov_deg) / 2.0)
    K = np.array([[f, 0.0, W / 2.0], [0.0, f, H / 2.0], [0.0, 0.0, 1.0]])
    yaw, pitch = np.radians(yaw_deg), np.radians(pitch_deg)
    forward = np.array([np.cos(pitch) * np.cos(yaw), np.cos(pitch) * np.sin(yaw), -np.sin(pitch)])
    right = np.array([np.sin(yaw), -np.cos(yaw), 0.0])
    down = np.cross(forward, right)
    R = np.stack([right, down, forward])
    C = np.array([position[0], position[1], height], dtype=float)
    return {"K": K, "R": R, "t": -R @ C, "size": (W, H)}


def camera_centre(camera) -> np.ndarray:
    """The optical centre C = −Rᵀ t (3,), world coordinates."""
    R = np.asarray(camera["R"], dtype=float)
    return -R.T @ np.asarray(camera["t"], dtype=float)


def project(camera, points) -> tuple[np.ndarray, np.ndarray]:
    """Image coordinates (..., 2) and depths (...) of world points (..., 3)."""
    X = np.asarray(points, dtype=float)
    K, R = np.asarray(camera["K"], dtype=float), np.asarray(camera["R"], dtype=float)
    Xc = X @ R.T + np.asarray(camera["t"], dtype=float)
    z = Xc[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        uv = (Xc[..., :2] / z[..., None]) @ K[:2, :2].T + K[:2, 2]
    return uv, z


def scaled_camera(camera, size) -> dict:
    """The same camera with another image size (the same field of view)."""
    W0, H0 = (int(v) for v in camera["size"])
    W, H = (int(v) for v in size)
    S = np.diag([W / W0, H / H0, 1.0])
    return {
        "K": S @ np.asarray(camera["K"], dtype=float),
        "R": np.array(camera["R"], dtype=float),
        "t": np.array(camera["t"], dtype=float),
        "size": (W, H),
    }
