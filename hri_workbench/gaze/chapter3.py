"""The experiments of notebook 03 (thesis §3.6, simulated environment): Tables 3.1–3.5 and
Figs. 3.4–3.5.

Every agent is a DQN (:func:`~.dqn.train_dqn`) trained on a fresh
:class:`~.env.SimulatedGazeEnv` and scored twice:

* **final** — the thesis's test score on the simulated environment: "the mean reward over the
  last 10 000 time steps" of training (§3.6.4; ε is 0.1 by then);
* **greedy** — the greedy policy on a fixed set of seeded evaluation episodes
  (``eval_envs × eval_steps`` steps from ``env.reset(seed=EVAL_SEED)``), the same episodes as
  the handcrafted policies of Table 3.5 meet. The simulator draws the same random numbers
  whatever the policy does, so the episodes of two policies are paired (same people, speech
  and noise draws), and :func:`hri_workbench.stats.compare` can test them per episode.

The AVDIAR columns of the thesis's tables have no counterpart here (AVDIAR is not available);
only the *Simulated* columns are set beside ours. Sizes are ``hw.profile().gaze``
(:class:`Chapter3Sizes`).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .env import REWARDS
from .sizes import Chapter3Sizes

__all__ = [
    "EVAL_SEED",
    "THESIS_TABLE_3_1",
    "THESIS_TABLE_3_2",
    "THESIS_TABLE_3_3",
    "THESIS_TABLE_3_4",
    "THESIS_TABLE_3_5",
    "Chapter3Sizes",
    "Run",
    "episode_rewards",
    "make_env",
    "run_figure_3_5",
    "run_grid",
    "run_study",
    "run_table_3_4",
    "run_table_3_5",
    "run_transfer",
    "train_run",
]

EVAL_SEED = 10_000  # the evaluation episodes (training seeds are the run numbers)

# The thesis's *Simulated* columns, mean and std over 5 runs (§3.6.5)
THESIS_TABLE_3_1 = pd.DataFrame(
    {
        "reward": [0.26, 0.36, 0.42, 0.43, 0.40, 0.42, 0.41],
        "std": [0.04, 0.04, 0.02, 0.01, 0.02, 0.02, 0.03],
        "time_s": [3070, 3090, 2980, 3400, 3850, 5350, 52980],
    },
    index=pd.Index([1, 2, 3, 5, 10, 20, 128], name="window"),
)
THESIS_TABLE_3_2 = pd.DataFrame(
    {"reward": [0.33, 0.35, 0.43, 0.42, 0.42], "std": [0.09, 0.08, 0.11, 0.12, 0.12]},
    index=pd.Index([0.25, 0.5, 0.75, 0.9, 0.99], name="gamma"),
)
THESIS_TABLE_3_3 = pd.DataFrame(
    {"reward": [0.42, 0.43, 0.41], "std": [0.11, 0.12, 0.10]},
    index=pd.Index([30, 60, 120], name="lstm_size"),
)
THESIS_TABLE_3_4 = pd.DataFrame(
    {
        "face": ["0.21 ± 0.01", "0.37 ± 0.04", "0.41 ± 0.03", "0.42 ± 0.01"],
        "speaker": ["0.33 ± 0.01", "0.45 ± 0.06", "0.53 ± 0.03", "0.52 ± 0.03"],
    },
    index=pd.Index(["AudNet", "VisNet", "EFNet", "LFNet"], name="net"),
)
# equal / infinite speed
THESIS_TABLE_3_5 = pd.DataFrame(
    {
        "face": ["0.25/0.26", "0.14/0.11", "0.27/0.26", "0.32/0.39", "0.30/0.42", "0.42 ± 0.01"],
        "speaker": ["0.40/0.37", "0.28/0.29", "0.39/0.37", "0.43/0.48", "0.35/0.50", "0.52 ± 0.03"],
    },
    index=pd.Index(
        ["Ban+Rand", "Ban+Center", "Ban+Body", "Ban+Audio", "Bennewitz", "LFNet"], name="policy"
    ),
)


def make_env(reward: str, n_envs: int, seed: int, sizes: Chapter3Sizes, **kwargs):
    """A :class:`~.env.SimulatedGazeEnv` with the profile's episode length."""
    from .env import SimulatedGazeEnv

    return SimulatedGazeEnv(
        n_envs=n_envs, reward=reward, episode_steps=sizes.episode_steps, seed=seed, **kwargs
    )


