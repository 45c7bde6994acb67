"""Checks of notebook ``exercises/03_gaze_control_exercises`` (thesis §3.3, §3.5–3.6.3).

- :func:`check_gaze_reward` — the reward R_t = F_{t+1} + α Σ_{t+1} of eq. 3.1;
- :func:`check_epsilon` — the ε-greedy schedule of §3.6.3;
- :func:`check_equal_speed_action` — the unit action towards a target, the *equal speed* of the
  handcrafted policies of Table 3.5 (§3.6.5);
- :func:`check_dqn_targets` — the targets Y of the DQN loss, eq. 3.5.

The expected actions are :func:`hri_workbench.gaze.geometry.action_towards`'s; the expected
rewards are those of :class:`hri_workbench.gaze.SimulatedGazeEnv` on a few random
steps, the schedule is :meth:`hri_workbench.gaze.dqn.DQNConfig.epsilon`, and the targets are
computed as :func:`hri_workbench.gaze.dqn._gradient_step` computes them (in torch).
"""

from __future__ import annotations

import numpy as np
import torch

from ..gaze.dqn import DQNConfig
from ..gaze.env import SimulatedGazeEnv
from ..gaze.geometry import STEP, action_towards
from . import solutions
from .checking import Case, Mistake, run_check

__all__ = [
    "check_dqn_targets",
    "check_epsilon",
    "check_equal_speed_action",
    "check_gaze_reward",
    "env_rewards",
]


def env_rewards(reward: str, n_envs: int = 8, steps: int = 6, seed: int = 3):
    """(faces, speaker_in_view, α, rewards) of each step of random actions in the simulator."""
    env = SimulatedGazeEnv(n_envs=n_envs, reward=reward, seed=seed)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(steps):
        _, rewards, _, _, info = env.step(rng.integers(0, 5, size=n_envs))
        out.append((info["faces"].copy(), info["speaker_in_view"].copy(), env.alpha, rewards))
    return out


def _reward_cases() -> list[Case]:
    cases = [
        Case(
            "no face, a speaker in view, α = 1 (the speaker term alone)",
            (np.array([0, 0]), np.array([True, False]), 1.0),
            np.array([1.0, 0.0]),
        ),
        Case(
            "three faces, α = 0 (Face_reward)",
            (np.array([3]), np.array([True]), 0.0),
            np.array([3.0]),
        ),
    ]
    for kind in ("speaker", "face"):
        for t, (faces, speaker, alpha, rewards) in enumerate(env_rewards(kind)[::2]):
            cases.append(
                Case(
                    f"{kind} reward, step {2 * t + 1} of 8 simulated environments",
                    (faces, speaker, alpha),
                    rewards,
                )
            )
    return cases


def _reward_faces_only(faces, speaker_in_view, alpha):
    return np.asarray(faces, dtype=float)


def _reward_or(faces, speaker_in_view, alpha):
    return (np.asarray(faces) > 0) + alpha * np.asarray(speaker_in_view, dtype=float)


_REWARD_MISTAKES = (
    Mistake(
        "your reward forgets the speaker term: eq. 3.1 is R_t = F_{t+1} + α Σ_{t+1}, Σ = 1 when "
        "a speaker is in the field of view",
        _reward_faces_only,
    ),
    Mistake(
        "F_{t+1} is the *number* of faces in view, not whether there is one",
        _reward_or,
    ),
)

_REWARD_HINT = (
    "eq. 3.1: R_t = F_{t+1} + α Σ_{t+1}, with F the number of faces seen and Σ 1 (True) when "
    "a speaker is in the field of view; one reward per environment"
)


def check_gaze_reward(fn) -> bool:
    """Check ``fn(faces, speaker_in_view, alpha) -> rewards`` (eq. 3.1), one per environment.

    Compared with the rewards of :class:`hri_workbench.gaze.SimulatedGazeEnv` (Face_reward and
    Speaker_reward) on random steps, and on hand-made cases.
    """
    return run_check(
        "check_gaze_reward",
        fn,
        _reward_cases(),
        hint=_REWARD_HINT,
        arg_names=("faces", "speaker_in_view", "alpha"),
        mistakes=_REWARD_MISTAKES,
    )


