"""The AVDIAR column of notebook 03: Tables 3.1–3.5 and Fig. 3.4 on recorded sequences (§3.6.1).

The thesis reports every table twice, on AVDIAR and on its simulator. Here the AVDIAR column runs
on :class:`~.recorded.RecordedGazeEnv` — the synthetic AVDIAR analogue of
:mod:`hri_workbench.data.avdiar_synth` by default, real AVDIAR unchanged where it is at hand
(:mod:`hri_workbench.data.avdiar`). The protocol is §3.6.3's: train on the 16 training sequences
and their flipped copies, score on every test sequence and its flipped copy, three passes from
seeded faceless starts — the same episodes for every agent and handcrafted policy, so the scores
are paired. Each training is scored twice like the thesis's *Training* and *Test* columns: the
greedy policy by that protocol on the training sequences (``train_greedy``) and on the test
sequences (``greedy``); ``final`` is the mean reward over the training's last 10 000 steps, as
for the simulator (ε = 0.1 by then).

Sizes: ``hw.profile().gaze``'s ``avdiar_*`` fields (:class:`~.sizes.Chapter3Sizes`).

**The real set.** Every ``run_*`` function takes ``dataset``: None (default) plays the synthetic
analogue, ``"avdiar"`` the registered real AVDIAR's split (``hri-workbench data add avdiar
AVDIAR.zip``; notebook 03's cell tagged ``dataset`` chooses, :func:`hri_workbench.data.choose`).
The name travels with the trainings' jobs as a plain value and each worker resolves the
registered files itself (:func:`~.recorded.dataset_root`). A real row's settings hold
``dataset`` (:func:`row`): its runs are kept and reused apart from the synthetic ones, its table
rows have a ``dataset`` column, and the laid-out tables name it in their header. On the real set
every sequence of its split is played (the profile's ``avdiar_sequences`` and
``avdiar_seconds`` size the synthetic analogue only).
"""

from __future__ import annotations

import pandas as pd

from ..data.avdiar import sequence_names
from ..progress import progress_bar
from ..reports import Claim, mark_not_run
from ..stats.tables import mean_std
from .contract import REWARDS
from .dqn import DQNConfig
from .evaluation import evaluate
from .experiments import EVAL_SEED, make_env, run_grid
from .networks import NETWORKS
from .policies import HANDCRAFTED
from .recorded import check_dataset, dataset_root
from .runs import Runs, episode_rewards
from .sizes import Chapter3Sizes
from .thesis import (
    THESIS_AVDIAR_TABLE_3_1,
    THESIS_AVDIAR_TABLE_3_2,
    THESIS_AVDIAR_TABLE_3_3,
    THESIS_AVDIAR_TABLE_3_4_MEAN,
    THESIS_AVDIAR_TABLE_3_4_STD,
    THESIS_AVDIAR_TABLE_3_5_EQUAL,
    THESIS_AVDIAR_TABLE_3_5_INFINITE,
)

__all__ = [
    "STUDIES",
    "claims",
    "label",
    "row",
    "run_study",
    "run_table_3_4",
    "run_table_3_5",
    "study_table",
    "summary",
    "table_3_4",
    "table_3_5",
]

STUDIES = {
    "window": THESIS_AVDIAR_TABLE_3_1,
    "gamma": THESIS_AVDIAR_TABLE_3_2,
    "lstm_size": THESIS_AVDIAR_TABLE_3_3,
}
_VALUES = {"window": "avdiar_windows", "gamma": "avdiar_gammas", "lstm_size": "avdiar_lstm_sizes"}
_THESIS = "thesis (AVDIAR)"
_ROW = {"env": "recorded"}


def row(dataset: str | None = None) -> dict:
    """The settings that mark a recorded row: ``{"env": "recorded"}``, plus ``dataset`` if real.

    ``runs.get(net="LFNet", reward="face", **row(dataset))`` finds a run of :func:`run_table_3_4`.
    """
    name = check_dataset(dataset)
    return dict(_ROW) if name is None else {**_ROW, "dataset": name}


