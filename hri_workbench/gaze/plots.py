"""The figures of notebook 03.

Episodes of the simulated environment (Fig. A.1's fields, as in Fig. 3.3), the training curves of
Figs. 3.4 and 3.5, the α of eq. (3.1), the NAO camera.

:func:`draw_frame` draws one :meth:`~.env.SimulatedGazeEnv.snapshot`: the people's field
[−ξ, ξ]² (black), the reachable field [−1, 1]² (blue), the camera's view F_t (red), each
person's skeleton (detected landmarks filled, the others hollow; faces larger), speakers ringed
and the detected speech sources as circles at the top of their audio column. :func:`record`
runs a policy and keeps the snapshots; :func:`frame_strip` and :func:`animate` show them.
:func:`training_curves` (Fig. 3.4) and :func:`landmark_curves` (Fig. 3.5) plot the mean reward
during training over runs, :func:`speaker_weight_bars` the reward F + α Σ for an α,
:func:`camera_strip` the NAO head camera's images of an episode (Fig. 3.7);
:func:`draw_recorded_frame` and :func:`recorded_strip` a recorded episode (Fig. 3.6).
"""

from __future__ import annotations

import re

import matplotlib.patches as mpatches
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.animation import FuncAnimation

from .contract import REWARDS
from .geometry import FACE

# the skeleton's bones in the COCO order of geometry.LANDMARKS
BONES = (
    (0, 1), (1, 2), (2, 3), (3, 4), (1, 5), (5, 6), (6, 7), (1, 8), (8, 9), (9, 10),
    (1, 11), (11, 12), (12, 13), (0, 14), (14, 16), (0, 15), (15, 17),
)  # fmt: skip
PERSON_COLOURS = ("tab:orange", "tab:green", "tab:purple")


def draw_frame(ax, snap: dict, title: str | None = None):
    """Draw one snapshot on ``ax`` (a matplotlib Axes); returns ``ax``."""
    ax.clear()
    xi = snap["xi"]
    ax.add_patch(mpatches.Rectangle((-xi, -xi), 2 * xi, 2 * xi, fill=False, ec="black", lw=1))
    ax.add_patch(mpatches.Rectangle((-1, -1), 2, 2, fill=False, ec="tab:blue", lw=1, ls="--"))
    (tu, tv), (hu, hv) = snap["theta"], snap["view_half"]
    ax.add_patch(mpatches.Rectangle((tu - hu, tv - hv), 2 * hu, 2 * hv, fill=False, ec="red", lw=2))
    face = np.zeros(snap["landmarks"].shape[1], dtype=bool)
    face[list(FACE)] = True
    for n, (pts, vis, det) in enumerate(
        zip(snap["landmarks"], snap["visible"], snap["detected"], strict=True)
    ):
        colour = PERSON_COLOURS[n % len(PERSON_COLOURS)]
        for a, b in BONES:
            if vis[a] and vis[b]:
                ax.plot(pts[[a, b], 0], pts[[a, b], 1], color=colour, lw=1, alpha=0.6)
        size = np.where(face, 28, 12)
        ax.scatter(*pts[vis & det].T, s=size[vis & det], color=colour, zorder=3)
        ax.scatter(*pts[vis & ~det].T, s=size[vis & ~det], facecolors="none", edgecolors=colour)
        if snap["speaking"][n]:
            ax.scatter(*snap["heads"][n], s=300, facecolors="none", edgecolors="k", lw=1.5)
    for u, _v in snap["sources"]:
        ax.scatter([u], [1.0], s=90, facecolors="none", edgecolors="tab:red", marker="o", lw=1.5)
    ax.set_xlim(-xi - 0.05, xi + 0.05)
    ax.set_ylim(-xi - 0.05, xi + 0.05)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=8)
    return ax


def record(env, policy=None, steps: int = 40, seed: int = 0, speed: str = "equal") -> list:
    """Run environment 0 of ``env`` for ``steps`` steps and keep its snapshots.

    ``env`` is a :class:`~.env.SimulatedGazeEnv` or a :class:`~.recorded.RecordedGazeEnv`;
    each snapshot has the step's reward under
    ``"reward"``.

    ``policy`` is an object with ``reset(obs)`` and ``act(obs, info)`` (a trained agent's
    policy or a handcrafted one, which has ``act_target`` for ``speed="infinite"``); None
    draws random actions.
    """
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed)
    if policy is not None:
        policy.reset(obs)
    frames = [dict(env.snapshot(0), reward=np.nan)]
    for _ in range(steps):
        if policy is None:
            obs, reward, _, trunc, info = env.step(rng.integers(0, 5, env.num_envs))
        elif speed == "infinite":
            obs, reward, _, trunc, info = env.step_to(policy.act_target(obs, info))
        else:
            obs, reward, _, trunc, info = env.step(policy.act(obs, info))
        if trunc[0]:
            break
        frames.append(dict(env.snapshot(0), reward=float(reward[0])))
    return frames