# --------------------------------------------------------------------------------------------


def _epsilon_cases() -> list[Case]:
    cases = []
    for total, step in (
        (150_000, 0),
        (150_000, 60_000),
        (150_000, 120_000),
        (150_000, 149_999),
        (1_000, 200),
        (1_000, 5_000),
    ):
        config = DQNConfig(total_steps=total, learning_starts=0, progress=False)
        cases.append(Case(f"step {step} of {total}", (step, total), config.epsilon(step)))
    return cases


def _epsilon_over_all_steps(step, total_steps, eps_start=0.9, eps_end=0.1, fraction=0.8):
    return eps_start + min(step / total_steps, 1.0) * (eps_end - eps_start)


def _epsilon_unclamped(step, total_steps, eps_start=0.9, eps_end=0.1, fraction=0.8):
    return eps_start + step / (fraction * total_steps) * (eps_end - eps_start)


_EPSILON_MISTAKES = (
    Mistake(
        "ε reaches 0.1 after 80 % of the steps (120 000 of 150 000, §3.6.3), not at the end",
        _epsilon_over_all_steps,
    ),
    Mistake("after 80 % of the steps ε stays at 0.1: clamp the progress at 1", _epsilon_unclamped),
)

_EPSILON_HINT = (
    "§3.6.3: ε goes linearly from 0.9 at step 0 to 0.1 at step 0.8 · total_steps, and stays "
    "at 0.1 afterwards"
)


def check_epsilon(fn) -> bool:
    """Check ``fn(step, total_steps) -> ε`` against ``hw.gaze.dqn.DQNConfig.epsilon`` (§3.6.3)."""
    return run_check(
        "check_epsilon",
        fn,
        _epsilon_cases(),
        hint=_EPSILON_HINT,
        arg_names=("step", "total_steps"),
        mistakes=_EPSILON_MISTAKES,
    )


# --------------------------------------------------------------------------------------------


def _action_cases() -> list[Case]:
    step = np.asarray(STEP, dtype=float)
    setups = [
        ("the target is to the right", (0.0, 0.0), (0.5, 0.0)),
        ("the target is below", (0.2, 0.3), (0.2, -0.4)),
        ("up and a little left: the larger offset *in steps* wins", (0.0, 0.0), (-0.12, 0.1)),
        ("a tie in steps goes horizontal", (0.0, 0.0), tuple(-2 * step)),
        ("within half a step on both axes: stay", (0.1, 0.1), tuple(0.1 + 0.4 * step)),
        ("exactly half a step away: stay", (0.0, 0.0), (0.5 * step[0], 0.0)),
        ("the head at the field's edge, the target beyond it", (1.0, -1.0), (1.3, -1.0)),
    ]
    return [
        Case(
            name,
            (np.array(theta), np.array(target), step),
            int(action_towards(np.array(theta), np.array(target), step)),
        )
        for name, theta, target in setups
    ]


def _action_unscaled(theta, target, step):
    return solutions.equal_speed_action(theta, target, np.ones(2))


def _action_swapped(theta, target, step):
    return {1: 3, 3: 1, 2: 4, 4: 2, 0: 0}[solutions.equal_speed_action(theta, target, step)]


_ACTION_MISTAKES = (
    Mistake(
        "compare the offsets in steps: divide each by its axis's step (the vertical step is "
        "smaller), then move along the larger one",
        _action_unscaled,
    ),
    Mistake(
        "the actions are 0 stay, 1 left, 2 up, 3 right, 4 down (𝒜 = {∅, ←, ↑, →, ↓}): a target "
        "to the right (larger x) needs action 3",
        _action_swapped,
    ),
)

_ACTION_HINT = (
    "offsets in steps d = (target − theta) / step; stay (0) when both |d| ≤ ½; otherwise along "
    "the axis of the larger |d| (horizontal on a tie): right 3 / left 1, up 2 / down 4"
)


