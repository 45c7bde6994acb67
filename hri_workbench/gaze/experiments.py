"""The experiments of notebook 03 (thesis §3.6): Tables 3.1–3.5 and Figs.

3.4–3.5 on the simulated environment, and part 2's transfer to the NAO scene (§3.6.2).

Every agent is a DQN (:func:`~.dqn.train_dqn`) trained on a fresh
:class:`~.env.SimulatedGazeEnv` and scored twice:

* **final** — the thesis's test score on the simulated environment: "the mean reward over the
  last 10 000 time steps" of training (§3.6.4; ε is 0.1 by then);
* **greedy** — the greedy policy on a fixed set of seeded evaluation episodes
  (``eval_envs × eval_steps`` steps from ``env.reset(seed=EVAL_SEED)``), the same episodes as
  the handcrafted policies of Table 3.5 meet, through the same protocol
  (:func:`~.evaluation.evaluate`). The simulator draws the same random numbers whatever the
  policy does, so the episodes of two policies are paired (same people, speech and noise
  draws), and :func:`hri_workbench.stats.compare` can test them per episode.

The ``run_*`` functions return a table (one row per training or evaluation) and the trained
:class:`~.runs.Runs`; the ``table_*`` functions lay a table out beside the thesis's numbers
(:mod:`.thesis`): the *Simulated* columns here; the AVDIAR columns run on the recorded
environment (``env="recorded"``, :mod:`.avdiar_column`). Sizes are ``hw.profile().gaze``
(:class:`Chapter3Sizes`).
"""

from __future__ import annotations

import time

import numpy as np
import pandas as pd

from ..parallel import run_jobs
from ..progress import finish, progress_bar
from ..reports import mark_not_run
from ..stats.tables import mean_std
from ..validation import check_choice
from .config import PerceptionConfig
from .contract import REWARDS
from .dqn import DQNConfig, train_dqn
from .env import SimulatedGazeEnv
from .evaluation import evaluate
from .nao.env import NaoGazeEnv
from .networks import NETWORKS
from .policies import HANDCRAFTED
from .runs import Run, Runs, episode_rewards
from .sizes import Chapter3Sizes
from .thesis import (
    THESIS_TABLE_3_1,
    THESIS_TABLE_3_2,
    THESIS_TABLE_3_3,
    THESIS_TABLE_3_4,
    THESIS_TABLE_3_5,
)

__all__ = [
    "ENVS",
    "EVAL_SEED",
    "REWARDS",
    "THESIS_TABLE_3_1",
    "THESIS_TABLE_3_2",
    "THESIS_TABLE_3_3",
    "THESIS_TABLE_3_4",
    "THESIS_TABLE_3_5",
    "Chapter3Sizes",
    "Run",
    "Runs",
    "episode_rewards",
    "figure_3_5_table",
    "make_env",
    "nao_summary",
    "run_figure_3_5",
    "run_grid",
    "run_study",
    "run_table_3_4",
    "run_table_3_5",
    "run_transfer",
    "speaker_terms",
    "stored_runs",
    "study_table",
    "summary",
    "table_3_4",
    "table_3_5",
    "train_run",
]

EVAL_SEED = 10_000  # the evaluation episodes (training seeds are the run numbers)
STUDIES = {"window": THESIS_TABLE_3_1, "gamma": THESIS_TABLE_3_2, "lstm_size": THESIS_TABLE_3_3}
SCORES = ("final", "greedy")
_THESIS = "thesis (Simulated)"


#: The environments an agent trains in: the simulator (A.1) or the recorded sequences (§3.6.1).
ENVS: tuple[str, ...] = ("simulated", "recorded")


