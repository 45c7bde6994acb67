"""Experiment sizes of notebook 03 per profile (DESIGN §3): ``hw.profile().gaze``."""

from __future__ import annotations

from dataclasses import dataclass

from ..profiles import register_sizes

__all__ = ["Chapter3Sizes"]


@dataclass(frozen=True)
class Chapter3Sizes:
    """Sizes of notebook 03 (``hw.profile().gaze``).

    Attributes
    ----------
    train_steps : int
        Environment steps of one DQN training (the thesis: 150 000, §3.5).
    learning_starts : int
        Transitions collected before the first gradient step.
    runs : int
        Trainings (seeds) per row of Table 3.4, whose LFNet runs are also Table 3.5's.
    study_runs : int
        Trainings per row of Tables 3.1–3.3 and Fig. 3.5 (the thesis: 5 everywhere).
    windows, gammas, lstm_sizes : tuple
        The rows of Tables 3.1 (Δ_T + 1), 3.2 (γ) and 3.3.
    n_envs : int
        Environments stepped at once during training (:class:`~.dqn.DQNConfig`).
    eval_envs, eval_steps : int
        The evaluation episodes: ``eval_envs`` environments for ``eval_steps`` vector steps (a
        multiple of ``episode_steps``).
    episode_steps : int
        Length of an episode.
    nao_episodes, nao_episode_steps : int
        Part 2: the seeded episodes every policy meets in the NAO scene, and their length.
    figure_steps : int
        Steps of the episode drawn in Fig. 3.3 (random actions).
    avdiar_sequences : (int, int)
        Training and test sequences of the synthetic AVDIAR analogue (the thesis: 16 and 10,
        §3.6.3; each doubled by flipping).
    avdiar_seconds : float
        Length of each synthetic sequence (20.2 s: 100 decisions every 5 frames, §3.6.3).
    avdiar_train_steps, avdiar_runs : int
        The AVDIAR column's trainings: environment steps of one, and trainings per row of
        Table 3.4 and of Tables 3.1–3.3.
    avdiar_windows, avdiar_gammas, avdiar_lstm_sizes : tuple
        The AVDIAR column's rows of Tables 3.1, 3.2 and 3.3.
    transfer_episodes : int
        The paired seeded NAO episodes of the extended transfer table (face reward). A pilot
        (class, 12 episodes) gave a standard deviation of 0.39 for the per-episode difference
        LFNet − Ban+Body: 40 episodes detect a mean gap of 0.15 (one-sided 5 %, power 0.8),
        370 one of 0.05 (``full``: 400).
    finetune_steps : int
        Steps of DQN fine-tuning in the NAO scene.
    stats_steps : int
        Vector steps of the observation statistics per setting (random actions).
    """

    train_steps: int
    learning_starts: int
    runs: int
    study_runs: int
    windows: tuple[int, ...]
    gammas: tuple[float, ...]
    lstm_sizes: tuple[int, ...]
    n_envs: int
    eval_envs: int
    eval_steps: int
    episode_steps: int
    nao_episodes: int
    nao_episode_steps: int
    figure_steps: int = 30
    avdiar_sequences: tuple[int, int] = (16, 10)
    avdiar_seconds: float = 20.2
    avdiar_train_steps: int = 150_000
    avdiar_runs: int = 5
    avdiar_windows: tuple[int, ...] = (1, 2, 3, 5, 10, 20, 128)
    avdiar_gammas: tuple[float, ...] = (0.25, 0.5, 0.75, 0.9, 0.99)
    avdiar_lstm_sizes: tuple[int, ...] = (30, 60, 120)
    transfer_episodes: int = 400
    finetune_steps: int = 10_000
    stats_steps: int = 1_000

    def __post_init__(self) -> None:
        if self.eval_steps % self.episode_steps:
            raise ValueError(
                f"eval_steps ({self.eval_steps}) must be a multiple of episode_steps "
                f"({self.episode_steps})"
            )


register_sizes(
    "gaze",
    {
        "ci": Chapter3Sizes(
            train_steps=3_000,
            learning_starts=500,
            runs=1,
            study_runs=1,
            windows=(1, 5),
            gammas=(0.5, 0.9),
            lstm_sizes=(30, 60),
            n_envs=16,
            eval_envs=8,
            eval_steps=100,
            episode_steps=100,
            nao_episodes=2,
            nao_episode_steps=20,
            avdiar_sequences=(4, 2),
            avdiar_train_steps=2_000,
            avdiar_runs=1,
            avdiar_windows=(5,),
            avdiar_gammas=(0.9,),
            avdiar_lstm_sizes=(30,),
            transfer_episodes=2,
            finetune_steps=100,
            stats_steps=50,
        ),
        "class": Chapter3Sizes(
            train_steps=30_000,
            learning_starts=2_000,
            runs=2,
            study_runs=1,
            windows=(1, 3, 5, 10),
            gammas=(0.25, 0.5, 0.9, 0.99),
            lstm_sizes=(30, 60, 120),
            n_envs=16,
            eval_envs=32,
            eval_steps=1_000,
            episode_steps=100,
            nao_episodes=12,
            nao_episode_steps=100,
            avdiar_train_steps=10_000,
            avdiar_runs=1,
            avdiar_windows=(1, 5),
            avdiar_gammas=(0.5, 0.9, 0.99),
            avdiar_lstm_sizes=(30, 120),
            transfer_episodes=40,
            finetune_steps=3_000,
            stats_steps=300,
        ),
        "full": Chapter3Sizes(
            train_steps=150_000,
            learning_starts=2_000,
            runs=5,
            study_runs=5,
            windows=(1, 2, 3, 5, 10, 20, 128),
            gammas=(0.25, 0.5, 0.75, 0.9, 0.99),
            lstm_sizes=(30, 60, 120),
            n_envs=16,
            eval_envs=64,
            eval_steps=2_000,
            episode_steps=100,
            nao_episodes=50,
            nao_episode_steps=100,
        ),
    },
)
