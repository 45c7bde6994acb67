"""How the gaze settings differ, as their observations show it: simulated, recorded, NAO.

The simulation-trained agents did not beat Ban + Body in the NAO scene; the explanation offered
was the scene's geometry (NAO's pitch range covers only a band of the simulator's field, and
real-sized people put their faces near its top). :func:`observation_stats` tests it from what
the robot observes, the same way in every environment (through the contract only,
:mod:`.contract`): a policy (random actions by default) runs on seeded episodes and every step's
face cells are placed in the motor field (θ plus the cell's centre, :func:`~.geometry.
cell_centres` with the environment's view), so that the distributions of where faces are seen,
how often one is in view, and how many speech sources are heard can be set side by side
(:func:`compare_settings`).

Domain randomisation (:class:`~.config.PeopleConfig`'s ``head_band``, off by default) draws the
people's head heights of each episode from a band of the field, as the NAO scene has them.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..validation import check_int
from . import geometry as geo
from .policies import face_cells

__all__ = ["compare_settings", "observation_stats"]

_QUANTILES = (0.1, 0.5, 0.9)


def observation_stats(env, steps: int, seed: int = 0, policy=None) -> dict:
    """What the robot observes in ``env`` over ``steps`` vector steps of ``policy``.

    Parameters
    ----------
    env : gaze vector environment
        Any environment of the contract (``env.view_half`` is read where it has one, the
        simulator's :data:`~.geometry.VIEW_HALF` otherwise, as for NAO, whose camera it is).
    steps : int
    seed : int
        ``env.reset(seed=seed)``; the random actions are drawn from ``seed`` too.
    policy : optional
        An object with ``act(obs, info)``; uniformly random actions by default.

    Returns
    -------
    dict
        ``face_in_view`` (fraction of steps with a face detected), ``faces`` (mean per step),
        ``speaker_in_view`` (fraction), ``sources`` (mean lit audio columns per step),
        ``face_u`` / ``face_v`` (10 %, 50 %, 90 % quantiles of the motor-field positions of
        the face cells seen), ``theta_v`` (1 % and 99 % quantiles of the head's v: the band it
        reaches), ``face_v_values`` (every face cell's v, for histograms) and ``steps``.
    """
    steps = check_int(steps, "steps", low=1)
    rng = np.random.default_rng(seed)
    view_half = np.asarray(getattr(env, "view_half", geo.VIEW_HALF), dtype=np.float64)
    obs, info = env.reset(seed=seed)
    if policy is not None and callable(getattr(policy, "reset", None)):
        policy.reset(obs)
    faces, speaker, sources, thetas, positions = [], [], [], [], []
    for _ in range(steps):
        if policy is None:
            actions = rng.integers(0, len(geo.ACTIONS), env.num_envs)
        else:
            actions = policy.act(obs, info)
        obs, _, _, _, info = env.step(actions)
        theta = np.asarray(obs["motor"], dtype=np.float64)
        mask = face_cells(obs["visual"])  # (n, K, L)
        centres = geo.cell_centres(theta, mask.shape[1:3], view_half)
        positions.append(centres[mask])
        faces.append(np.asarray(info["faces"], dtype=np.float64))
        speaker.append(np.asarray(info["speaker_in_view"], dtype=bool))
        sources.append(np.asarray(obs["audio"]).astype(bool).any(axis=2).sum(axis=1))
        thetas.append(theta)
    faces, speaker = np.concatenate(faces), np.concatenate(speaker)
    pos = np.concatenate(positions) if positions else np.zeros((0, 2))
    theta = np.concatenate(thetas)

    def q(values, qs=_QUANTILES):
        return [float(v) for v in np.quantile(values, qs)] if len(values) else [np.nan] * len(qs)

    return {
        "steps": len(faces),
        "face_in_view": float((faces > 0).mean()),
        "faces": float(faces.mean()),
        "speaker_in_view": float(speaker.mean()),
        "sources": float(np.concatenate(sources).mean()),
        "face_u": q(pos[:, 0]),
        "face_v": q(pos[:, 1]),
        "theta_v": q(theta[:, 1], (0.01, 0.99)),
        "face_v_values": pos[:, 1],
    }


def compare_settings(stats: dict) -> pd.DataFrame:
    """Settings side by side: ``{name: observation_stats(...)}`` → one row per setting."""
    rows = {}
    for name, s in stats.items():
        rows[name] = {
            "face in view": s["face_in_view"],
            "faces / step": s["faces"],
            "speaker in view": s["speaker_in_view"],
            "lit audio columns / step": s["sources"],
            "face u (10/50/90 %)": " / ".join(f"{v:.2f}" for v in s["face_u"]),
            "face v (10/50/90 %)": " / ".join(f"{v:.2f}" for v in s["face_v"]),
            "head v reached (1/99 %)": " / ".join(f"{v:.2f}" for v in s["theta_v"]),
            "steps": s["steps"],
        }
    return pd.DataFrame(rows).T


# --------------------------------------------------------------------------------------------
# training for the NAO scene, and the transfer table

#: NAO's reachable head pitch in field units (−HeadPitch / 90°): the band :func:`nao_range`
#: randomises the simulator over.
NAO_REACH_V = (-0.33, 0.43)


def nao_range(stats: dict | None = None) -> dict:
    """The simulator's settings randomised over the range the NAO scene covers.

    ``PeopleConfig(head_band=..., size_range=...)`` and ``SimulatedGazeEnv(reach_v=...)``
    keyword arguments: heads in the band where NAO sees faces (the 10–90 % quantiles of
    ``stats["face_v"]`` from :func:`observation_stats` in the NAO scene, widened by 0.1 on both
    sides; (0.0, 0.5) without ``stats``), people of apparent heights 0.3–0.9 field units (a
    1.7 m person 1–3.5 m from NAO) and the head's v within NAO's pitch range.
    """
    band = (0.0, 0.5)
    if stats is not None and np.isfinite(stats["face_v"]).all():
        band = (float(stats["face_v"][0]) - 0.1, float(stats["face_v"][-1]) + 0.1)
    return {"head_band": band, "size_range": (0.3, 0.9), "reach_v": NAO_REACH_V}


def train_randomised(reward: str, sizes, seed: int = 0, stats: dict | None = None, **overrides):
    """LFNet trained in the simulator randomised over NAO's range (:func:`nao_range`)."""
    from dataclasses import replace

    from .config import PeopleConfig
    from .dqn import DQNConfig, train_dqn
    from .env import SimulatedGazeEnv

    settings = nao_range(stats)
    people = replace(
        PeopleConfig(), head_band=settings["head_band"], size_range=settings["size_range"]
    )
    cfg = DQNConfig(
        total_steps=sizes.train_steps,
        learning_starts=sizes.learning_starts,
        n_envs=sizes.n_envs,
        net="LFNet",
        seed=seed,
        **overrides,
    )
    env = SimulatedGazeEnv(
        cfg.n_envs, reward, episode_steps=sizes.episode_steps, people=people, seed=seed,
        reach_v=settings["reach_v"],
    )  # fmt: skip
    return train_dqn(env, cfg)


def fine_tune_in_nao(agent, reward: str, steps: int, seed: int = 0, episode_steps: int = 100):
    """Continue an agent's DQN training in the NAO scene for ``steps`` steps (one scene).

    The agent's network and settings, ε from 0.1 (the end of its schedule) staying there, the
    learning starting after 500 transitions (or a fifth of ``steps``). Returns a new Agent.
    """
    import copy
    from dataclasses import replace

    from .dqn import train_dqn
    from .nao.env import NaoGazeEnv

    cfg = replace(
        agent.config,
        total_steps=int(steps),
        n_envs=1,
        seed=seed,
        eps_start=agent.config.eps_end,
        learning_starts=min(500, max(1, int(steps) // 5)),
        progress=False,
    )
    env = NaoGazeEnv(reward=reward, episode_steps=episode_steps)
    try:
        return train_dqn(env.as_vector(), cfg, net=copy.deepcopy(agent.net))
    finally:
        env.close()


def nao_table(policies: dict, reward: str, episodes: int, steps: int, seed: int = 10_000):
    """Every policy on the same seeded NAO episodes (seeds ``seed + e``), at equal speed.

    Parameters
    ----------
    policies : dict
        Name → a trained Agent or a policy factory (a callable giving a fresh policy, e.g.
        ``lambda: BanBody(seed=0)``).
    reward : {"face", "speaker"}
    episodes, steps : int
        Episodes, and steps per episode.

    Returns
    -------
    (pandas.DataFrame, dict)
        One row per policy (mean reward per step, its standard error over episodes, faces,
        speaker in view); the per-episode rewards by name (paired: same episodes).
    """
    from .evaluation import evaluate
    from .nao.env import NaoGazeEnv

    env = NaoGazeEnv(reward=reward, episode_steps=steps)
    per_episode: dict[str, np.ndarray] = {}
    faces: dict[str, list] = {}
    try:
        vec = env.as_vector()
        for name, make in policies.items():
            scores, f = [], []
            for e in range(episodes):
                policy = make.policy(1) if hasattr(make, "policy") else make()
                ev = evaluate(policy, vec, steps, seed=seed + e)
                scores.append(ev.reward)
                f.append(ev.faces)
            per_episode[name] = np.array(scores)
            faces[name] = f
    finally:
        env.close()
    rows = {
        name: {
            "reward": float(s.mean()),
            "standard error": float(s.std(ddof=1) / np.sqrt(len(s))) if len(s) > 1 else np.nan,
            "faces": float(np.mean(faces[name])),
            "episodes": len(s),
        }
        for name, s in per_episode.items()
    }
    return pd.DataFrame(rows).T, per_episode


def episodes_needed(differences, gap: float = 0.05, power: float = 0.8, alpha: float = 0.05):
    """Paired episodes for a one-sided test to detect a mean ``gap`` with ``power``.

    The normal approximation n = ((z_α + z_β) σ_d / gap)², σ_d the standard deviation of the
    per-episode differences of a pilot (``differences``).
    """
    from scipy.stats import norm

    sd = float(np.std(np.asarray(differences, dtype=float), ddof=1))
    z = norm.ppf(1 - alpha) + norm.ppf(power)
    return int(np.ceil((z * sd / gap) ** 2)), sd