def make_env(
    reward: str,
    n_envs: int,
    seed: int,
    sizes: Chapter3Sizes,
    landmarks: str = "body",
    env: str = "simulated",
    split: str = "train",
    evaluation: bool | None = None,
    dataset: str | None = None,
    registry_root=None,
):
    """A :class:`~.env.SimulatedGazeEnv` with the profile's episode length, or a recorded one.

    ``landmarks="face"`` observes only the face landmarks (Fig. 3.5). ``env="recorded"``: a
    :class:`~.recorded.RecordedGazeEnv` on the profile's synthetic AVDIAR analogue, of ``split``
    (``evaluation``: the test protocol, see there); ``n_envs=None`` then gives one environment
    per sequence played (:attr:`~.recorded.RecordedGazeEnv.n_streams`). ``dataset="avdiar"``
    plays the registered real AVDIAR's ``split`` instead (:func:`~.recorded.dataset_root`,
    resolved in this process through the registry at ``registry_root``, default ``$HRI_DATA``);
    None (default) or ``"synthetic"``: the analogue.
    """
    check_choice(env, "env", ENVS)
    if env == "recorded":
        from .recorded import RecordedGazeEnv, check_dataset, dataset_root, default_root

        if check_dataset(dataset) is None:
            root = default_root(sizes)
            if n_envs is None:
                n_envs = 2 * sizes.avdiar_sequences[0 if split == "train" else 1]
        else:
            from ..data.avdiar import sequence_names

            root = dataset_root(dataset, registry_root=registry_root)
            if n_envs is None:
                n_envs = 2 * len(sequence_names(root, split))
        return RecordedGazeEnv(
            n_envs,
            reward,
            split,
            seed,
            episode_steps=sizes.episode_steps,
            root=root,
            perception=PerceptionConfig(landmarks=landmarks),
            evaluation=evaluation,
        )
    if dataset not in (None, "synthetic"):
        raise ValueError(f"dataset={dataset!r} is for env='recorded' only (got env={env!r})")
    return SimulatedGazeEnv(
        n_envs=n_envs,
        reward=reward,
        episode_steps=sizes.episode_steps,
        perception=PerceptionConfig(landmarks=landmarks),
        seed=seed,
    )


# --------------------------------------------------------------------------------------------
# Part 1: training and scoring agents


def train_run(
    net: str,
    reward: str,
    seed: int,
    sizes: Chapter3Sizes,
    *,
    landmarks: str = "body",
    env: str = "simulated",
    dataset: str | None = None,
    registry_root=None,
    progress: bool = False,
    **overrides,
) -> Run:
    """Train one DQN and evaluate its greedy policy.

    ``overrides`` replace :class:`~.dqn.DQNConfig` fields: ``window``, ``gamma``, ``lstm_size``.
    ``env="recorded"`` trains on the recorded training sequences for
    ``sizes.avdiar_train_steps`` steps, scores ``greedy`` on every test episode (§3.6.3) and
    also the greedy policy on the training sequences by the same protocol
    (``info["train_greedy"]``, the *Training* columns). ``dataset="avdiar"`` (recorded only)
    trains and scores on the registered real AVDIAR (:func:`make_env`; a worker resolves the
    name through the registry at ``registry_root``, a plain path, default ``$HRI_DATA``) and
    writes ``info["dataset"]``.
    """
    recorded = check_choice(env, "env", ENVS) == "recorded"
    cfg = DQNConfig(
        total_steps=sizes.avdiar_train_steps if recorded else sizes.train_steps,
        learning_starts=sizes.learning_starts,
        n_envs=sizes.n_envs,
        net=net,
        seed=seed,
        progress=progress,
        **overrides,
    )
    data = {"dataset": dataset, "registry_root": registry_root}
    train_env = make_env(reward, cfg.n_envs, seed, sizes, landmarks=landmarks, env=env, **data)
    start = time.perf_counter()
    agent = train_dqn(train_env, cfg)
    seconds = time.perf_counter() - start
    info = {"net": net, "reward": reward, "run": seed, "landmarks": landmarks, **overrides}
    if recorded:
        info["env"] = env
        if dataset not in (None, "synthetic"):
            info["dataset"] = dataset
        for split in ("train", "test"):
            test = make_env(reward, None, EVAL_SEED, sizes, landmarks, env, split, True, **data)
            ev = evaluate(agent, test, test.test_steps(), seed=EVAL_SEED)
            episode_steps = test.test_episode_steps
            if split == "train":
                info["train_greedy"] = ev.reward
    else:
        test = make_env(reward, sizes.eval_envs, EVAL_SEED, sizes, landmarks=landmarks)
        ev = evaluate(agent, test, sizes.eval_steps, seed=EVAL_SEED)
        episode_steps = sizes.episode_steps
    info["seconds"] = seconds
    return Run(
        agent, agent.final_reward, ev.reward, episode_rewards(ev.rewards, episode_steps), info
    )


