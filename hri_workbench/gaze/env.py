"""The simulated audio-visual gaze environment of §3.5 and Appendix A.1, vectorised with numpy.

Written by hand (no library simulates this environment): people move by Algorithm 3 in the
field [−ξ, ξ]², ξ = 1.4; the robot turns its head θ_t within [−1, 1]² and sees the rectangle
F_t around it (sizes and steps from NAO: :mod:`.geometry`); a speech-source detector hears the
speakers' directions on the horizontal axis only (A.1).

One step, for every environment at once:

1. the action moves θ by one head step (§3.3; stopped at the limits of [−1, 1]²), or
   :meth:`SimulatedGazeEnv.step_to` makes it jump (the *infinite speed* of Table 3.5);
2. each person stays or moves (Algorithm 3) with A.1's probabilities: never seen (their head
   never inside F): still; head in F_t: 95 %; farther than τ from θ_t: 25 %; near F or
   unreachable (outside [−1, 1]²): 85 %. A move is h ← h + δ(ḣ + 𝒩(0, σ²)), ḣ ← (h_new −
   h)/δ; a stay draws a new direction ḣ ~ 𝒰([−1, −0.5] ∪ [0.5, 1])². Leaving sideways, a
   person wraps to the other side (same velocity) or turns back, with equal chance; leaving
   vertically, they turn back. Each person's pose then moves to the closest (eq. A.1) of M
   poses drawn from the pose set (:mod:`.poses`);
3. speech: each episode draws one of three situations with equal chance — nobody, one person
   or two persons speaking (A.1); each speaker's status follows a two-state Markov chain;
   the detector misses a speaking person with probability ``ssl_miss`` and reports a false
   source (not tied to a person, anywhere in [−1, 1]²) with probability ``false_speech``;
4. the observation O_{t+1} = (Θ, V, W) (§3.3): the landmarks of every person that lie in
   F_{t+1} and are visible in the pose, minus the detector's misses (a whole face with
   probability ``face_miss``, any landmark with ``landmark_miss``), on the K_v × L_v × J grid;
   the detected speech directions on the K_a × L_a audio grid (a whole column: no elevation);
5. the reward (eq. 3.1) R_t = F_{t+1} + α Σ_{t+1}: F the faces detected (a person with at
   least one of nose, eyes, ears detected), Σ = 1 when a detected speech source lies in the
   view (a person's source is at their head; the agent's audio grid only tells its column).

The settings are data (:mod:`.config`): :class:`~.config.PeopleConfig` (Algorithm 3 and the
speech model) and :class:`~.config.PerceptionConfig` (the grids and the detectors' misses), each
field with its source, the thesis's section or *ours* where the thesis gives no number. Ours
besides: α = 1 for ``reward="speaker"`` (:data:`~.contract.SPEAKER_ALPHA`; the thesis only says
α > 0), episodes of 100 steps (30 s at NAO's 0.3 s per step, §3.6.3). Every episode starts with
no face in view (§3.6.3). The spaces, reward and info are the contract of :mod:`.contract`.
"""

from __future__ import annotations

from typing import ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ..validation import check_int
from . import geometry as geo
from .config import LANDMARK_MODES, PeopleConfig, PerceptionConfig
from .contract import (
    REWARDS,
    SPEAKER_ALPHA,
    check_targets,
    end_of_step,
    gaze_spaces,
    speaker_weight,
)
from .motion import P_MOVE_FAR, P_MOVE_IN_VIEW, P_MOVE_NEAR, move_probabilities, signed_uniform
from .poses import distance_matrix

__all__ = [
    "LANDMARK_MODES",
    "P_MOVE_FAR",
    "P_MOVE_IN_VIEW",
    "P_MOVE_NEAR",
    "REWARDS",
    "SPEAKER_ALPHA",
    "PeopleConfig",
    "PerceptionConfig",
    "SimulatedGazeEnv",
    "SingleGazeEnv",
]


def _config(value, cls, name: str):
    if value is None:
        return cls()
    if not isinstance(value, cls):
        raise TypeError(f"{name} must be a {cls.__name__}, got {type(value).__name__}")
    return value