def label(dataset: str | None = None) -> str:
    """What the sequences are, for titles: "AVDIAR analogue" or "AVDIAR (registered real set)"."""
    real = row(dataset).get("dataset") is not None
    return "AVDIAR (registered real set)" if real else "AVDIAR analogue"


def _named(header: str, runs: pd.DataFrame) -> str:
    """``header`` naming the real data set the runs were computed on (unchanged: synthetic).

    Raises ValueError where ``runs`` mixes data sets: a table is computed on one.
    """
    if "dataset" not in runs:
        return header
    names = set(runs["dataset"].fillna("synthetic"))
    if len(names) > 1:
        raise ValueError(f"the runs mix data sets {sorted(names)}: lay out one at a time")
    (name,) = names or {"synthetic"}
    if name == "synthetic":
        return header
    return f"{header[:-1]}, {name})" if header.endswith(")") else f"{header} ({name})"


def _text(mean, std) -> pd.DataFrame:
    return mean.map("{:.2f}".format) + " ± " + std.map("{:.2f}".format)


def run_table_3_4(sizes: Chapter3Sizes, nets=None, progress: bool = True, reuse=None, dataset=None):
    """Table 3.4 on the recorded sequences: every network × both rewards.

    ``sizes.avdiar_runs`` trainings each of ``sizes.avdiar_train_steps`` steps; returns
    :func:`~.experiments.run_grid`'s (table, :class:`~.runs.Runs`). ``dataset="avdiar"``: on
    the registered real set (see the module docstring).
    """
    marks = row(dataset)
    rows = [{"net": n, "reward": r, **marks} for r in REWARDS for n in (nets or NETWORKS)]
    return run_grid(
        rows, sizes.avdiar_runs, sizes, desc="Table 3.4 (AVDIAR)", reuse=reuse, progress=progress
    )


def run_study(
    param: str,
    sizes: Chapter3Sizes,
    values=None,
    reuse=None,
    progress: bool = True,
    dataset=None,
):
    """Tables 3.1–3.3 on the recorded sequences: LFNet, face reward, one setting varied.

    ``values`` default to the profile's (``sizes.avdiar_windows`` …); the default value's row
    is Table 3.4's, taken from ``reuse`` when given (on the same ``dataset`` only).
    """
    if param not in STUDIES:
        raise ValueError(f"param must be 'window', 'gamma' or 'lstm_size', got {param!r}")
    values = getattr(sizes, _VALUES[param]) if values is None else values
    default = getattr(DQNConfig(), param)
    base = {"net": "LFNet", "reward": "face", **row(dataset)}
    rows = [dict(base, **({} if v == default else {param: v})) for v in values]
    table, out = run_grid(
        rows, sizes.avdiar_runs, sizes, desc=f"{param} (AVDIAR)", reuse=reuse, progress=progress
    )
    filled = table[param].fillna(default) if param in table else default
    table[param] = pd.Series(filled, index=table.index).astype(type(default))
    return table, out