def run_grid(
    rows: list[dict],
    runs: int,
    sizes: Chapter3Sizes,
    *,
    desc: str = "DQN",
    reuse: Runs | None = None,
    progress: bool = True,
) -> tuple[pd.DataFrame, Runs]:
    """Train every row ``runs`` times, with seeds 0 … runs − 1.

    A row is a dict of :func:`train_run`'s arguments besides ``seed`` and ``sizes``. A row
    with ``dataset`` (a real set's name, recorded rows only) keeps it among its settings, so
    its runs are never taken for the synthetic row's (nor reused for it) and its table rows
    say ``dataset``; its jobs carry the name and the registry's root (plain values) and each
    worker resolves the registered files itself.

    ``reuse`` holds runs already trained with the same settings (e.g. Table 3.4's LFNet for
    Table 3.1's default window); their first ``runs`` are taken instead of training again.

    Returns
    -------
    (pandas.DataFrame, Runs)
        One row per training (the row's settings, ``run``, ``final``, ``greedy``,
        ``seconds``), and the :class:`~.runs.Run` objects by row.
    """
    out = Runs()
    extra = [{} for _ in rows]
    if any(row.get("env") == "recorded" for row in rows):
        from ..data.registry import data_root
        from .recorded import check_dataset, dataset_root

        for row, more in zip(rows, extra, strict=True):
            if row.get("env") == "recorded" and check_dataset(row.get("dataset")) is not None:
                dataset_root(row["dataset"])  # registered? (fails here, not in a worker)
                more["registry_root"] = str(data_root())
        synthetic = [
            check_dataset(r.get("dataset")) is None for r in rows if r.get("env") == "recorded"
        ]
        if any(synthetic):
            dataset_root(None, sizes)  # generate (or find) the data once, before the workers
    reused = [list((reuse.get(**row) if reuse is not None else [])[:runs]) for row in rows]
    # the trainings to do (runs reused from another table are done already), side by side
    jobs = [
        {**row, **more, "seed": seed, "sizes": sizes}
        for row, more, have in zip(rows, extra, reused, strict=True)
        for seed in range(len(have), runs)
    ]
    trained = iter(run_jobs(train_run, jobs, desc=desc, progress=progress))
    for row, have in zip(rows, reused, strict=True):
        have.extend(next(trained) for _ in range(len(have), runs))
        out.add(row, have)
    table = pd.DataFrame(
        [
            {
                **row,
                "run": i,
                "final": r.final,
                "greedy": r.greedy,
                "seconds": r.info["seconds"],
                **({"train_greedy": r.info["train_greedy"]} if "train_greedy" in r.info else {}),
            }
            for row in rows
            for i, r in enumerate(out[row])
        ]
    )
    return table, out


def run_table_3_4(sizes: Chapter3Sizes, nets=None, progress: bool = True, reuse=None):
    """Table 3.4: every network × both rewards, ``sizes.runs`` trainings each.

    ``reuse``: runs already trained (e.g. :func:`stored_runs`), taken instead of training again.
    """
    rows = [{"net": n, "reward": r} for r in REWARDS for n in (nets or NETWORKS)]
    return run_grid(rows, sizes.runs, sizes, desc="Table 3.4", reuse=reuse, progress=progress)