class SimulatedGazeEnv(VectorEnv):
    """``n_envs`` simulated gaze-control environments stepped at once (Appendix A.1).

    Observations are dicts of arrays with a leading ``n_envs`` axis: ``"motor"`` θ_t (float32,
    (n, 2)), ``"visual"`` V_t (int8, (n, K_v, L_v, J)), ``"audio"`` W_t (int8, (n, K_a, L_a));
    see :mod:`.geometry` for the grid conventions. Actions: :data:`~.geometry.ACTIONS`.
    ``info`` holds ``faces``, ``persons``, ``speaker_in_view`` (the terms of eq. 3.1 at t + 1)
    for every environment. Episodes end by truncation after ``episode_steps`` steps and reset
    in the same step (``metadata["autoreset_mode"]`` is SAME_STEP): the returned observation
    is the new episode's first and ``info["final_obs"]`` / ``info["_final_obs"]`` hold the
    last one.

    Parameters
    ----------
    n_envs : int, default 1
    reward : {"face", "speaker"}
        *Face_reward* (α = 0) or *Speaker_reward* (α > 0), eq. (3.1).
    alpha : float, optional
        α of eq. (3.1); default 0 for "face", :data:`~.contract.SPEAKER_ALPHA` for "speaker".
    episode_steps : int, default 100
    people : PeopleConfig, optional
        How people move and speak (Algorithm 3, A.1); the defaults by default.
    perception : PerceptionConfig, optional
        The grids and the detectors' misses (§3.3, A.1); ``PerceptionConfig(landmarks="face")``
        observes only the face landmarks (the dashed curves of Fig. 3.5).
    seed : int, optional
        Seed used by the first :meth:`reset` without one.
    reach_v : (float, float), optional
        *Ours, off by default* (domain randomisation, :mod:`.transfer`): the head's reachable
        v, [−1, 1] by default; e.g. NAO's pitch range in field units, (−0.33, 0.43).
    """

    metadata: ClassVar[dict] = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(
        self,
        n_envs: int = 1,
        reward: str = "face",
        alpha: float | None = None,
        episode_steps: int = 100,
        *,
        people: PeopleConfig | None = None,
        perception: PerceptionConfig | None = None,
        seed: int | None = None,
        reach_v: tuple[float, float] | None = None,
    ) -> None:
        self.num_envs = check_int(n_envs, "n_envs", low=1)
        self._low, self._high = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
        if reach_v is not None:
            lo, hi = (float(v) for v in reach_v)
            if not -1.0 <= lo < hi <= 1.0:
                raise ValueError(
                    f"reach_v must be (low, high) with -1 <= low < high <= 1, got {reach_v}"
                )
            self._low[1], self._high[1] = lo, hi
        self.alpha = speaker_weight(reward, alpha)
        self.reward_kind = reward
        self.episode_steps = check_int(episode_steps, "episode_steps", low=1)
        self.people = _config(people, PeopleConfig, "people")
        self.perception = _config(perception, PerceptionConfig, "perception")
        self.view_half = geo.VIEW_HALF.copy()
        self.step_size = geo.STEP.copy()
        self._deltas = geo.action_deltas(self.step_size)
        self.poses, self._pose_dist = distance_matrix(self.people.n_poses, self.people.pose_seed)
        self._pose_coords = self.poses.coords.astype(np.float64)
        observable = np.ones(geo.J, dtype=bool)
        if self.perception.landmarks == "face":
            observable[list(geo.LIMBS)] = False
        self._observable = observable
        self._face = np.zeros(geo.J, dtype=bool)
        self._face[list(geo.FACE)] = True

        self.single_observation_space, self.single_action_space = gaze_spaces(
            self.perception.grid, self.perception.audio_grid
        )
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._rng = np.random.default_rng(seed)
        self._allocate()
        self._reset_envs(np.ones(self.num_envs, dtype=bool))

    # ----------------------------------------------------------------------------------------
    # state

    def _allocate(self) -> None:
        n, p = self.num_envs, self.people.max_persons
        self.theta = np.zeros((n, 2))
        self.t = np.zeros(n, dtype=np.int64)
        self.active = np.zeros((n, p), dtype=bool)
        self.head = np.zeros((n, p, 2))
        self.velocity = np.zeros((n, p, 2))
        self.size = np.ones((n, p))
        self.pose = np.zeros((n, p), dtype=np.int64)
        self.seen = np.zeros((n, p), dtype=bool)
        self.speaker = np.zeros((n, p), dtype=bool)
        self.speaking = np.zeros((n, p), dtype=bool)
        self.sources = np.full((n, p + 1, 2), np.nan)  # detected sources (people's, then false)
        self.detected = np.zeros((n, p, geo.J), dtype=bool)

    def _reset_envs(self, mask: np.ndarray) -> None:
        """Start new episodes in the environments of ``mask`` (Algorithm 3's initialisation)."""
        idx = np.flatnonzero(mask)
        if len(idx) == 0:
            return
        rng, m, p = self._rng, len(idx), self.people.max_persons
        count = rng.integers(1, p + 1, size=m)
        active = np.arange(p)[None, :] < count[:, None]
        self.active[idx] = active
        self.head[idx] = rng.uniform(-1.0, 1.0, size=(m, p, 2))
        if self.people.head_band is not None:  # domain randomisation (PeopleConfig.head_band)
            lo, hi = self.people.head_band
            self.head[idx, :, 1] = lo + (self.head[idx, :, 1] + 1.0) / 2.0 * (hi - lo)
        self.velocity[idx] = signed_uniform(rng, (m, p, 2))
        self.size[idx] = rng.uniform(*self.people.size_range, size=(m, p))
        self.pose[idx] = rng.integers(0, len(self.poses), size=(m, p))
        self.seen[idx] = False
        # speech: nobody, one or two speakers, drawn among the episode's people (A.1)
        speakers = rng.integers(0, 3, size=m)
        rank = np.argsort(np.where(active, rng.random((m, p)), np.inf), axis=1).argsort(axis=1)
        self.speaker[idx] = active & (rank < speakers[:, None])
        self.speaking[idx] = self.speaker[idx] & (rng.random((m, p)) < 0.5)
        self.t[idx] = 0
        self.theta[idx] = self._faceless_start(idx)

    def _faceless_start(self, idx: np.ndarray, candidates: int = 32) -> np.ndarray:
        """Head orientations with no face in view (§3.6.3).

        The first of ``candidates`` uniform draws that sees no visible face landmark (the one that
        sees fewest if none).
        """
        rng = self._rng
        cand = rng.uniform(-1.0, 1.0, size=(len(idx), candidates, 2))
        cand = np.clip(cand, self._low, self._high)
        points = self._landmark_positions(idx)[:, :, list(geo.FACE)]  # (m, p, 5, 2)
        vis = self.poses.visible[self.pose[idx]][:, :, list(geo.FACE)] & self.active[idx][..., None]
        seen = geo.in_view(points[:, None], cand[:, :, None, None, :], self.view_half)
        faces = (seen & vis[:, None]).any(axis=3).sum(axis=2)  # (m, candidates)
        best = np.where((faces == 0).any(axis=1), np.argmax(faces == 0, axis=1), faces.argmin(1))
        return cand[np.arange(len(idx)), best]

    def _landmark_positions(self, idx=slice(None)) -> np.ndarray:
        """Field positions of every landmark, (n, p, J, 2)."""
        return (
            self.head[idx][:, :, None, :]
            + self.size[idx][:, :, None, None] * self._pose_coords[self.pose[idx]]
        )

    # ----------------------------------------------------------------------------------------
    # dynamics

    def _move_people(self) -> None:
        """Algorithm 3, one step, with A.1's probabilities of moving."""
        rng, n, cfg = self._rng, self.num_envs, self.people
        p = cfg.max_persons
        in_view = geo.in_view(self.head, self.theta[:, None, :], self.view_half) & self.active
        self.seen |= in_view
        prob = move_probabilities(
            self.seen & self.active, in_view, self.head, self.theta[:, None, :], cfg.tau
        )
        move = rng.random((n, p)) < prob
        noise = rng.normal(0.0, cfg.velocity_std, size=(n, p, 2))
        velocity = np.clip(self.velocity + noise, -cfg.max_speed, cfg.max_speed)
        new = self.head + cfg.dt * velocity
        # leaving sideways: wrap around (same velocity) or turn back, equal chance
        out_u = np.abs(new[..., 0]) > cfg.xi
        wrap = out_u & (rng.random((n, p)) < 0.5)
        back = out_u & ~wrap
        new[..., 0] = np.where(wrap, -np.sign(new[..., 0]) * cfg.xi, new[..., 0])
        new[..., 0] = np.where(back, self.head[..., 0], new[..., 0])
        velocity[..., 0] = np.where(back, -velocity[..., 0], velocity[..., 0])
        # leaving vertically: turn back
        if cfg.head_band is None:
            out_v = np.abs(new[..., 1]) > cfg.xi
        else:
            out_v = (new[..., 1] < cfg.head_band[0]) | (new[..., 1] > cfg.head_band[1])
        new[..., 1] = np.where(out_v, self.head[..., 1], new[..., 1])
        velocity[..., 1] = np.where(out_v, -velocity[..., 1], velocity[..., 1])
        stay_velocity = signed_uniform(rng, (n, p, 2))
        self.head = np.where(move[..., None], new, self.head)
        self.velocity = np.where(move[..., None], velocity, stay_velocity)
        # pose continuity: the closest (eq. A.1) of M random poses
        cand = rng.integers(0, len(self.poses), size=(n, p, cfg.pose_candidates))
        d = self._pose_dist[self.pose[..., None], cand]
        self.pose = np.take_along_axis(cand, d.argmin(axis=2)[..., None], axis=2)[..., 0]

    def _update_speech(self) -> None:
        """A.1's Markov chain of each speaker's status."""
        u = self._rng.random(self.speaking.shape)
        self.speaking = self.speaker & np.where(
            self.speaking, u >= self.people.speech_stop, u < self.people.speech_start
        )

    def _observe(self):
        """O_t, F_t, N_t and Σ_t for every environment."""
        rng, n, p = self._rng, self.num_envs, self.people.max_persons
        sense = self.perception
        points = self._landmark_positions()
        visible = self.poses.visible[self.pose] & self.active[..., None] & self._observable
        inside = geo.in_view(points, self.theta[:, None, None, :], self.view_half)
        kept = rng.random((n, p, geo.J)) >= sense.landmark_miss
        face_kept = rng.random((n, p)) >= sense.face_miss
        kept &= ~self._face | face_kept[..., None]
        det = visible & inside & kept
        self.detected = det
        k, l = geo.view_cells(points, self.theta[:, None, None, :], sense.grid, self.view_half)  # noqa: E741
        visual = np.zeros((n, *sense.grid, geo.J), dtype=np.int8)
        e, q, j = np.nonzero(det)
        visual[e, k[e, q, j], l[e, q, j], j] = 1
        faces = (det & self._face).any(axis=2).sum(axis=1)
        persons = det.any(axis=2).sum(axis=1)
        # speech sources: the speaking people heard, then one false source tied to nobody
        heard = self.speaking & (rng.random((n, p)) >= sense.ssl_miss)
        heard &= np.abs(self.head[..., 0]) <= 1.0  # the acoustic field is the reach
        false = rng.random(n) < sense.false_speech
        sources = np.concatenate([self.head, rng.uniform(-1.0, 1.0, size=(n, 1, 2))], axis=1)
        on = np.concatenate([heard, false[:, None]], axis=1)
        self.sources = np.where(on[..., None], sources, np.nan)
        audio = np.zeros((n, *sense.audio_grid), dtype=np.int8)
        col, _ = geo.audio_columns(sources[..., 0], sense.audio_grid[0])
        e, s = np.nonzero(on)
        audio[e, col[e, s], :] = 1
        speaker_in_view = (on & geo.in_view(sources, self.theta[:, None, :], self.view_half)).any(
            axis=1
        )
        obs = {
            "motor": self.theta.astype(np.float32),
            "visual": visual,
            "audio": audio,
        }
        info = {"faces": faces, "persons": persons, "speaker_in_view": speaker_in_view}
        return obs, info

    # ----------------------------------------------------------------------------------------
    # gymnasium API

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start new episodes everywhere; ``seed`` reseeds the simulator's generator."""
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        self._reset_envs(np.ones(self.num_envs, dtype=bool))
        return self._observe()

    def step(self, actions):
        """Move each head by one step of its action, then advance the world.

        See the module docstring.
        """
        a = np.asarray(actions)
        if a.shape != (self.num_envs,):
            raise ValueError(f"actions must have shape ({self.num_envs},), got {a.shape}")
        if not np.issubdtype(a.dtype, np.integer) or a.min() < 0 or a.max() >= len(self._deltas):
            raise ValueError(f"actions must be integers in 0 … {len(self._deltas) - 1}, got {a}")
        return self._advance(self.theta + self._deltas[a])

    def step_to(self, targets):
        """Like :meth:`step`, but each head jumps to its target.

        Targets are clipped to [−1, 1]²: the *infinite speed* of Table 3.5.
        """
        return self._advance(check_targets(targets, self.num_envs))

    def _advance(self, theta):
        self.theta = np.clip(theta, self._low, self._high)
        self._move_people()
        self._update_speech()
        obs, info = self._observe()
        reward = info["faces"] + self.alpha * info["speaker_in_view"]
        self.t += 1
        truncated = self.t >= self.episode_steps
        return end_of_step(self, obs, reward, truncated, info)

    def snapshot(self, i: int = 0) -> dict:
        """The state of environment ``i`` for drawing (Fig. 3.3).

        θ, the view's half-size, the active people's landmarks (p, J, 2) with their visibility and
        detections, heads, who speaks, and the detected speech sources (rows of NaN where none).
        """
        a = self.active[i]
        return {
            "theta": self.theta[i].copy(),
            "view_half": self.view_half.copy(),
            "landmarks": self._landmark_positions()[i][a],
            "visible": self.poses.visible[self.pose[i]][a],
            "detected": self.detected[i][a],
            "heads": self.head[i][a].copy(),
            "speaking": self.speaking[i][a].copy(),
            "sources": self.sources[i][~np.isnan(self.sources[i][:, 0])],
            "xi": self.people.xi,
            "t": int(self.t[i]),
        }


