"""The thesis's numbers for chapter 3 and the claims that notebook 03 checks against its run.

The tables are the *Simulated* columns of Tables 3.1–3.5 (§3.6.5: mean and standard deviation
over 5 runs); the AVDIAR columns (``THESIS_AVDIAR_*``) are for the recorded environment's
(:mod:`.avdiar_column`). :func:`claims` gives part 1's claims
(``thesis_claims``), :func:`nao_claims` part 2's (``nao_claims``), both lists of
:class:`hri_workbench.reports.Claim` for :func:`hri_workbench.reports.save_claims`.
"""

from __future__ import annotations

import dataclasses

import pandas as pd

from ..reports import Claim
from .contract import REWARDS
from .policies import HANDCRAFTED

__all__ = [
    "THESIS_TABLE_3_1",
    "THESIS_TABLE_3_2",
    "THESIS_TABLE_3_3",
    "THESIS_TABLE_3_4",
    "THESIS_TABLE_3_4_MEAN",
    "THESIS_TABLE_3_4_STD",
    "THESIS_TABLE_3_5",
    "THESIS_TABLE_3_5_EQUAL",
    "THESIS_TABLE_3_5_INFINITE",
    "claims",
    "nao_claims",
]

_NETS = pd.Index(["AudNet", "VisNet", "EFNet", "LFNet"], name="net")
_HANDCRAFTED = pd.Index(["Ban+Rand", "Ban+Center", "Ban+Body", "Ban+Audio", "Bennewitz"])

#: Table 3.1: the window Δ_T + 1 (LFNet, face reward), with the training time in seconds.
THESIS_TABLE_3_1 = pd.DataFrame(
    {
        "reward": [0.26, 0.36, 0.42, 0.43, 0.40, 0.42, 0.41],
        "std": [0.04, 0.04, 0.02, 0.01, 0.02, 0.02, 0.03],
        "time_s": [3070, 3090, 2980, 3400, 3850, 5350, 52980],
    },
    index=pd.Index([1, 2, 3, 5, 10, 20, 128], name="window"),
)
#: Table 3.2: the discount factor γ.
THESIS_TABLE_3_2 = pd.DataFrame(
    {"reward": [0.33, 0.35, 0.43, 0.42, 0.42], "std": [0.09, 0.08, 0.11, 0.12, 0.12]},
    index=pd.Index([0.25, 0.5, 0.75, 0.9, 0.99], name="gamma"),
)
#: Table 3.3: the LSTM's output size.
THESIS_TABLE_3_3 = pd.DataFrame(
    {"reward": [0.42, 0.43, 0.41], "std": [0.11, 0.12, 0.10]},
    index=pd.Index([30, 60, 120], name="lstm_size"),
)
#: Table 3.4: the four networks under both rewards, mean and std.
THESIS_TABLE_3_4_MEAN = pd.DataFrame(
    {"face": [0.21, 0.37, 0.41, 0.42], "speaker": [0.33, 0.45, 0.53, 0.52]}, index=_NETS
)
THESIS_TABLE_3_4_STD = pd.DataFrame(
    {"face": [0.01, 0.04, 0.03, 0.01], "speaker": [0.01, 0.06, 0.03, 0.03]}, index=_NETS
)
#: Table 3.4 as printed: "mean ± std".
THESIS_TABLE_3_4 = THESIS_TABLE_3_4_MEAN.map("{:.2f}".format) + (
    " ± " + THESIS_TABLE_3_4_STD.map("{:.2f}".format)
)
#: Table 3.5: the handcrafted policies at equal and at infinite head speed.
THESIS_TABLE_3_5_EQUAL = pd.DataFrame(
    {"face": [0.25, 0.14, 0.27, 0.32, 0.30], "speaker": [0.40, 0.28, 0.39, 0.43, 0.35]},
    index=_HANDCRAFTED,
)
THESIS_TABLE_3_5_INFINITE = pd.DataFrame(
    {"face": [0.26, 0.11, 0.26, 0.39, 0.42], "speaker": [0.37, 0.29, 0.37, 0.48, 0.50]},
    index=_HANDCRAFTED,
)
#: Table 3.5 as printed: "equal/infinite" per policy, and LFNet's row of Table 3.4.
THESIS_TABLE_3_5 = pd.concat(
    [
        THESIS_TABLE_3_5_EQUAL.map("{:.2f}".format)
        + "/"
        + THESIS_TABLE_3_5_INFINITE.map("{:.2f}".format),
        THESIS_TABLE_3_4.loc[["LFNet"]],
    ]
).rename_axis("policy")