def stored_runs(profile_name: str, store=None, grid="gaze-full", *, verbose: bool = True) -> Runs:
    """The trainings of ``grid`` that a study store holds, rebuilt as :class:`~.runs.Run`.

    After ``hri-workbench study run gaze-full --store PATH`` (e.g. on a cluster), notebook 03 in
    the ``full`` profile passes these runs as ``reuse`` to :func:`run_table_3_4`,
    :func:`run_study` and :func:`run_figure_3_5`, which then train only what the store lacks. A
    run is the agent the ``gaze.train`` run stored (array ``agent``), its ``final`` and
    ``greedy`` scores, its evaluation ``episodes`` and its labels and training seconds, as
    :func:`train_run` returns them. Per row of settings, only the seeds 0, 1, … up to the first
    missing one are kept (:func:`run_grid` trains the seeds after the reused ones).

    Parameters
    ----------
    profile_name : str
        The notebook's profile; a grid of another profile gives no run (``gaze-full`` is the
        ``full`` profile's).
    store : Store or path, optional
        Default ``reports/study.sqlite`` (:func:`hri_workbench.study.finished_runs`).
    grid : str or Grid
    verbose : bool
        Print what was read (the notebook's output says whether it trained).

    Returns
    -------
    Runs
        Empty when there is no store, or it holds no run of ``grid`` at this code's version.
    """
    from ..study import finished_runs  # local: the engine loads only when asked
    from .dqn import Agent

    store, done, note = finished_runs(grid, profile_name, store)
    if verbose:
        print(note)
    by_row: dict[tuple, dict[int, Run]] = {}
    rows: dict[tuple, dict] = {}
    for spec, record in done:
        row = {k: v for k, v in spec.config.items() if k != "profile"}
        arrays = store.arrays(spec.key)
        overrides = {k: row[k] for k in ("window", "gamma", "lstm_size") if k in row}
        info = {"net": row["net"], "reward": row["reward"], "run": spec.seed}
        info.update(landmarks=row.get("landmarks", "body"), **overrides)
        info["seconds"] = float(record["info"].get("seconds", record["seconds"] or np.nan))
        metrics = record["metrics"]
        run = Run(
            Agent.from_bytes(arrays["agent"]),
            float(metrics["final"]),
            float(metrics["greedy"]),
            np.asarray(arrays["episodes"]),
            info,
        )
        key = tuple(sorted(row.items()))
        rows[key] = row
        by_row.setdefault(key, {})[spec.seed] = run
    out = Runs()
    for key, seeds in by_row.items():
        prefix = []
        while len(prefix) in seeds:
            prefix.append(seeds[len(prefix)])
        if prefix:
            out.add(rows[key], prefix)
    return out


def run_study(param: str, values, sizes: Chapter3Sizes, reuse=None, progress: bool = True):
    """Tables 3.1–3.3: LFNet with the face reward, one DQN setting varied.

    The setting whose *Simulated* scores match Table 3.4's LFNet/Face, 0.42; ``param`` is the
    :class:`~.dqn.DQNConfig` field varied.

    The thesis's default value of ``param`` (window 5, γ = 0.9, LSTM size 30) is the row of
    Table 3.4 itself: its runs are taken from ``reuse`` (:func:`run_table_3_4`'s second value)
    when given.
    """
    if param not in STUDIES:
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


def run_table_3_5(
    sizes: Chapter3Sizes,
    runs: Runs | None = None,
    nets=("LFNet", "EFNet"),
    progress: bool = True,
):
    """Table 3.5: the handcrafted policies against the trained agents.

    The handcrafted policies run at equal and infinite speed on the evaluation episodes, the greedy
    policies of the ``nets`` of ``runs`` (e.g. :func:`run_table_3_4`'s) at equal speed.

    Returns
    -------
    (pandas.DataFrame, dict)
        One row per (policy, reward, speed) with the mean reward per step (agents: one row
        per run, speed "equal"), and the per-episode rewards by (policy, reward, speed) for
        paired tests (agents: their first run's).
    """
    rows, episodes = [], {}
    jobs = [(n, r, s) for r in REWARDS for n in HANDCRAFTED for s in ("equal", "infinite")]
    for name, reward, speed in progress_bar(jobs, desc="Table 3.5", disable=not progress):
        env = make_env(reward, sizes.eval_envs, EVAL_SEED, sizes)
        res = evaluate(HANDCRAFTED[name](seed=0), env, sizes.eval_steps, EVAL_SEED, speed)
        rows.append({"policy": name, "reward": reward, "speed": speed, "value": res.reward})
        episodes[(name, reward, speed)] = episode_rewards(res.rewards, sizes.episode_steps)
    agents = [(net, reward) for net in nets for reward in REWARDS] if runs is not None else []
    for net, reward in agents:
        trained = runs[{"net": net, "reward": reward}]
        for i, run in enumerate(trained):
            row = {"policy": net, "reward": reward, "speed": "equal", "value": run.greedy}
            rows.append({**row, "run": i})
        episodes[(net, reward, "equal")] = trained[0].episodes
    return pd.DataFrame(rows), episodes