class SingleGazeEnv(gym.Env):
    """One simulated environment as a :class:`gymnasium.Env` (passes ``check_env``).

    Takes :class:`SimulatedGazeEnv`'s arguments but ``n_envs``. The episode truncates after
    ``episode_steps`` steps; call :meth:`reset` then (no autoreset).
    """

    metadata: ClassVar[dict] = {"render_modes": []}

    def __init__(
        self,
        reward: str = "face",
        alpha: float | None = None,
        episode_steps: int = 100,
        *,
        people: PeopleConfig | None = None,
        perception: PerceptionConfig | None = None,
        seed: int | None = None,
    ) -> None:
        self._vec = SimulatedGazeEnv(
            1, reward, alpha, episode_steps, people=people, perception=perception, seed=seed
        )
        self.observation_space = self._vec.single_observation_space
        self.action_space = self._vec.single_action_space

    @property
    def vector(self) -> SimulatedGazeEnv:
        """The underlying one-environment :class:`SimulatedGazeEnv`."""
        return self._vec

    @staticmethod
    def _first(tree: dict) -> dict:
        return {k: v[0] for k, v in tree.items()}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start a new episode; ``seed`` reseeds the environment's generator."""
        super().reset(seed=seed)
        self._vec._rng = self.np_random
        self._vec._reset_envs(np.ones(1, dtype=bool))
        obs, info = self._vec._observe()
        return self._first(obs), self._first(info)

    def step(self, action):
        """Move the head by one step of ``action``, then advance the world."""
        if not self.action_space.contains(action):
            raise ValueError(f"action must be in {self.action_space}, got {action!r}")
        vec = self._vec
        vec.theta = np.clip(vec.theta + vec._deltas[int(action)], vec._low, vec._high)
        return self._finish()

    def step_to(self, target):
        """The head jumps to ``target`` (2,) (infinite speed, Table 3.5)."""
        t = np.asarray(target, dtype=np.float64)
        if t.shape != (2,):
            raise ValueError(f"target must have shape (2,), got {t.shape}")
        if not np.isfinite(t).all():
            raise ValueError("target must be finite")
        self._vec.theta = np.clip(t.reshape(1, 2), self._vec._low, self._vec._high)
        return self._finish()

    def _finish(self):
        vec = self._vec
        vec._move_people()
        vec._update_speech()
        obs, info = vec._observe()
        reward = float(info["faces"][0] + vec.alpha * info["speaker_in_view"][0])
        vec.t += 1
        truncated = bool(vec.t[0] >= vec.episode_steps)
        return self._first(obs), reward, False, truncated, self._first(info)