def frame_strip(frames: list, every: int = 5, columns: int = 6):
    """A row of frames (Fig. 3.3); returns the matplotlib Figure."""
    chosen = frames[::every][:columns]
    fig, axes = plt.subplots(1, len(chosen), figsize=(2.2 * len(chosen), 2.4))
    for ax, snap in zip(np.atleast_1d(axes), chosen, strict=True):
        draw_frame(ax, snap, title=f"t = {snap['t']}, R = {snap['reward']:.0f}")
    fig.tight_layout()
    return fig


def animate(frames: list, interval: int = 200):
    """A matplotlib ``FuncAnimation`` of the frames (show it with :func:`animation_html`)."""
    fig, ax = plt.subplots(figsize=(4, 4))

    def update(i):
        snap = frames[i]
        draw_frame(ax, snap, title=f"t = {snap['t']}  reward {snap['reward']:.0f}")
        return ()

    anim = FuncAnimation(fig, update, frames=len(frames), interval=interval, blit=False)
    plt.close(fig)
    return anim


# matplotlib's player draws its buttons with Font Awesome icons fetched from a CDN, which an
# offline machine cannot reach (empty buttons and a failed request): the same buttons as text
_PLAYER_ICONS = {
    "fa fa-fast-backward": "⏮",
    "fa fa-step-backward": "⏪",
    "fa fa-play fa-flip-horizontal": "◀",
    "fa fa-pause": "⏸",
    "fa fa-play": "▶",
    "fa fa-step-forward": "⏩",
    "fa fa-fast-forward": "⏭",
    "fa fa-minus": "−",
    "fa fa-plus": "+",
}
_ICON = re.compile(r'<i class="(fa [^"]+)"></i>')
_FONT_AWESOME = re.compile(r"<link[^>]*font-awesome[^>]*>", re.DOTALL)


def animation_html(animation) -> str:
    """The animation's JavaScript player (``to_jshtml``) as HTML that needs no network.

    matplotlib's player links Font Awesome from a CDN for its buttons; here the link is dropped
    and each button shows a text symbol instead.
    """
    html = _FONT_AWESOME.sub("", animation.to_jshtml())
    return _ICON.sub(lambda m: _PLAYER_ICONS.get(m.group(1), "·"), html)


def _mean_curve(runs) -> pd.Series:
    """The mean over runs of the training reward (:attr:`~.dqn.Agent.history`), by step."""
    curves = pd.concat([r.agent.history.set_index("step")["reward"] for r in runs], axis=1)
    return curves.mean(axis=1)


def training_curves(runs):
    """Fig. 3.4: the mean reward per step during training of every network.

    One panel per reward (``runs``: :func:`~.experiments.run_table_3_4`'s :class:`~.runs.Runs`);
    returns the Figure.
    """
    fig, axes = plt.subplots(1, len(REWARDS), figsize=(10, 3.2), sharex=True)
    for ax, reward in zip(axes, REWARDS, strict=True):
        for settings, trained in runs:
            if settings["reward"] == reward:
                curve = _mean_curve(trained)
                ax.plot(curve.index, curve.to_numpy(), label=settings["net"])
        ax.set_title(f"Fig. 3.4: {reward} reward during training")
        ax.set_xlabel("environment steps")
        ax.set_ylabel("mean reward per step")
    axes[0].legend()
    return fig


def landmark_curves(runs):
    """Fig. 3.5: LFNet's training curves, full-body landmarks against faces only.

    Full body solid, faces only dashed, per reward (``runs``: what
    :func:`~.experiments.run_figure_3_5` returns); returns the Figure.
    """
    fig, ax = plt.subplots(figsize=(6, 3.2))
    for settings, trained in runs:
        landmarks, reward = settings.get("landmarks", "body"), settings["reward"]
        curve = _mean_curve(trained)
        ax.plot(
            curve.index,
            curve.to_numpy(),
            ls="-" if landmarks == "body" else "--",
            color="tab:blue" if reward == "face" else "tab:red",
            label=f"{reward} reward, {landmarks}",
        )
    ax.set_xlabel("environment steps")
    ax.set_ylabel("mean reward per step")
    ax.set_title("Fig. 3.5: full-body landmarks (solid) vs faces only (dashed)")
    ax.legend(fontsize=8)
    return fig