def speaker_terms(agents: dict, sizes: Chapter3Sizes, policies=("Ban+Audio", "Bennewitz")) -> dict:
    """The terms of eq. (3.1) that policies achieve with the speaker reward.

    Agents (name → :class:`~.dqn.Agent`) and handcrafted policies, on the speaker-reward evaluation
    episodes.

    Returns
    -------
    dict
        Name → (mean faces F, mean speaker-in-view Σ) per step, from which the reward F + α Σ
        of any α follows (the notebook's α slider).
    """
    named = {**agents, **{name: HANDCRAFTED[name](seed=0) for name in policies}}
    out = {}
    for name, policy in named.items():
        env = make_env("speaker", sizes.eval_envs, EVAL_SEED, sizes)
        ev = evaluate(policy, env, sizes.eval_steps, seed=EVAL_SEED)
        out[name] = (ev.faces, ev.speaker_in_view)
    return out


# --------------------------------------------------------------------------------------------
# Part 1: the tables beside the thesis's


def _scores(table: pd.DataFrame, by) -> pd.DataFrame:
    """The final and greedy scores as "mean ± std" over runs, grouped by ``by``."""
    return pd.concat({score: mean_std(table, score, by)["text"] for score in SCORES}, axis=1)


def table_3_4(runs_3_4: pd.DataFrame) -> pd.DataFrame:
    """Table 3.4: both scores per network and reward, beside the thesis's (final) scores."""
    ours = pd.concat(
        {
            score: mean_std(runs_3_4, score, ["net", "reward"])["text"].unstack("reward")
            for score in SCORES
        },
        axis=1,
    )
    thesis = pd.concat({"final": THESIS_TABLE_3_4}, axis=1)
    return pd.concat({"this run": ours, _THESIS: thesis}, axis=1)


def study_table(runs: pd.DataFrame, param: str) -> pd.DataFrame:
    """Tables 3.1–3.3 laid out: this run's scores beside the thesis's row.

    Both scores and the training seconds per value of ``param``.
    """
    ours = _scores(runs, param)
    ours["seconds"] = runs.groupby(param)["seconds"].mean().round(1)
    table = pd.concat({"this run": ours, _THESIS: STUDIES[param]}, axis=1).sort_index()
    return mark_not_run(table, "this run")  # the thesis's rows this profile does not train


def figure_3_5_table(runs_3_5f: pd.DataFrame) -> pd.DataFrame:
    """Fig. 3.5's greedy scores: reward × landmarks observed."""
    return mean_std(runs_3_5f, "greedy", ["reward", "landmarks"])["text"].unstack("landmarks")


def table_3_5(rows_3_5: pd.DataFrame) -> pd.DataFrame:
    """Table 3.5 laid out: this run's mean rewards beside the thesis's.

    The mean reward per step of every policy (reward × speed), beside the thesis's "equal/infinite".
    """
    value = (
        rows_3_5.groupby(["policy", "reward", "speed"])["value"]
        .mean()
        .unstack(["reward", "speed"])
        .round(3)
    )
    thesis = THESIS_TABLE_3_5.set_axis(
        pd.MultiIndex.from_product([REWARDS, ["equal/infinite"]]), axis=1
    )
    return pd.concat({"this run (greedy, evaluation episodes)": value, _THESIS: thesis}, axis=1)


