"""The settings of the simulated gaze environment (Appendix A.1), as frozen data.

:class:`PeopleConfig` says how people move and speak (Algorithm 3 and A.1's speech model),
:class:`PerceptionConfig` what the robot's detectors observe and miss (§3.3, A.1). Each field
names where its value comes from: the thesis's section, or *ours* where the thesis gives no
number. Derive variants with ``dataclasses.replace(config, tau=0.5)``, which checks again::

    env = SimulatedGazeEnv(n_envs=16, reward="speaker", seed=0,
                           perception=PerceptionConfig(landmarks="face"))   # Fig. 3.5's dashes
"""

from __future__ import annotations

from dataclasses import dataclass

from ..validation import check_choice, check_int, check_real
from . import geometry as geo

__all__ = ["LANDMARK_MODES", "PeopleConfig", "PerceptionConfig"]

#: ``"body"``: all J = 18 landmarks are observed (§3.3); ``"face"``: only the face's (Fig. 3.5).
LANDMARK_MODES: tuple[str, ...] = ("body", "face")


def _pair(value, name: str, cast) -> tuple:
    try:
        pair = tuple(cast(v) for v in value)
    except (TypeError, ValueError):
        pair = ()
    if len(pair) != 2:
        raise ValueError(f"{name} must be a pair of numbers, got {value!r}")
    return pair


@dataclass(frozen=True)
class PeopleConfig:
    """How the simulated people move and speak (Algorithm 3, Appendix A.1).

    Attributes
    ----------
    max_persons : int
        N is drawn uniformly in 1 … ``max_persons`` per episode, 3 (Algorithm 3).
    xi : float
        ξ of the people's field [−ξ, ξ]², 1.4 (§3.6.3; A.1: ξ > 1).
    dt : float
        *Ours.* δ of Algorithm 3, seconds of person motion per step, 0.05: people then move
        0.025–0.05 units a step, a quarter to a half of a head step, so that the robot can
        track them.
    velocity_std : float
        *Ours.* σ of Algorithm 3's velocity noise, 0.2.
    max_speed : float
        *Ours.* Speeds are clipped to 1 unit/s per axis, the top of Algorithm 3's initial
        𝒰([−1, −0.5] ∪ [0.5, 1]).
    tau : float
        *Ours.* A.1's distance τ beyond which a person rarely moves, 0.75 (about a view width
        from the view's centre).
    pose_candidates : int
        *Ours.* M of Algorithm 3, the random poses among which the closest (eq. A.1) follows, 10.
    n_poses, pose_seed : int
        *Ours.* The procedural pose set (:func:`~.poses.make_pose_set`) standing in for
        AVDIAR's detections: 2 000 poses, seed 0.
    size_range : (float, float)
        *Ours.* A person's apparent body height (field units), uniform per person and episode
        in 0.5–1.0 (45°–90°: standing 1–2 m from NAO).
    speech_start, speech_stop : float
        *Ours.* A.1's Markov model of a speaker's status, silent → speaking and speaking →
        silent, 0.15 each per step.
    head_band : (float, float), optional
        *Ours, a safeguard the thesis does not have (off by default).* Domain randomisation
        towards a robot whose people's faces lie in a band of the field (the NAO scene:
        :mod:`~hri_workbench.gaze.transfer`): heads start uniformly in v ∈ ``head_band`` instead
        of [−1, 1] and turn back at its edges instead of at ±ξ.
    """

    max_persons: int = 3  # Algorithm 3
    xi: float = geo.XI  # §3.6.3
    dt: float = 0.05
    velocity_std: float = 0.2
    max_speed: float = 1.0
    tau: float = 0.75
    pose_candidates: int = 10
    n_poses: int = 2000
    pose_seed: int = 0
    size_range: tuple[float, float] = (0.5, 1.0)
    speech_start: float = 0.15
    speech_stop: float = 0.15
    head_band: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        check_int(self.max_persons, "max_persons", low=1)
        check_real(self.xi, "xi (the people's field contains the reach)", low=1.0)
        check_real(self.dt, "dt", low=0.0, low_open=True)
        check_real(self.velocity_std, "velocity_std", low=0.0)
        check_real(self.max_speed, "max_speed", low=0.0, low_open=True)
        check_real(self.tau, "tau", low=0.0, low_open=True)
        check_int(self.pose_candidates, "pose_candidates", low=1)
        check_int(self.n_poses, "n_poses", low=1)
        check_int(self.pose_seed, "pose_seed", low=0)
        low, high = _pair(self.size_range, "size_range", float)
        check_real(low, "size_range[0]", low=0.0, low_open=True)
        check_real(high, "size_range[1]", low=low)
        object.__setattr__(self, "size_range", (low, high))
        check_real(self.speech_start, "speech_start", low=0.0, high=1.0)
        check_real(self.speech_stop, "speech_stop", low=0.0, high=1.0)
        if self.head_band is not None:
            low, high = _pair(self.head_band, "head_band", float)
            check_real(low, "head_band[0]", low=-self.xi)
            check_real(high, "head_band[1]", low=low, high=self.xi)
            object.__setattr__(self, "head_band", (low, high))


@dataclass(frozen=True)
class PerceptionConfig:
    """What the robot's detectors observe and miss (§3.3, Appendix A.1).

    Attributes
    ----------
    landmarks : {"body", "face"}
        Observe all 18 landmarks of the pose estimator (§3.3), or only the face's (the dashed
        curves of Fig. 3.5).
    grid, audio_grid : (int, int)
        K × L of the visual and audio grids, 7 × 5 (§3.6.3).
    face_miss, landmark_miss : float
        *Ours.* A.1's random misses of the detector ("we randomly ignore some faces"): a whole
        face with probability 0.1, any one landmark with 0.05, at each step.
    ssl_miss, false_speech : float
        *Ours.* A.1's wrong speech-source localisations: a speaking person is not heard with
        probability 0.1; a source tied to nobody is reported with probability 0.05.
    """

    landmarks: str = "body"  # §3.3
    grid: tuple[int, int] = geo.GRID  # §3.6.3
    audio_grid: tuple[int, int] = geo.GRID  # §3.6.3
    face_miss: float = 0.1
    landmark_miss: float = 0.05
    ssl_miss: float = 0.1
    false_speech: float = 0.05

    def __post_init__(self) -> None:
        check_choice(self.landmarks, "landmarks", LANDMARK_MODES)
        for name in ("grid", "audio_grid"):
            columns, rows = _pair(getattr(self, name), name, int)
            check_int(columns, f"{name}[0]", low=1)
            check_int(rows, f"{name}[1]", low=1)
            object.__setattr__(self, name, (columns, rows))
        for name in ("face_miss", "landmark_miss", "ssl_miss", "false_speech"):
            check_real(getattr(self, name), name, low=0.0, high=1.0)