def check_equal_speed_action(fn) -> bool:
    """Check ``fn(theta, target, step) -> action`` (0 … 4), the equal speed of Table 3.5.

    Compared with :func:`hri_workbench.gaze.geometry.action_towards`, which the handcrafted
    policies use at equal speed (§3.6.5). Hidden cases: each direction, offsets compared in
    steps, a tie, half a step, the field's edge.
    """
    return run_check(
        "check_equal_speed_action",
        fn,
        _action_cases(),
        hint=_ACTION_HINT,
        arg_names=("theta", "target", "step"),
        mistakes=_ACTION_MISTAKES,
    )


# --------------------------------------------------------------------------------------------


def package_targets(rewards, next_q, gamma, terminated) -> np.ndarray:
    """Y as :func:`hri_workbench.gaze.dqn._gradient_step` computes it, with the target Q."""
    r = torch.as_tensor(rewards, dtype=torch.float32)
    q_next = torch.as_tensor(next_q, dtype=torch.float32).max(dim=1).values
    term = torch.as_tensor(terminated, dtype=torch.bool)
    return (r + gamma * (~term) * q_next).numpy().astype(float)


def _target_cases() -> list[Case]:
    rng = np.random.default_rng(35)
    setups = [
        ("a batch of 6, γ = 0.9, no terminal state", 6, 0.9, np.zeros(6, bool)),
        ("terminal states: no bootstrap there", 5, 0.9, np.array([1, 0, 1, 0, 0], bool)),
        ("γ = 0: the target is the reward", 4, 0.0, np.zeros(4, bool)),
        ("negative Q-values: the max is not the largest |Q|", 5, 0.95, np.zeros(5, bool)),
    ]
    cases = []
    for name, n, gamma, term in setups:
        rewards = rng.integers(0, 4, size=n).astype(float)
        next_q = rng.normal(size=(n, 5)) - (3.0 if "negative" in name else 0.0)
        cases.append(
            Case(
                name, (rewards, next_q, gamma, term), package_targets(rewards, next_q, gamma, term)
            )
        )
    return cases


def _targets_mean(rewards, next_q, gamma, terminated):
    keep = 1.0 - np.asarray(terminated, float)
    return np.asarray(rewards, float) + gamma * keep * np.asarray(next_q, float).mean(axis=1)


def _targets_always_bootstrap(rewards, next_q, gamma, terminated):
    return np.asarray(rewards, float) + gamma * np.asarray(next_q, float).max(axis=1)


def _targets_no_gamma(rewards, next_q, gamma, terminated):
    keep = 1.0 - np.asarray(terminated, float)
    return np.asarray(rewards, float) + keep * np.asarray(next_q, float).max(axis=1)


_TARGET_MISTAKES = (
    Mistake(
        "eq. 3.5 bootstraps on max_a Q(S_{t+1}, a), not on the mean over actions", _targets_mean
    ),
    Mistake(
        "after a terminal state there is no next state: Y = R_t there", _targets_always_bootstrap
    ),
    Mistake(
        "the next state's value is discounted by γ: Y = R_t + γ max_a Q(S_{t+1}, a)",
        _targets_no_gamma,
    ),
)

_TARGET_HINT = (
    "eq. 3.5: Y = R_t + γ max_a Q(S_{t+1}, a, ω_{i−1}) for each sample of the batch "
    "(next_q is (batch, 5)), and Y = R_t where terminated is True"
)


def check_dqn_targets(fn) -> bool:
    """Check ``fn(rewards, next_q, gamma, terminated) -> targets`` (eq. 3.5).

    ``next_q`` (B, 5) holds the target network's Q(S_{t+1}, a); compared with the targets of
    the package's DQN gradient step. Hidden cases: terminal states, γ = 0, negative Q-values.
    """
    return run_check(
        "check_dqn_targets",
        fn,
        _target_cases(),
        hint=_TARGET_HINT,
        arg_names=("rewards", "next_q", "gamma", "terminated"),
        mistakes=_TARGET_MISTAKES,
        rtol=1e-5,
        atol=1e-6,
    )