def summary(runs_3_4: pd.DataFrame, rows_3_5: pd.DataFrame, profile: str) -> dict:
    """Part 1's figures for ``summary.json``.

    Greedy and final scores by network and reward, the handcrafted policies at equal speed, the mean
    training time.
    """
    by = ["net", "reward"]
    equal = rows_3_5[(rows_3_5["speed"] == "equal") & rows_3_5["policy"].isin(HANDCRAFTED)]
    return {
        "profile": profile,
        "greedy": {
            f"{n}/{r}": float(v) for (n, r), v in runs_3_4.groupby(by)["greedy"].mean().items()
        },
        "final": {
            f"{n}/{r}": float(v) for (n, r), v in runs_3_4.groupby(by)["final"].mean().items()
        },
        "handcrafted_equal": {
            f"{p}/{r}": float(v)
            for p, r, v in equal[["policy", "reward", "value"]].itertuples(index=False)
        },
        "train_seconds_mean": float(runs_3_4["seconds"].mean()),
    }


# --------------------------------------------------------------------------------------------
# Part 2: the NAO scene


class _Recorder:
    """A one-environment NAO vector environment that records its episode.

    It keeps the viewer frame and the camera image before every step
    (:meth:`~.nao.env.NaoGazeEnv.frame`, ``render``).
    """

    def __init__(self, env: NaoGazeEnv) -> None:
        self.env, self.vec = env, env.as_vector()
        self.num_envs = 1
        self.frames: list[dict] = []
        self.images: list[np.ndarray] = []

    def reset(self, *, seed=None, options=None):
        return self.vec.reset(seed=seed, options=options)

    def step(self, actions):
        self.frames.append(self.env.frame())
        self.images.append(self.env.render())
        return self.vec.step(actions)


def _make_policy(agents: dict, name: str, reward: str):
    """A fresh policy for one episode: an agent's greedy policy, or a handcrafted one."""
    return agents[name][reward].policy(1) if name in agents else HANDCRAFTED[name](seed=0)


def run_transfer(
    sizes: Chapter3Sizes,
    agents: dict,
    rewards=REWARDS,
    progress: bool = True,
    record: tuple | None = None,
):
    """Part 2 (§3.6.2): policies run, without fine-tuning, in the NAO scene.

    In :class:`~.nao.env.NaoGazeEnv`, at equal speed, on ``sizes.nao_episodes`` seeded episodes
    (seeds ``EVAL_SEED + e``: the same people, speech and noise draws for every policy).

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
    rows, episodes = [], {}
    steps = sizes.nao_episode_steps
    jobs = [(name, reward) for reward in rewards for name in [*agents, *HANDCRAFTED]]
    bar = progress_bar(
        total=len(jobs) * sizes.nao_episodes, desc="NAO transfer", disable=not progress
    )
    for name, reward in jobs:
        env = NaoGazeEnv(reward=reward, episode_steps=steps)
        vec = env.as_vector()
        for e in range(sizes.nao_episodes):
            ev = evaluate(_make_policy(agents, name, reward), vec, steps, seed=EVAL_SEED + e)
            scores = {"value": ev.reward, "faces": ev.faces, "speaker_in_view": ev.speaker_in_view}
            rows.append({"policy": name, "reward": reward, "episode": e, **scores})
            bar.update(1)
        env.close()
    finish(bar)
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
        env = NaoGazeEnv(reward=reward, episode_steps=steps)
        recorder = _Recorder(env)
        evaluate(_make_policy(agents, name, reward), recorder, steps, seed=EVAL_SEED + int(which))
        env.close()
        recording = {"frames": recorder.frames, "images": recorder.images, "episode": int(which)}
    return table, episodes, recording


def nao_summary(rows_nao: pd.DataFrame, sizes: Chapter3Sizes, profile: str) -> dict:
    """Part 2's figures for ``nao_summary.json``: the mean reward per policy and reward."""
    mean = rows_nao.groupby(["policy", "reward"])["value"].mean()
    return {
        "profile": profile,
        "episodes": sizes.nao_episodes,
        "reward": {f"{p}/{r}": float(v) for (p, r), v in mean.items()},
    }
