"""One evaluation protocol for every gaze policy: trained agents and handcrafted rules alike.

A policy runs for a fixed number of vector steps from ``env.reset(seed=seed)``, so that every
policy meets the same people, speech and noise draws (the simulator draws the same random
numbers whatever the head does): the episodes of two policies are paired, and Table 3.5's
numbers are mean rewards per step, R_t of eq. (3.1).

The policy protocol
-------------------
A policy acts in all ``env.num_envs`` environments at once:

``act(obs, info) -> actions``
    Required: the actions (int array (n_envs,)) after observing ``obs``; ``info`` is the last
    step's (the simulator's ground truth: handcrafted policies do not read it).
``reset(obs)``
    Optional: called once with the first observation, after ``env.reset``.
``reset_done(mask)``
    Optional: called after a step where the episodes of ``mask`` (bool (n_envs,)) ended, so
    that a policy with memory starts each new episode afresh, as it started the first one
    (the environments reset themselves in the same step, :mod:`.contract`).
``act_target(obs, info) -> targets``
    Needed for ``speed="infinite"`` only: the head orientations (n_envs, 2) to jump to with
    ``env.step_to`` (§3.6.5).

``bind(env)``
    Optional: called once before the run with the environment, whose ``view_half`` and
    ``step_size`` (field units) a handcrafted rule reads (the recorded environment's differ
    from the simulator's).

A trained :class:`~.dqn.Agent` is accepted too (anything with a ``policy(n_envs)`` method): its
:class:`~.greedy.GreedyPolicy` acts, which restarts its observation windows itself at episode
ends.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from tqdm.auto import tqdm

from ..validation import check_choice, check_int

__all__ = ["SPEEDS", "Evaluation", "evaluate"]

#: Head speeds of Table 3.5: one unit action per step (``env.step``), or a jump (``env.step_to``).
SPEEDS: tuple[str, ...] = ("equal", "infinite")


@dataclass(frozen=True)
class Evaluation:
    """What :func:`evaluate` measured: every step of every environment, and its means.

    Attributes
    ----------
    policy : str
        The policy's ``name`` (its class name without one).
    speed : {"equal", "infinite"}
    rewards : float array (steps, n_envs)
        R_t of eq. (3.1) per step and environment.
    faces_per_step : float array (steps, n_envs)
        F_{t+1}, the faces detected (from ``info["faces"]``; NaN where the environment does not
        report them).
    speaker_per_step : bool array (steps, n_envs)
        Σ_{t+1}, a detected speech source in view (``info["speaker_in_view"]``; False where not
        reported).
    episodes : int
        Episodes that ended during the run.
    """

    policy: str
    speed: str
    rewards: np.ndarray = field(repr=False)
    faces_per_step: np.ndarray = field(repr=False)
    speaker_per_step: np.ndarray = field(repr=False)
    episodes: int

    @property
    def steps(self) -> int:
        """Vector steps run."""
        return self.rewards.shape[0]

    @property
    def n_envs(self) -> int:
        """Environments run at once."""
        return self.rewards.shape[1]

    @property
    def reward_per_env(self) -> np.ndarray:
        """Mean reward per step of each environment, (n_envs,)."""
        return self.rewards.sum(axis=0) / self.steps

    @property
    def faces_per_env(self) -> np.ndarray:
        """Mean faces in view per step of each environment, (n_envs,)."""
        return self.faces_per_step.sum(axis=0) / self.steps

    @property
    def speaker_per_env(self) -> np.ndarray:
        """Fraction of steps with a speaker in view, per environment, (n_envs,)."""
        return self.speaker_per_step.sum(axis=0) / self.steps

    @property
    def reward(self) -> float:
        """Mean reward per step over all environments and steps (Table 3.5's number)."""
        return float(self.rewards.sum(axis=0).sum() / self.rewards.size)

    @property
    def faces(self) -> float:
        """Mean faces in view per step (NaN when the environment does not report them)."""
        return float(self.faces_per_step.sum(axis=0).sum() / self.rewards.size)

    @property
    def speaker_in_view(self) -> float:
        """Fraction of the steps with a detected speaker in view."""
        return float(self.speaker_per_step.sum(axis=0).sum() / self.rewards.size)

    def as_dict(self) -> dict:
        """The means and the run's labels, as one table row."""
        return {
            "policy": self.policy,
            "speed": self.speed,
            "steps": self.steps,
            "n_envs": self.n_envs,
            "reward": self.reward,
            "faces": self.faces,
            "speaker_in_view": self.speaker_in_view,
            "episodes": self.episodes,
        }


def _ended(info: dict, terminated, truncated) -> np.ndarray:
    """The environments whose episode ended at this step."""
    done = info.get("_final_obs")
    if done is None:
        done = np.logical_or(terminated, truncated)
    return np.asarray(done, dtype=bool)


def evaluate(
    policy, env, steps: int, seed: int | None = 0, speed: str = "equal", progress: bool = False
) -> Evaluation:
    """Run ``policy`` on the vector ``env`` for ``steps`` vector steps (Table 3.5's protocol).

    Parameters
    ----------
    policy : policy or Agent
        Following the policy protocol (module docstring), or a trained agent.
    env : gymnasium.vector.VectorEnv
        A gaze environment (:mod:`.contract`): ``reset``, ``step`` (and ``step_to`` for the
        infinite speed), ending episodes marked in ``info["_final_obs"]`` (or by
        ``terminated | truncated``).
    steps : int
        Vector steps: ``steps · env.num_envs`` transitions in all.
    seed : int, optional
        Passed to ``env.reset`` once: the same seed gives every policy the same episodes (a
        policy keeps its own generator).
    speed : {"equal", "infinite"}
        *equal*: ``env.step(policy.act(obs, info))``; *infinite*:
        ``env.step_to(policy.act_target(obs, info))`` (§3.6.5).
    progress : bool
        Show a ``tqdm.auto`` progress bar.

    Returns
    -------
    Evaluation
    """
    steps = check_int(steps, "steps", low=1)
    check_choice(speed, "speed", SPEEDS)
    n = env.num_envs
    if callable(getattr(policy, "policy", None)):  # a trained agent: its greedy policy
        policy = policy.policy(n)
    if callable(getattr(policy, "bind", None)):  # a handcrafted rule: the env's view and steps
        policy.bind(env)
    act = policy.act if speed == "equal" else policy.act_target
    command = env.step if speed == "equal" else env.step_to
    reset_done = getattr(policy, "reset_done", None)
    name = getattr(policy, "name", type(policy).__name__)
    rewards = np.zeros((steps, n))
    faces = np.full((steps, n), np.nan)
    speaker = np.zeros((steps, n), dtype=bool)
    episodes = 0
    obs, info = env.reset(seed=seed)
    if callable(getattr(policy, "reset", None)):
        policy.reset(obs)
    for t in tqdm(range(steps), desc=f"{name} ({speed})", disable=not progress):
        obs, reward, terminated, truncated, info = command(act(obs, info))
        rewards[t] = reward
        if "faces" in info:
            faces[t] = info["faces"]
        if "speaker_in_view" in info:
            speaker[t] = info["speaker_in_view"]
        ended = _ended(info, terminated, truncated)
        if ended.any():
            episodes += int(ended.sum())
            if reset_done is not None:
                reset_done(ended)
    return Evaluation(name, speed, rewards, faces, speaker, episodes)