def speaker_weight_bars(terms: dict, alpha: float = 1.0):
    """The reward F + α Σ of eq. (3.1) per policy, stacked.

    From the terms each achieved (:func:`~.experiments.speaker_terms`); returns the Figure.
    """
    names = list(terms)
    faces = np.array([terms[n][0] for n in names])
    speaker = np.array([terms[n][1] for n in names])
    fig, ax = plt.subplots(figsize=(5, 2.8))
    ax.bar(names, faces, label="faces F")
    ax.bar(names, alpha * speaker, bottom=faces, label="α · speaker in view Σ")
    ax.set_ylabel("mean reward per step")
    ax.set_title(f"R = F + {alpha:.2f} Σ (eq. 3.1)")
    ax.legend(fontsize=8)
    return fig


def camera_strip(recording: dict, count: int = 6):
    """Fig. 3.7: a recorded NAO episode's head-camera images, with their scene times.

    ``count`` images, evenly spread (``recording`` from :func:`~.experiments.run_transfer`); returns
    the Figure.
    """
    images, frames = recording["images"], recording["frames"]
    picks = np.linspace(0, len(images) - 1, count).astype(int)
    fig, axes = plt.subplots(1, len(picks), figsize=(2.4 * len(picks), 2.1))
    for ax, i in zip(np.atleast_1d(axes), picks, strict=True):
        ax.imshow(images[i])
        ax.set_title(f"t = {frames[i]['time']:.1f} s", fontsize=8)
        ax.axis("off")
    return fig


def draw_recorded_frame(ax, snap: dict, title: str | None = None):
    """Fig. 3.6: one :meth:`~.recorded.RecordedGazeEnv.snapshot` in the frame's pixels.

    The whole recorded frame (grey; the data hold no pixels, the people are drawn by their
    detected landmarks as coloured skeletons, faces larger), the speech grid superimposed on it
    (the K × L audio cells over the frame; lit cells in red), the detected speech directions
    (red circles) and the robot's camera window (red). Returns ``ax``.
    """
    ax.clear()
    w, h = snap["size"]
    ax.add_patch(mpatches.Rectangle((0, 0), w, h, color="0.85", zorder=0))
    audio = np.asarray(snap["audio"])
    K, L = audio.shape
    for k in range(K):
        for l in range(L):  # noqa: E741
            lit = bool(audio[k, l])
            ax.add_patch(
                mpatches.Rectangle(
                    (k * w / K, l * h / L), w / K, h / L, fill=lit, color="tab:red",
                    alpha=0.25 if lit else 0.3, lw=0.5, zorder=1,
                )
            )  # fmt: skip
    face = np.zeros(snap["landmarks"].shape[1], dtype=bool)
    face[list(FACE)] = True
    colours = plt.get_cmap("tab10").colors
    for n, (pts, det) in enumerate(zip(snap["landmarks"], snap["detected"], strict=True)):
        colour = colours[n % len(colours)]
        for a, b in BONES:
            if det[a] and det[b]:
                ax.plot(pts[[a, b], 0], pts[[a, b], 1], color=colour, lw=1.5, zorder=2)
        size = np.where(face, 14, 6)
        ax.scatter(*pts[det].T, s=size[det], color=colour, zorder=3)
    src = snap["sources"][~np.isnan(snap["sources"][:, 0])]
    if len(src):
        ax.scatter(*src.T, s=120, facecolors="none", edgecolors="tab:red", lw=1.5, zorder=4)
    x, y, ww, wh = snap["window"]
    ax.add_patch(mpatches.Rectangle((x, y), ww, wh, fill=False, ec="red", lw=2.5, zorder=5))
    ax.set_xlim(0, w)
    ax.set_ylim(h, 0)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=8)
    return ax


def recorded_strip(frames: list, count: int = 4):
    """Fig. 3.6: ``count`` frames of a recorded episode (:func:`record`'s snapshots).

    Spread over the episode, from its faceless start; returns the Figure.
    """
    idx = np.unique(np.linspace(0, len(frames) - 1, count).round().astype(int))
    fig, axes = plt.subplots(1, len(idx), figsize=(3.4 * len(idx), 2.5))
    for ax, i in zip(np.atleast_1d(axes), idx, strict=True):
        snap = frames[i]
        reward = "" if np.isnan(snap["reward"]) else f", R = {snap['reward']:.0f}"
        draw_recorded_frame(ax, snap, title=f"{snap['sequence']}, t = {snap['t']}{reward}")
    fig.tight_layout()
    return fig