def run_table_3_5(
    sizes: Chapter3Sizes,
    runs: Runs | None = None,
    nets=("LFNet",),
    progress=True,
    dataset=None,
):
    """Table 3.5 on the recorded test episodes: the handcrafted policies, and the agents.

    Every handcrafted policy at equal and infinite speed, and the greedy policies of the
    ``nets`` of ``runs`` (:func:`run_table_3_4`'s on the same ``dataset``), on the same seeded
    test episodes. On a real set every row has a ``dataset`` column.

    Returns
    -------
    (pandas.DataFrame, dict)
        One row per (policy, reward, speed[, run]) with the mean reward per step; the
        per-episode rewards by (policy, reward, speed) for paired tests (agents: first run).
    """
    rows, episodes = [], {}
    marks = row(dataset)
    named = {"dataset": marks["dataset"]} if "dataset" in marks else {}
    jobs = [(n, r, s) for r in REWARDS for n in HANDCRAFTED for s in ("equal", "infinite")]
    for name, reward, speed in progress_bar(jobs, desc="Table 3.5 (AVDIAR)", disable=not progress):
        env = make_env(reward, None, EVAL_SEED, sizes, "body", "recorded", "test", **named)
        res = evaluate(HANDCRAFTED[name](seed=0), env, env.test_steps(), EVAL_SEED, speed)
        rows.append({"policy": name, "reward": reward, "speed": speed, "value": res.reward})
        rows[-1].update(named)
        episodes[(name, reward, speed)] = episode_rewards(res.rewards, env.test_episode_steps)
    agents = [(net, reward) for net in nets for reward in REWARDS] if runs is not None else []
    for net, reward in agents:
        trained = runs[{"net": net, "reward": reward, **marks}]
        for i, run in enumerate(trained):
            one = {"policy": net, "reward": reward, "speed": "equal", "value": run.greedy}
            rows.append({**one, "run": i, "train": run.info.get("train_greedy"), **named})
        episodes[(net, reward, "equal")] = trained[0].episodes
    return pd.DataFrame(rows), episodes


# --------------------------------------------------------------------------------------------
# the tables beside the thesis's


def table_3_4(runs_3_4: pd.DataFrame) -> pd.DataFrame:
    """Table 3.4 (AVDIAR): training and test greedy scores per network and reward."""
    ours = pd.concat(
        {
            (reward, split): mean_std(runs_3_4[runs_3_4["reward"] == reward], col, "net")["text"]
            for reward in REWARDS
            for split, col in (("train", "train_greedy"), ("test", "greedy"))
        },
        axis=1,
    )
    thesis = _text(THESIS_AVDIAR_TABLE_3_4_MEAN, THESIS_AVDIAR_TABLE_3_4_STD)
    return pd.concat({_named("this run (greedy)", runs_3_4): ours, _THESIS: thesis}, axis=1)


def study_table(runs: pd.DataFrame, param: str) -> pd.DataFrame:
    """Tables 3.1–3.3 (AVDIAR): training / test greedy scores and seconds per value."""
    ours = pd.concat(
        {
            "train": mean_std(runs, "train_greedy", param)["text"],
            "test": mean_std(runs, "greedy", param)["text"],
        },
        axis=1,
    )
    ours["seconds"] = runs.groupby(param)["seconds"].mean().round(1)
    th = STUDIES[param]
    thesis = pd.DataFrame(
        {
            "train": _text(th["train"], th["train_std"]),
            "test": _text(th["test"], th["test_std"]),
            **({"seconds": th["time_s"]} if "time_s" in th else {}),
        }
    )
    ours_name = _named("this run", runs)
    table = pd.concat({ours_name: ours, _THESIS: thesis}, axis=1).sort_index()
    return mark_not_run(table, ours_name)


def table_3_5(rows_3_5: pd.DataFrame) -> pd.DataFrame:
    """Table 3.5 (AVDIAR): this run's mean rewards beside the thesis's "equal/infinite"."""
    value = (
        rows_3_5.groupby(["policy", "reward", "speed"])["value"]
        .mean()
        .unstack(["reward", "speed"])
        .round(3)
    )
    thesis = (
        THESIS_AVDIAR_TABLE_3_5_EQUAL.map("{:.2f}".format)
        + "/"
        + THESIS_AVDIAR_TABLE_3_5_INFINITE.map("{:.2f}".format)
    )
    lfnet = THESIS_AVDIAR_TABLE_3_4_MEAN.xs("test", axis=1, level=1).loc[["LFNet"]]
    thesis = pd.concat([thesis, lfnet.map("{:.2f}".format)])
    thesis = thesis.set_axis(pd.MultiIndex.from_product([REWARDS, ["equal/infinite"]]), axis=1)
    ours = _named("this run (test episodes)", rows_3_5)
    return pd.concat({ours: value, _THESIS: thesis}, axis=1)


