"""Movement of the staged people: steering, headings, the walking animation and the arms.

Movement is simulated by steering: each behaviour (:mod:`.staging`) gives every person a target
point, a top speed and a facing per frame, and the person steps towards the target by at most
the top speed times the frame time. The body heading follows the velocity when walking (faster
than 0.3 m/s) and the facing when standing, turning at most 4 rad/s. The walking animation
(:meth:`~hri_workbench.data.humanoid.Humanoid.set_pose`'s ``walk_phase``) advances by π per
step length (0.3 H + 0.09 H·v, clipped to 0.3–0.75 H) of ground walked; its ``stride`` is
v / 1.3 up to 1, plus up to 0.4 when running faster than 1.8 m/s, smoothed over two frames and 0
below 0.15 m/s. Arms swing against the legs when walking, take an idle posture (hanging, hands
joined in front, hands on hips, a phone) when standing, and gesture when talking.
"""

from __future__ import annotations

import numpy as np

from ..labels import wrap_angle

__all__ = ["IDLE_POSTURES", "arm_angles", "realise"]

#: Arm angles (:attr:`~.sequence.ActivitySequence.arms`) of the idle postures of standing people.
IDLE_POSTURES = np.array(
    [
        [0.05, 0.05, 0.15, 0.15, 0.08, 0.08],  # hanging
        [0.35, 0.35, 1.45, 1.45, 0.0, 0.0],  # hands joined in front
        [-0.15, -0.15, 1.2, 1.2, 0.55, 0.55],  # hands on hips
        [0.05, 0.55, 0.15, 2.0, 0.08, 0.1],  # a phone in the right hand
    ]
)


def _steer(target, vmax, reset, dt):
    """Positions (T, n, 2): each frame, a step towards the target of at most vmax·dt.

    A person teleports to the target where ``reset``.
    """
    T = target.shape[0]
    out = np.empty_like(target)
    cur = target[0].copy()
    for t in range(T):
        cur = np.where(reset[t][:, None], target[t], cur)
        d = target[t] - cur
        dist = np.linalg.norm(d, axis=1)
        step = np.minimum(dist, vmax[t] * dt)
        cur = cur + d * (step / np.where(dist > 0, dist, 1.0))[:, None]
        out[t] = cur
    return out


def _headings(pos, facing, reset, dt, max_rate=4.0, moving=0.3):
    """Body headings (T, n).

    Along the velocity when faster than ``moving`` m/s, else the facing (kept when NaN);
    turning at most ``max_rate`` rad/s.
    """
    T, n, _ = pos.shape
    vel = np.zeros_like(pos)
    vel[1:] = (pos[1:] - pos[:-1]) / dt
    vel[1:][reset[1:]] = 0.0
    vel[0] = vel[1] if T > 1 else 0.0
    vel[1:-1] = 0.5 * (vel[1:-1] + vel[2:])  # centred
    speed = np.linalg.norm(vel, axis=-1)
    desired = np.where(speed > moving, np.arctan2(vel[..., 1], vel[..., 0]), facing)
    out = np.empty((T, n))
    cur = np.where(np.isfinite(desired[0]), desired[0], 0.0)
    for t in range(T):
        want = desired[t]
        jump = reset[t] | (t == 0)
        want = np.where(np.isfinite(want), want, cur)
        turn = np.clip(wrap_angle(want - cur), -max_rate * dt, max_rate * dt)
        cur = np.where(jump, want, wrap_angle(cur + turn))
        out[t] = cur
    return out


def _gait(pos, reset, height, dt):
    """Walk phase and stride (T, n) from the ground speed (module docstring)."""
    step = np.zeros(pos.shape[:2])
    step[1:] = np.linalg.norm(pos[1:] - pos[:-1], axis=-1)
    step[reset] = 0.0
    speed = step / dt
    smooth = speed.copy()
    smooth[1:] = 0.5 * (speed[1:] + speed[:-1])
    step_len = np.clip(height * (0.3 + 0.09 * smooth), 0.3 * height, 0.75 * height)
    phase = np.cumsum(np.pi * step / step_len, axis=0)
    stride = np.clip(smooth / 1.3, 0.0, 1.0) + np.clip((smooth - 1.8) / 1.5, 0.0, 0.4)
    stride[smooth < 0.15] = 0.0
    return phase, stride


def realise(plan, heights, dt):
    """Steer a plan (:class:`~.staging.Plan`) into trajectories.

    Returns
    -------
    position : ndarray, shape (T, n, 2)
    heading, walk_phase, stride : ndarray, shape (T, n)
    """
    pos = _steer(plan.target, plan.vmax, plan.reset, dt)
    heading = _headings(pos, plan.facing, plan.reset, dt)
    phase, stride = _gait(pos, plan.reset, heights[None], dt)
    return pos, heading, phase, stride


def _walking_arms(phase, stride):
    """Arm angles (T, n, 6) swinging against the legs; bent at the elbows when running."""
    s = np.sin(phase)
    run = np.clip((stride - 1.0) / 0.4, 0.0, 1.0)
    amp = (0.35 + 0.3 * run) * np.minimum(stride, 1.0)
    return np.stack(
        [
            0.05 - amp * s, 0.05 + amp * s,
            0.25 + 1.15 * run, 0.25 + 1.15 * run,
            np.full_like(s, 0.1), np.full_like(s, 0.1),
        ],
        -1,
    )  # fmt: skip


def _talking_arms(t_sec, n, rng):
    """Arm angles (T, n, 6) of people gesturing, two random frequencies and phases each."""
    f1, f2 = rng.uniform(0.6, 1.2, n), rng.uniform(0.9, 1.6, n)
    ph1, ph2 = rng.uniform(0, 2 * np.pi, n), rng.uniform(0, 2 * np.pi, n)
    tt = t_sec[:, None]
    g1 = np.sin(2 * np.pi * f1 * tt + ph1)
    g2 = np.sin(2 * np.pi * f2 * tt + ph2)
    return np.stack(
        [
            0.35 + 0.25 * g2, 0.55 + 0.35 * g1,
            1.2 + 0.3 * g1, 1.35 + 0.45 * g2,
            0.15 + 0.1 * g2, 0.2 + 0.15 * g1,
        ],
        -1,
    )  # fmt: skip


def arm_angles(style, phase, stride, gesture, t_sec, rng):
    """Arm angles (T, n, 6): idle posture, walking swing and talking gestures blended.

    Parameters
    ----------
    style : array of int (n,)
        Each person's idle posture, a row of :data:`IDLE_POSTURES`.
    phase, stride : array (T, n)
        The walking animation.
    gesture : array (T, n)
        How much each person gestures (0..1).
    t_sec : array (T,)
        Time of each frame, seconds.
    rng : numpy Generator
        Draws the gestures' frequencies and phases.
    """
    T = phase.shape[0]
    idle = IDLE_POSTURES[style][None].repeat(T, 0)
    w = np.clip(stride / 0.5, 0.0, 1.0)[..., None]
    arms = (1 - w) * idle + w * _walking_arms(phase, stride)
    if np.any(gesture > 0):
        g = np.clip(gesture, 0.0, 1.0)[..., None] * (1 - w)
        arms = (1 - g) * arms + g * _talking_arms(t_sec, phase.shape[1], rng)
    return arms