def episode_rewards(rewards: np.ndarray, episode_steps: int) -> np.ndarray:
    """Mean reward per step of each evaluation episode, from per-step rewards (steps, n_envs)
    of a run that started every environment at step 0 (episodes of every environment in
    order: environment 0's first, second, …, then environment 1's)."""
    r = np.asarray(rewards, dtype=np.float64)
    steps, n = r.shape
    if steps % episode_steps:
        raise ValueError(f"{steps} steps are not whole episodes of {episode_steps}")
    return r.reshape(steps // episode_steps, episode_steps, n).mean(axis=1).T.ravel()


@dataclass
class Run:
    """One trained agent and its scores.

    Attributes
    ----------
    agent : Agent
    final : float
        Mean reward over the last 10 000 training steps (the thesis's score).
    greedy : float
        Mean reward per step of the greedy policy on the evaluation episodes.
    episodes : ndarray
        The greedy policy's mean reward per evaluation episode (:func:`episode_rewards`).
    info : dict
        The row's labels (net, reward, run, the changed setting).
    """

    agent: object
    final: float
    greedy: float
    episodes: np.ndarray
    info: dict = field(default_factory=dict)


def train_run(
    net: str,
    reward: str,
    seed: int,
    sizes: Chapter3Sizes,
    *,
    landmarks: str = "body",
    progress: bool = False,
    **overrides,
) -> Run:
    """Train one DQN (``overrides`` replace :class:`~.dqn.DQNConfig` fields: ``window``,
    ``gamma``, ``lstm_size``) and evaluate its greedy policy."""
    from .dqn import DQNConfig, evaluate, train_dqn

    cfg = DQNConfig(
        total_steps=sizes.train_steps,
        learning_starts=sizes.learning_starts,
        n_envs=sizes.n_envs,
        net=net,
        seed=seed,
        progress=progress,
        **overrides,
    )
    env = make_env(reward, cfg.n_envs, seed, sizes, landmarks=landmarks)
    start = time.perf_counter()
    agent = train_dqn(env, cfg)
    seconds = time.perf_counter() - start
    test = make_env(reward, sizes.eval_envs, EVAL_SEED, sizes, landmarks=landmarks)
    ev = evaluate(agent, test, sizes.eval_steps, seed=EVAL_SEED)
    info = {"net": net, "reward": reward, "run": seed, "landmarks": landmarks, **overrides}
    info["seconds"] = seconds
    return Run(
        agent, agent.final_reward, ev.reward, episode_rewards(ev.rewards, sizes.episode_steps), info
    )


def run_grid(
    rows: list[dict],
    runs: int,
    sizes: Chapter3Sizes,
    *,
    desc: str = "DQN",
    reuse=None,
    progress: bool = True,
):
    """Train every row (a dict of :func:`train_run`'s arguments besides ``seed`` and
    ``sizes``) ``runs`` times with seeds 0 … runs − 1.

    ``reuse`` maps a row's key (``tuple(sorted(row.items()))``) to runs already trained with
    the same settings (e.g. Table 3.4's LFNet for Table 3.1's default window); their first
    ``runs`` are taken instead of training again.

    Returns
    -------
    (pandas.DataFrame, dict)
        One row per training (the row's settings, ``run``, ``final``, ``greedy``,
        ``seconds``), and the :class:`Run` objects by row key (lists over runs).
    """
    from tqdm.auto import tqdm

    reuse = reuse or {}
    out: dict = {}
    jobs = [(r, s) for r in rows for s in range(runs)]
    bar = tqdm(total=len(jobs), desc=desc, disable=not progress)
    for row in rows:
        key = tuple(sorted(row.items()))
        have = list(reuse.get(key, []))[:runs]
        for seed in range(len(have), runs):
            have.append(train_run(seed=seed, sizes=sizes, **row))
            bar.update(1)
        bar.update(0)
        out[key] = have
    bar.close()
    table = pd.DataFrame(
        [
            {**row, "run": i, "final": r.final, "greedy": r.greedy, "seconds": r.info["seconds"]}
            for row in rows
            for i, r in enumerate(out[tuple(sorted(row.items()))])
        ]
    )
    return table, out


def run_table_3_4(sizes: Chapter3Sizes, nets=None, progress: bool = True):
    """Table 3.4: every network × both rewards, ``sizes.runs`` trainings each."""
    from .networks import NETWORKS

    rows = [{"net": n, "reward": r} for r in REWARDS for n in (nets or NETWORKS)]
    return run_grid(rows, sizes.runs, sizes, desc="Table 3.4", progress=progress)


def run_study(param: str, values, sizes: Chapter3Sizes, reuse=None, progress: bool = True):
    """Tables 3.1–3.3: LFNet with the face reward (the setting whose *Simulated* scores match
    Table 3.4's LFNet/Face, 0.42), one :class:`~.dqn.DQNConfig` field varied.

    The thesis's default value of ``param`` (window 5, γ = 0.9, LSTM size 30) is the row of
    Table 3.4 itself: its runs are taken from ``reuse`` (:func:`run_table_3_4`'s second value)
    when given.
    """
    from .dqn import DQNConfig

    if param not in ("window", "gamma", "lstm_size"):
        raise ValueError(f"param must be 'window', 'gamma' or 'lstm_size', got {param!r}")
    default = getattr(DQNConfig(), param)
    base = {"net": "LFNet", "reward": "face"}
    rows = [dict(base, **({} if v == default else {param: v})) for v in values]
    table, out = run_grid(
        rows, sizes.study_runs, sizes, desc=f"{param} study", reuse=reuse, progress=progress
    )
    filled = table[param].fillna(default) if param in table else default
    table[param] = pd.Series(filled, index=table.index).astype(type(default))
    return table, out


def run_figure_3_5(sizes: Chapter3Sizes, reuse=None, progress: bool = True):
    """Fig. 3.5: LFNet trained on full-body landmarks against faces only, both rewards."""
    rows = [
        {"net": "LFNet", "reward": r, **({} if lm == "body" else {"landmarks": lm})}
        for r in REWARDS
        for lm in ("body", "face")
    ]
    table, out = run_grid(
        rows, sizes.study_runs, sizes, desc="Fig. 3.5", reuse=reuse, progress=progress
    )
    table["landmarks"] = table["landmarks"].fillna("body") if "landmarks" in table else "body"
    return table, out


def run_table_3_5(sizes: Chapter3Sizes, agent_runs: dict | None = None, progress: bool = True):
    """Table 3.5: the handcrafted policies at equal and infinite speed, on the evaluation
    episodes, against the trained agents' greedy policies (``agent_runs``: name → list of
    :class:`Run` per reward, e.g. ``{"LFNet": {"face": [...], "speaker": [...]}}``).

    Returns
    -------
    (pandas.DataFrame, dict)
        One row per (policy, reward, speed) with the mean reward per step (agents: one row
        per run, speed "equal"), and the per-episode rewards by (policy, reward, speed) for
        paired tests (agents: their first run's).
    """
    from tqdm.auto import tqdm

    from .policies import HANDCRAFTED, evaluate_policy

    rows, episodes = [], {}
    jobs = [(n, r, s) for r in REWARDS for n in HANDCRAFTED for s in ("equal", "infinite")]
    for name, reward, speed in tqdm(jobs, desc="Table 3.5", disable=not progress):
        env = make_env(reward, sizes.eval_envs, EVAL_SEED, sizes)
        res = evaluate_policy(HANDCRAFTED[name](seed=0), env, sizes.eval_steps, EVAL_SEED, speed)
        rows.append({"policy": name, "reward": reward, "speed": speed, "value": res.reward})
        episodes[(name, reward, speed)] = episode_rewards(res.rewards, sizes.episode_steps)
    for name, by_reward in (agent_runs or {}).items():
        for reward, runs in by_reward.items():
            for i, run in enumerate(runs):
                rows.append(
                    {
                        "policy": name,
                        "reward": reward,
                        "speed": "equal",
                        "value": run.greedy,
                        "run": i,
                    }
                )
            episodes[(name, reward, "equal")] = runs[0].episodes
    return pd.DataFrame(rows), episodes


def _nao_episode(env, vec, policy, seed: int, steps: int, recording: dict | None) -> dict:
    """One seeded NAO episode of ``policy``; its mean reward, faces and speaker-in-view per
    step (and, given ``recording``, its viewer frames and camera images)."""
    obs, info = vec.reset(seed=seed)
    policy.reset(obs)
    total = {"value": 0.0, "faces": 0.0, "speaker_in_view": 0.0}
    for _ in range(steps):
        if recording is not None:
            recording["frames"].append(env.frame())
            recording["images"].append(env.render())
        obs, r, _, _, info = vec.step(policy.act(obs, info))
        total["value"] += float(r[0])
        total["faces"] += float(info["faces"][0])
        total["speaker_in_view"] += float(info["speaker_in_view"][0])
    return {k: v / steps for k, v in total.items()}


def run_transfer(
    sizes: Chapter3Sizes,
    agents: dict,
    rewards=REWARDS,
    progress: bool = True,
    record: tuple | None = None,
):
    """Part 2 (§3.6.2): policies run, without fine-tuning, in the NAO scene
    (:class:`~.nao.env.NaoGazeEnv`) on ``sizes.nao_episodes`` seeded episodes (seeds
    ``EVAL_SEED + e``: the same people, speech and noise draws for every policy), at equal speed.

    Parameters
    ----------
    agents : dict
        Name → {reward → :class:`~.dqn.Agent`} of trained agents (part 1's, or loaded).
    rewards : sequence of str
    record : (name, reward, episode), optional
        Keep that run's viewer frames (:meth:`~.nao.env.NaoGazeEnv.frame`) and camera images;
        ``episode`` may be an index or ``"best"`` (the policy's highest-reward episode, replayed
        from its seed once all are scored) or ``"median"``.

    Returns
    -------
    (pandas.DataFrame, dict, dict)
        One row per (policy, reward, episode) with the mean reward per step, faces and
        speaker-in-view; the per-episode rewards by (policy, reward) for paired tests; and the
        recording ({"frames": [...], "images": [...], "episode": e}, empty without ``record``).
    """
    from tqdm.auto import tqdm

    from .nao.env import NaoGazeEnv
    from .policies import HANDCRAFTED

    makers = {name: (lambda cls=cls: cls(seed=0)) for name, cls in HANDCRAFTED.items()}

    def make_policy(name, reward):
        return agents[name][reward].policy(1) if name in agents else makers[name]()

    rows, episodes = [], {}
    jobs = [(name, reward) for reward in rewards for name in [*agents, *makers]]
    bar = tqdm(total=len(jobs) * sizes.nao_episodes, desc="NAO transfer", disable=not progress)
    for name, reward in jobs:
        env = NaoGazeEnv(reward=reward, episode_steps=sizes.nao_episode_steps)
        vec = env.as_vector()
        for e in range(sizes.nao_episodes):
            policy = make_policy(name, reward)
            res = _nao_episode(env, vec, policy, EVAL_SEED + e, sizes.nao_episode_steps, None)
            rows.append({"policy": name, "reward": reward, "episode": e, **res})
            bar.update(1)
        env.close()
    bar.close()
    table = pd.DataFrame(rows)
    for (name, reward), part in table.groupby(["policy", "reward"], sort=False):
        episodes[(name, reward)] = part.sort_values("episode")["value"].to_numpy()
    recording: dict = {"frames": [], "images": []}
    if record is not None:
        name, reward, which = record
        scores = episodes[(name, reward)]
        if which == "best":
            which = int(np.argmax(scores))
        elif which == "median":
            which = int(np.argsort(scores)[len(scores) // 2])
        env = NaoGazeEnv(reward=reward, episode_steps=sizes.nao_episode_steps)
        _nao_episode(
            env, env.as_vector(), make_policy(name, reward), EVAL_SEED + int(which),
            sizes.nao_episode_steps, recording,
        )  # fmt: skip
        env.close()
        recording["episode"] = int(which)
    return table, episodes, recording


def replace_sizes(sizes: Chapter3Sizes, **changes) -> Chapter3Sizes:
    """``dataclasses.replace`` for the notebook's exercises (validates again)."""
    return dataclasses.replace(sizes, **changes)