def claims(runs_3_4: pd.DataFrame, rows_3_5: pd.DataFrame, runs_3_2=None) -> list[Claim]:
    """The thesis's AVDIAR claims, checked with this run's greedy test scores.

    *LFNet* beats every handcrafted policy at equal speed; *Center* is the best of [6]'s
    variants; and, with ``runs_3_2`` (Table 3.2's runs), high γ overfits more: the gap between
    training and test is larger at the highest γ than at the lowest.
    """
    greedy = runs_3_4.groupby(["net", "reward"])["greedy"].mean()
    equal = rows_3_5[(rows_3_5["speed"] == "equal") & rows_3_5["policy"].isin(HANDCRAFTED)]
    by = equal.groupby(["reward", "policy"])["value"].mean()
    out = []
    for reward in REWARDS:
        best = by[reward].idxmax()
        ours = greedy.get(("LFNet", reward))
        if ours is not None:
            th = THESIS_AVDIAR_TABLE_3_4_MEAN[(reward, "test")]["LFNet"]
            out.append(
                Claim(
                    f"AVDIAR: LFNet beats every handcrafted policy at equal speed ({reward})",
                    f"{th:.2f} vs {THESIS_AVDIAR_TABLE_3_5_EQUAL[reward].max():.2f}",
                    f"{ours:.3f} vs {best} {by[reward][best]:.3f}",
                    bool(ours > by[reward][best]),
                )
            )
        ban = by[reward][[n for n in by[reward].index if n.startswith("Ban+")]]
        th_ban = THESIS_AVDIAR_TABLE_3_5_EQUAL[reward].filter(like="Ban+")
        out.append(
            Claim(
                f"AVDIAR: Ban+Center is the best of [6]'s variants at equal speed ({reward})",
                f"{th_ban.idxmax()} {th_ban.max():.2f}",
                f"{ban.idxmax()} {ban.max():.3f}",
                bool(ban.idxmax() == "Ban+Center"),
            )
        )
    if runs_3_2 is not None and runs_3_2["gamma"].nunique() > 1:
        gap = (runs_3_2["train_greedy"] - runs_3_2["greedy"]).groupby(runs_3_2["gamma"]).mean()
        th = THESIS_AVDIAR_TABLE_3_2
        th_gap = ", ".join(f"{g}: {v:.2f}" for g, v in (th["train"] - th["test"]).items())
        out.append(
            Claim(
                "AVDIAR, Table 3.2: high γ overfits (larger training − test gap at the top γ)",
                th_gap,
                ", ".join(f"{g}: {v:.3f}" for g, v in gap.items()),
                bool(gap.iloc[-1] > gap.iloc[0]),
            )
        )
    return out


def summary(
    runs_3_4: pd.DataFrame,
    rows_3_5: pd.DataFrame,
    sizes: Chapter3Sizes,
    profile: str,
    dataset=None,
):
    """The AVDIAR column's figures for ``avdiar_summary.json``.

    On a real set (``dataset``) the summary names it and counts its sequences.
    """
    by = ["net", "reward"]
    equal = rows_3_5[(rows_3_5["speed"] == "equal") & rows_3_5["policy"].isin(HANDCRAFTED)]
    sequences = {"train": sizes.avdiar_sequences[0], "test": sizes.avdiar_sequences[1]}
    named = {}
    if row(dataset).get("dataset") is not None:
        root = dataset_root(dataset)
        sequences = {split: len(sequence_names(root, split)) for split in ("train", "test")}
        named = {"dataset": row(dataset)["dataset"]}
    return {
        "profile": profile,
        **named,
        "sequences": sequences,
        "train_steps": sizes.avdiar_train_steps,
        "test_greedy": {
            f"{n}/{r}": float(v) for (n, r), v in runs_3_4.groupby(by)["greedy"].mean().items()
        },
        "train_greedy": {
            f"{n}/{r}": float(v)
            for (n, r), v in runs_3_4.groupby(by)["train_greedy"].mean().items()
        },
        "handcrafted_equal": {
            f"{p}/{r}": float(v)
            for p, r, v in equal[["policy", "reward", "value"]].itertuples(index=False)
        },
    }