def _beats(claim: str, ours: tuple[float, float], thesis=None) -> Claim:
    """A claim that A scores higher than B: this run's scores to 3 decimals, the thesis's to 2."""
    c = Claim.versus(claim, ours, lower_is_better=False, fmt="{:.3f}")
    text = "" if thesis is None else " vs ".join(f"{float(v):.2f}" for v in thesis)
    return dataclasses.replace(c, thesis=text)


def _window_claim(runs_3_1: pd.DataFrame) -> Claim:
    window = runs_3_1.groupby("window")["greedy"].mean()
    thesis = THESIS_TABLE_3_1["reward"]
    return Claim(
        "Table 3.1: a window of one observation is the worst",
        ", ".join(f"{k}: {v:.2f}" for k, v in thesis.items()),
        ", ".join(f"{k}: {v:.3f}" for k, v in window.items()),
        bool(window.idxmin() == 1) if 1 in window.index else None,
    )


def claims(
    runs_3_4: pd.DataFrame,
    rows_3_5: pd.DataFrame,
    runs_3_1: pd.DataFrame,
    runs_3_5f: pd.DataFrame,
    nets=("LFNet", "EFNet"),
) -> list[Claim]:
    """Part 1's claims of the thesis, checked with the greedy scores of this run.

    Parameters
    ----------
    runs_3_4, rows_3_5, runs_3_1, runs_3_5f : pandas.DataFrame
        The tables of :func:`~.experiments.run_table_3_4`, :func:`~.experiments.run_table_3_5`,
        :func:`~.experiments.run_study` (``"window"``) and :func:`~.experiments.run_figure_3_5`.
    nets : sequence of str
        The networks set against the handcrafted policies (Table 3.5).

    Returns
    -------
    list of hri_workbench.reports.Claim
    """
    greedy = runs_3_4.groupby(["net", "reward"])["greedy"].mean()
    equal = rows_3_5[(rows_3_5["speed"] == "equal") & rows_3_5["policy"].isin(HANDCRAFTED)]
    best = equal.groupby("reward")["value"].max()
    out = [
        _beats(
            f"{net} beats the best handcrafted policy at equal speed ({reward} reward)",
            (greedy[(net, reward)], best[reward]),
            (THESIS_TABLE_3_4_MEAN.loc[net, reward], THESIS_TABLE_3_5_EQUAL[reward].max()),
        )
        for net in nets
        for reward in REWARDS
    ]
    out += [
        _beats(
            f"VisNet beats AudNet ({reward} reward)",
            (greedy[("VisNet", reward)], greedy[("AudNet", reward)]),
            THESIS_TABLE_3_4_MEAN.loc[["VisNet", "AudNet"], reward],
        )
        for reward in REWARDS
    ]
    out.append(_window_claim(runs_3_1))
    f35 = runs_3_5f.groupby(["reward", "landmarks"])["greedy"].mean()
    out += [
        _beats(
            f"Fig. 3.5: full-body landmarks beat faces only ({reward} reward)",
            (f35[(reward, "body")], f35[(reward, "face")]),
        )
        for reward in REWARDS
    ]
    return out


def nao_claims(rows_nao: pd.DataFrame) -> list[Claim]:
    """Part 2's claims: the agents beat the handcrafted policies in the NAO scene.

    Per reward; the thesis shows it qualitatively (§3.6.5, Fig. 3.7).

    Parameters
    ----------
    rows_nao : pandas.DataFrame
        :func:`~.experiments.run_transfer`'s table; its policies other than the handcrafted ones are
        the agents.

    Returns
    -------
    list of hri_workbench.reports.Claim
        This run's text names the best handcrafted policy (the first by name on a tie).
    """
    mean = rows_nao.groupby(["policy", "reward"])["value"].mean()
    agents = [name for name in rows_nao["policy"].unique() if name not in HANDCRAFTED]
    handcrafted = [name for name in mean.index.get_level_values(0).unique() if name in HANDCRAFTED]
    out = []
    for net in agents:
        for reward in REWARDS:
            best = max(handcrafted, key=lambda n, r=reward: mean[(n, r)])
            ours, theirs = mean[(net, reward)], mean[(best, reward)]
            out.append(
                Claim(
                    f"{net} trained in simulation beats every handcrafted policy on NAO "
                    f"({reward} reward)",
                    "",
                    f"{ours:.3f} vs {best} {theirs:.3f}",
                    bool(ours > theirs),
                )
            )
    return out


# --------------------------------------------------------------------------------------------
# The AVDIAR columns (§3.6.5), for the recorded environment (:mod:`.recorded`)

#: Table 3.1, AVDIAR: training and test reward by window Δ_T + 1 (LFNet, face reward), with the
#: training time in seconds; standard deviations over 5 runs.
THESIS_AVDIAR_TABLE_3_1 = pd.DataFrame(
    {
        "train": [1.92, 1.94, 1.93, 1.94, 1.94, 1.96, 1.94],
        "train_std": [0.03, 0.02, 0.01, 0.02, 0.02, 0.01, 0.02],
        "test": [1.82, 1.85, 1.84, 1.84, 1.84, 1.82, 1.82],
        "test_std": [0.03, 0.02, 0.01, 0.02, 0.02, 0.02, 0.03],
        "time_s": [3050, 2250, 2950, 3300, 2050, 3000, 18900],
    },
    index=pd.Index([1, 2, 3, 5, 10, 20, 128], name="window"),
)
#: Table 3.2, AVDIAR: by discount factor γ.
THESIS_AVDIAR_TABLE_3_2 = pd.DataFrame(
    {
        "train": [1.96, 1.96, 1.96, 1.94, 1.95],
        "train_std": [0.02, 0.02, 0.02, 0.02, 0.01],
        "test": [1.85, 1.86, 1.85, 1.83, 1.84],
        "test_std": [0.02, 0.03, 0.02, 0.02, 0.02],
    },
    index=pd.Index([0.25, 0.5, 0.75, 0.9, 0.99], name="gamma"),
)
#: Table 3.3, AVDIAR: by LSTM size.
THESIS_AVDIAR_TABLE_3_3 = pd.DataFrame(
    {
        "train": [1.96, 1.95, 1.92],
        "train_std": [0.01, 0.02, 0.04],
        "test": [1.85, 1.86, 1.87],
        "test_std": [0.03, 0.02, 0.02],
    },
    index=pd.Index([30, 60, 120], name="lstm_size"),
)
#: Table 3.4, AVDIAR: training and test reward per network and reward (means).
THESIS_AVDIAR_TABLE_3_4_MEAN = pd.DataFrame(
    {
        ("face", "train"): [1.50, 1.89, 1.90, 1.96],
        ("face", "test"): [1.47, 1.85, 1.81, 1.83],
        ("speaker", "train"): [1.92, 2.32, 2.40, 2.43],
        ("speaker", "test"): [1.82, 2.23, 2.22, 2.29],
    },
    index=_NETS,
)
THESIS_AVDIAR_TABLE_3_4_STD = pd.DataFrame(
    {
        ("face", "train"): [0.03, 0.03, 0.03, 0.02],
        ("face", "test"): [0.04, 0.02, 0.04, 0.02],
        ("speaker", "train"): [0.02, 0.04, 0.02, 0.02],
        ("speaker", "test"): [0.03, 0.03, 0.03, 0.02],
    },
    index=_NETS,
)
#: Table 3.5, AVDIAR: the handcrafted policies at equal and infinite head speed.
THESIS_AVDIAR_TABLE_3_5_EQUAL = pd.DataFrame(
    {"face": [1.19, 1.62, 1.23, 1.54, 1.56], "speaker": [1.45, 1.95, 1.40, 1.84, 2.07]},
    index=_HANDCRAFTED,
)
THESIS_AVDIAR_TABLE_3_5_INFINITE = pd.DataFrame(
    {"face": [1.21, 1.68, 1.20, 1.63, 1.55], "speaker": [1.59, 2.01, 1.52, 2.06, 2.05]},
    index=_HANDCRAFTED,
)
