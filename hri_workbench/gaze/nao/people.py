"""The people of the NAO gaze scene: articulated humanoids moved by Algorithm 3 on the floor.

Part 1 (:mod:`hri_workbench.gaze.env`) moves abstract heads by Algorithm 3 (thesis Appendix A.1)
in the field [−ξ, ξ]² (1 unit = 90°). Here the same motion is carried over to the floor around
the robot: a person's state is (azimuth a, distance r) — the robot at the origin facing +x, a > 0
to its left (the world frame of the NAO scene) — with a ∈ [−ξ·π/2, ξ·π/2] (ξ = 1.4, so ±126°:
people can stand where the head, reaching ±90°, cannot look) and r ∈ [0.8, 3.5] m. Azimuth plays
the part of the field's horizontal axis and distance that of its vertical one:

* a person moves or stays with A.1's probabilities (:func:`move_probabilities`): never seen:
  still; head in the camera view: 95 %; farther than τ from the head direction: 25 %; near the
  view, or unreachable (beyond the head's ±90°): 85 %. The caller tells :meth:`Crowd.step`
  whose head the camera sees and where the head points, so the crowd needs no camera;
* a move is Algorithm 3's h ← h + δ(ḣ + 𝒩(0, σ²)), ḣ ← (h_new − h)/δ with the velocity ḣ =
  (tangential, radial) in m/s (ȧ = tangential / r); a stay draws a new velocity, each component
  ~ 𝒰([−1, −0.5] ∪ [0.5, 1]) × ``speed``;
* leaving sideways (|a| > ξ·π/2), a person wraps to the other side with the same velocity or
  turns back, with equal chance; leaving in distance they turn back (as part 1 does vertically:
  nobody appears from nowhere in the middle of the room);
* initial positions are Algorithm 3's 𝒰([−1, 1]²): azimuths within the head's reach (±90°) and
  distances in the middle 1/ξ of [0.8, 3.5] m (1.19–3.11 m), at least ``min_separation`` apart.

Speeds: each velocity component is 0.3–0.6 m/s (``speed`` = 0.6), so people walk at 0.42–0.85
m/s, clipped to 0.6 m/s per component (0.85 m/s). That is a slow walk — comfortable free walking
is about 1.3–1.4 m/s (Bohannon, *Age and Ageing* 26, 1997) — as people move about a room near a
robot rather than cross it. It also keeps the people's angular speeds close to part 1's: a
velocity component moves a person 0.09–0.18 m a step, 2.6–5.2° of azimuth at 2 m, where part 1
moves 0.025–0.05 units (2.25–4.5°) a step, below one head step (8.6°), so that the robot can
follow them. σ = 0.12 m/s (part 1's σ = 0.2 relative to its unit speeds, times 0.6). One step is
δ = 0.3 s of scene time, NAO's delay between observations (§3.6.3).

Bodies: each person is a :class:`~hri_workbench.data.humanoid.Humanoid` of a random
:data:`~hri_workbench.data.humanoid.BODY_SHAPES` preset. Walking swings their legs (the gait
phase advances by 2π per gait cycle of ``cycle_length`` × height walked: two steps of 0.3 H,
0.51 m for a 1.7 m adult, a slow walk's steps) and their arms; they turn towards where they walk
at up to ``turn_rate`` rad/s. Standing, they turn towards their *attention*: the robot plus an
offset redrawn on average every ``attention_interval`` seconds — near the robot (𝒩(0, 0.3 rad))
with probability 1 − ``p_turn_away``, anywhere (so that back and side views occur) otherwise;
the head turns to the attention within the neck's range. Gestures: the arms move smoothly (at most
``arm_rate`` rad/s) to a new posture (rest, talking, arms crossed, pointing, waving) drawn on
average every ``gesture_interval`` seconds, twice as often while speaking.

Speech is part 1's: per episode nobody, one or two people speak (equal chance; two needs two
people), each speaker's status following a two-state Markov chain with part 1's probabilities
(:data:`SPEECH_START`, :data:`SPEECH_STOP`), starting speaking with probability 1/2.

People do not avoid each other once moving (Algorithm 3 has no interaction between people).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hri_workbench.data.humanoid import BODY_SHAPES, LANDMARK_LINKS, Humanoid

from ...validation import check_int, check_real
from .. import geometry as geo
from ..config import PeopleConfig
from ..motion import move_probabilities, signed_uniform
from .robot import HEAD_YAW_HEIGHT

__all__ = [
    "DISTANCE_RANGE",
    "GESTURES",
    "NAO_HEAD_HEIGHT",
    "SPEECH_START",
    "SPEECH_STOP",
    "STEP_SECONDS",
    "TAU",
    "Crowd",
    "CrowdConfig",
    "move_probabilities",
]

#: A speaker's silent → speaking and speaking → silent probabilities per step: part 1's
#: (:class:`~hri_workbench.gaze.config.PeopleConfig`'s ``speech_start``, ``speech_stop``).
SPEECH_START = PeopleConfig.speech_start
SPEECH_STOP = PeopleConfig.speech_stop
#: A.1's distance τ (field units) beyond which a person rarely moves: part 1's.
TAU = PeopleConfig.tau
#: One step of the NAO scene: the delay between two observations (thesis §3.6.3).
STEP_SECONDS = 0.3
#: The people's distances from the robot (m).
DISTANCE_RANGE = (0.8, 3.5)
#: Height of NAO's HeadYaw axis above the soles, standing (Aldebaran, NAO documentation: joints):
#: where a person's head elevation is measured from.
NAO_HEAD_HEIGHT = HEAD_YAW_HEIGHT

#: Arm postures (left flexion, right flexion, left elbow, right elbow, left abduction, right
#: abduction; radians, see :meth:`Humanoid.set_pose`) and their probabilities.
GESTURES = {
    "rest": ((0.0, 0.0, 0.1, 0.1, 0.08, 0.08), 0.40),
    "talking": ((0.35, 0.35, 1.3, 1.3, 0.15, 0.15), 0.22),
    "arms_crossed": ((0.5, 0.5, 1.9, 1.9, 0.05, 0.05), 0.14),
    "point_left": ((1.45, 0.0, 0.1, 0.1, 0.15, 0.08), 0.07),
    "point_right": ((0.0, 1.45, 0.1, 0.1, 0.08, 0.15), 0.07),
    "wave_left": ((0.5, 0.0, 1.8, 0.1, 1.2, 0.08), 0.05),
    "wave_right": ((0.0, 0.5, 0.1, 1.8, 0.08, 1.2), 0.05),
}
_GESTURE_ANGLES = np.array([g for g, _ in GESTURES.values()], dtype=np.float64)
_GESTURE_P = np.array([w for _, w in GESTURES.values()], dtype=np.float64)
_GESTURE_P /= _GESTURE_P.sum()
ARM_SWING = 0.25  # shoulder flexion swing while walking, opposite to the legs (radians)


def _pair(value, name: str) -> tuple:
    pair = tuple(value) if isinstance(value, tuple | list | np.ndarray) else ()
    if len(pair) != 2:
        raise ValueError(f"{name} must be a pair (low, high), got {value!r}")
    return pair


def _wrap(angle):
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


@dataclass(frozen=True)
class CrowdConfig:
    """How the people of the NAO scene move, turn, gesture and speak (see the module docstring).

    Attributes
    ----------
    n_persons_range : (int, int)
        The number of people is uniform in this range, both ends included (Algorithm 3: 1–3).
    xi : float
        The people's azimuths lie in [−ξ·π/2, ξ·π/2]: part 1's ξ = 1.4 (§3.6.3).
    distance_range : (float, float)
        *Ours.* The people's distances from the robot, 0.8–3.5 m.
    dt : float
        δ, seconds of scene time per step, 0.3 (NAO's delay between observations, §3.6.3);
        :meth:`Crowd.step` may override it.
    speed, velocity_std : float
        *Ours.* Velocity components are drawn in [0.5, 1] × ``speed`` m/s (0.6); σ of the
        velocity noise, 0.12 m/s (part 1's σ relative to its unit speeds, times 0.6).
    max_speed : float, optional
        *Ours.* Per-component speed limit (m/s); by default ``speed``, as part 1 clips at its
        top speed.
    tau : float
        A.1's τ (field units): part 1's.
    head_height : float
        Height (m) from which people's head elevations are measured: NAO's HeadYaw axis.
    body_shapes : tuple of str
        The :data:`~hri_workbench.data.humanoid.BODY_SHAPES` presets people are drawn from
        (uniformly); all of them by default.
    speech_start, speech_stop : float
        The speakers' Markov chain: part 1's.
    attention_interval, p_turn_away, gesture_interval : float
        *Ours.* Mean seconds between attention changes (6); the chance a new attention turns
        the person away from the robot (0.25); mean seconds between gestures (5).
    turn_rate, arm_rate : float
        *Ours.* Largest turn of the body and of an arm joint, 3 rad/s each.
    cycle_length : float
        *Ours.* A gait cycle (two steps), as a fraction of the person's height, 0.6.
    min_separation : float
        *Ours.* Smallest distance between two people's initial positions, 0.6 m.
    """

    n_persons_range: tuple[int, int] = (1, 3)  # Algorithm 3
    xi: float = geo.XI  # §3.6.3
    distance_range: tuple[float, float] = DISTANCE_RANGE
    dt: float = STEP_SECONDS  # §3.6.3
    speed: float = 0.6
    velocity_std: float = 0.12
    max_speed: float | None = None
    tau: float = TAU
    head_height: float = NAO_HEAD_HEIGHT
    body_shapes: tuple[str, ...] = tuple(BODY_SHAPES)
    speech_start: float = SPEECH_START
    speech_stop: float = SPEECH_STOP
    attention_interval: float = 6.0
    p_turn_away: float = 0.25
    gesture_interval: float = 5.0
    turn_rate: float = 3.0
    arm_rate: float = 3.0
    cycle_length: float = 0.6
    min_separation: float = 0.6

    def __post_init__(self) -> None:
        lo, hi = _pair(self.n_persons_range, "n_persons_range")
        check_int(lo, "n_persons_range[0]", low=1)
        check_int(hi, "n_persons_range[1]", low=lo)
        near, far = _pair(self.distance_range, "distance_range")
        check_real(near, "distance_range[0]", low=0.0, low_open=True)
        check_real(far, "distance_range[1]", low=near, low_open=True)
        object.__setattr__(self, "n_persons_range", (lo, hi))
        object.__setattr__(self, "distance_range", (near, far))
        check_real(self.xi, "xi (the people's field contains the reach)", low=1.0)
        for name in ("speech_start", "speech_stop", "p_turn_away"):
            check_real(getattr(self, name), name, low=0.0, high=1.0)
        for name in ("dt", "speed", "attention_interval", "gesture_interval", "turn_rate",
                     "arm_rate", "cycle_length"):  # fmt: skip
            check_real(getattr(self, name), name, low=0.0, low_open=True)
        if self.max_speed is not None:
            check_real(self.max_speed, "max_speed", low=0.0, low_open=True)
        check_real(self.velocity_std, "velocity_std", low=0.0)
        check_real(self.tau, "tau", low=0.0, low_open=True)
        check_real(self.min_separation, "min_separation", low=0.0)
        shapes = tuple(self.body_shapes)
        if not shapes or any(s not in BODY_SHAPES for s in shapes):
            raise ValueError(
                f"body_shapes must be names among {tuple(BODY_SHAPES)}, got {self.body_shapes}"
            )
        object.__setattr__(self, "body_shapes", shapes)

    @property
    def azimuth_limit(self) -> float:
        """ξ·π/2, the largest azimuth (rad) of a person."""
        return self.xi * np.pi / 2

    @property
    def top_speed(self) -> float:
        """The per-component speed limit: ``max_speed``, or ``speed`` when it is None."""
        return self.speed if self.max_speed is None else float(self.max_speed)


class Crowd:
    """The people of one NAO episode (see the module docstring).

    Parameters
    ----------
    client_id : int
        The pybullet client the humanoids live in.
    config : CrowdConfig, optional
        How the people move, turn, gesture and speak; the defaults by default.
    seed : int, optional
        Seeds the crowd's generator (used until :meth:`reset` is given another).
    """

    def __init__(
        self, client_id: int, config: CrowdConfig | None = None, seed: int | None = None
    ) -> None:
        if config is not None and not isinstance(config, CrowdConfig):
            raise TypeError(f"config must be a CrowdConfig, got {type(config).__name__}")
        self.client_id = int(client_id)
        self.config = CrowdConfig() if config is None else config
        self._rng = np.random.default_rng(seed)
        self.humanoids: list[Humanoid] = []
        self._allocate(0)

    # ----------------------------------------------------------------------------------------
    # state

    def _allocate(self, n: int) -> None:
        self._a = np.zeros(n)
        self._r = np.zeros(n)
        self._v = np.zeros((n, 2))  # (tangential, radial) m/s
        self._seen = np.zeros(n, dtype=bool)
        self._heading = np.zeros(n)
        self._attention = np.zeros(n)  # offset from facing the robot
        self._head_yaw = np.zeros(n)
        self._phase = np.zeros(n)
        self._stride = np.zeros(n)
        self._arms = np.tile(_GESTURE_ANGLES[0], (n, 1))
        self._arm_target = self._arms.copy()
        self._speaker = np.zeros(n, dtype=bool)
        self._speaking = np.zeros(n, dtype=bool)

    def _draw_attention(self, rng, n: int) -> np.ndarray:
        away = rng.random(n) < self.config.p_turn_away
        return np.where(away, rng.uniform(-np.pi, np.pi, n), rng.normal(0.0, 0.3, n))

    def reset(self, rng: np.random.Generator | int | None = None) -> None:
        """New people for a new episode: their number, body shapes, positions, velocities, speakers.

        Removes the previous humanoids. ``rng`` (a generator or a seed) becomes the crowd's
        generator for this episode and its steps; without it the crowd's own goes on.
        """
        c = self.config
        if rng is not None:
            self._rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        rng = self._rng
        for h in self.humanoids:
            h.remove()
        n = int(rng.integers(c.n_persons_range[0], c.n_persons_range[1] + 1))
        self._allocate(n)
        # Algorithm 3's initialisation, 𝒰([−1, 1]²): within the head's reach in azimuth, the
        # middle 1/ξ of the distances
        r0, r1 = c.distance_range
        centre, half = (r0 + r1) / 2, (r1 - r0) / 2 / c.xi
        for _ in range(50):
            a = rng.uniform(-np.pi / 2, np.pi / 2, n)
            r = rng.uniform(centre - half, centre + half, n)
            xy = np.stack([r * np.cos(a), r * np.sin(a)], axis=1)
            gaps = np.linalg.norm(xy[:, None] - xy[None], axis=2) + np.eye(n) * 1e9
            if n < 2 or gaps.min() >= c.min_separation:
                break
        self._a, self._r = a, r
        self._v = signed_uniform(rng, (n, 2)) * c.speed
        self._attention = self._draw_attention(rng, n)
        self._heading = _wrap(np.arctan2(-xy[:, 1], -xy[:, 0]) + self._attention)
        self._phase = rng.uniform(0, 2 * np.pi, n)
        # speech: nobody, one or two speakers among the episode's people (A.1, as part 1)
        speakers = int(rng.integers(0, 3))
        rank = np.argsort(rng.random(n)).argsort()
        self._speaker = rank < speakers
        self._speaking = self._speaker & (rng.random(n) < 0.5)
        shapes = rng.choice(len(c.body_shapes), size=n)
        seeds = rng.integers(0, 2**31, size=n)
        self.humanoids = [
            Humanoid.from_shape(self.client_id, c.body_shapes[s], seed=int(sd))
            for s, sd in zip(shapes, seeds, strict=True)
        ]
        self._apply_poses()

    def place(self, azimuths, distances, velocities=None, seen=None) -> None:
        """Put the current people at given azimuths (rad) and distances (m), for scripted scenes.

        Optionally with velocities (n, 2) (tangential, radial; m/s) and ``seen`` flags.
        """
        c = self.config
        n = self.n
        a = np.asarray(azimuths, dtype=np.float64).reshape(-1)
        r = np.asarray(distances, dtype=np.float64).reshape(-1)
        if a.shape != (n,) or r.shape != (n,):
            raise ValueError(
                f"azimuths and distances must have shape ({n},), got {a.shape} and {r.shape}"
            )
        if (np.abs(a) > c.azimuth_limit).any():
            raise ValueError(f"azimuths must lie in ±{c.azimuth_limit:.4f} rad, got {a}")
        if (r < c.distance_range[0]).any() or (r > c.distance_range[1]).any():
            raise ValueError(f"distances must lie in {c.distance_range} m, got {r}")
        self._a, self._r = a.copy(), r.copy()
        if velocities is not None:
            v = np.asarray(velocities, dtype=np.float64)
            if v.shape != (n, 2):
                raise ValueError(f"velocities must have shape ({n}, 2), got {v.shape}")
            self._v = v.copy()
        if seen is not None:
            self._seen = np.broadcast_to(np.asarray(seen, dtype=bool), (n,)).copy()
        self._apply_poses()

    # ----------------------------------------------------------------------------------------
    # dynamics

    def step(self, dt, seen_in_view, head_direction) -> np.ndarray:
        """Advance the people by one step.

        Parameters
        ----------
        dt : float or None
            Seconds of scene time (δ); None uses the crowd's ``dt`` (0.3 s).
        seen_in_view : (n,) bool
            Whether each person's head is in the camera view now (after the head's move).
        head_direction : (2,)
            The robot's (HeadYaw, HeadPitch), radians, Aldebaran's signs (yaw > 0 to the left,
            pitch > 0 down).

        Returns
        -------
        (n,) bool: who moved (Algorithm 3's *Move*).
        """
        c = self.config
        n, rng = self.n, self._rng
        dt = c.dt if dt is None else float(dt)
        if not dt > 0:
            raise ValueError(f"dt must be positive, got {dt}")
        in_view = np.asarray(seen_in_view)
        if in_view.shape != (n,):
            raise ValueError(f"seen_in_view must have shape ({n},), got {in_view.shape}")
        in_view = in_view.astype(bool)
        hd = np.asarray(head_direction, dtype=np.float64)
        if hd.shape != (2,) or not np.isfinite(hd).all():
            raise ValueError(f"head_direction must be a finite (yaw, pitch) pair, got {hd}")
        self._seen |= in_view
        theta = -hd / (np.pi / 2)
        prob = move_probabilities(self._seen, in_view, self.heads_uv(), theta, c.tau)
        move = rng.random(n) < prob
        noise = rng.normal(0.0, c.velocity_std, size=(n, 2))
        vel = np.clip(self._v + noise, -c.top_speed, c.top_speed)
        a_new = self._a + dt * vel[:, 0] / self._r
        r_new = self._r + dt * vel[:, 1]
        # leaving sideways: wrap around (same velocity) or turn back, with equal chance
        out_a = np.abs(a_new) > c.azimuth_limit
        wrap = out_a & (rng.random(n) < 0.5)
        back = out_a & ~wrap
        a_new = np.where(wrap, -np.sign(a_new) * c.azimuth_limit, a_new)
        a_new = np.where(back, self._a, a_new)
        vel[:, 0] = np.where(back, -vel[:, 0], vel[:, 0])
        # leaving in distance: turn back
        out_r = (r_new < c.distance_range[0]) | (r_new > c.distance_range[1])
        r_new = np.where(out_r, self._r, r_new)
        vel[:, 1] = np.where(out_r, -vel[:, 1], vel[:, 1])
        stay_vel = signed_uniform(rng, (n, 2)) * c.speed
        old_xy = self.positions
        self._a = np.where(move, a_new, self._a)
        self._r = np.where(move, r_new, self._r)
        self._v = np.where(move[:, None], vel, stay_vel)
        self._animate(rng, dt, move, wrap & move, old_xy)
        # speech: part 1's two-state Markov chain per speaker
        u = rng.random(n)
        self._speaking = self._speaker & np.where(
            self._speaking, u >= c.speech_stop, u < c.speech_start
        )
        self._apply_poses()
        return move

    def _animate(self, rng, dt, move, wrapped, old_xy) -> None:
        """Headings, gait, head and arms after a motion step."""
        c = self.config
        n = self.n
        xy = self.positions
        disp = xy - old_xy
        a = self._a
        v_xy = self._v[:, :1] * np.stack([-np.sin(a), np.cos(a)], 1) + self._v[:, 1:] * np.stack(
            [np.cos(a), np.sin(a)], 1
        )
        disp = np.where(wrapped[:, None], dt * v_xy, disp)  # a wrap is a fresh entrance
        walked = np.where(move, np.linalg.norm(disp, axis=1), 0.0)
        walking = walked > 1e-4
        # attention: redrawn now and then (a Poisson process of mean attention_interval)
        change = rng.random(n) < 1.0 - np.exp(-dt / c.attention_interval)
        self._attention = np.where(change, self._draw_attention(rng, n), self._attention)
        gaze = _wrap(np.arctan2(-xy[:, 1], -xy[:, 0]) + self._attention)
        target = np.where(walking, np.arctan2(disp[:, 1], disp[:, 0]), gaze)
        max_turn = c.turn_rate * dt
        turn = np.clip(_wrap(target - self._heading), -max_turn, max_turn)
        self._heading = np.where(wrapped, target, _wrap(self._heading + turn))
        self._head_yaw = np.clip(_wrap(gaze - self._heading), -1.2, 1.2)
        heights = np.array([h.height for h in self.humanoids])
        self._phase = (self._phase + 2 * np.pi * walked / (c.cycle_length * heights)) % (2 * np.pi)
        self._stride = np.where(walking, 0.9, 0.0)
        # gestures: a new posture now and then, twice as often while speaking
        rate = np.where(self._speaking, 2.0, 1.0) / c.gesture_interval
        new = rng.random(n) < 1.0 - np.exp(-dt * rate)
        pick = rng.choice(len(_GESTURE_P), size=n, p=_GESTURE_P)
        jitter = rng.normal(0.0, 0.1, size=(n, 6))
        self._arm_target = np.where(new[:, None], _GESTURE_ANGLES[pick] + jitter, self._arm_target)
        step = c.arm_rate * dt
        self._arms = self._arms + np.clip(self._arm_target - self._arms, -step, step)

    def _apply_poses(self) -> None:
        xy = self.positions
        for i, h in enumerate(self.humanoids):
            arms = self._arms[i].copy()
            swing = ARM_SWING * self._stride[i] * np.sin(self._phase[i])
            arms[0] -= swing  # the left arm swings with the right leg
            arms[1] += swing
            h.set_pose(
                xy[i, 0],
                xy[i, 1],
                self._heading[i],
                walk_phase=self._phase[i],
                arms=arms,
                head_yaw=self._head_yaw[i],
                stride=self._stride[i],
            )

    # ----------------------------------------------------------------------------------------
    # queries

    @property
    def n(self) -> int:
        """The number of people in this episode."""
        return len(self._a)

    @property
    def positions(self) -> np.ndarray:
        """(n, 2) floor positions (x, y), metres."""
        return np.stack([self._r * np.cos(self._a), self._r * np.sin(self._a)], axis=1)

    @property
    def azimuths(self) -> np.ndarray:
        """(n,) azimuths a (rad, > 0 to the robot's left)."""
        return self._a.copy()

    @property
    def distances(self) -> np.ndarray:
        """(n,) distances r from the robot (m)."""
        return self._r.copy()

    @property
    def velocities(self) -> np.ndarray:
        """(n, 2) Algorithm 3's velocities (tangential, radial), m/s."""
        return self._v.copy()

    @property
    def arms(self) -> np.ndarray:
        """(n, 6) the arms' gesture angles (radians), before the walking swing is added.

        Left, right shoulder flexion; left, right elbow; left, right abduction.
        """
        return self._arms.copy()

    @property
    def headings(self) -> np.ndarray:
        """(n,) the bodies' world yaw (rad)."""
        return self._heading.copy()

    @property
    def seen(self) -> np.ndarray:
        """(n,) whether each person's head has been in the camera view this episode."""
        return self._seen.copy()

    @property
    def speakers(self) -> np.ndarray:
        """(n,) who speaks at times this episode."""
        return self._speaker.copy()

    @property
    def speaking(self) -> np.ndarray:
        """(n,) who speaks now."""
        return self._speaking.copy()

    @property
    def body_ids(self) -> np.ndarray:
        """(n,) the humanoids' pybullet body ids."""
        return np.array([h.body_id for h in self.humanoids], dtype=np.int64)

    @property
    def landmark_links(self) -> np.ndarray:
        """(18,) the link each landmark lies on (the same skeleton for everyone)."""
        return LANDMARK_LINKS.copy()

    def landmarks(self) -> np.ndarray:
        """(n, 18, 3) world positions of everyone's landmarks (geometry.LANDMARKS order)."""
        if not self.humanoids:
            return np.zeros((0, geo.J, 3))
        return np.stack([h.landmarks() for h in self.humanoids])

    def landmark_depths(self) -> np.ndarray:
        """(n, 18) how deep each landmark lies inside its link.

        See :meth:`~hri_workbench.data.humanoid.Humanoid.landmark_depths`.
        """
        if not self.humanoids:
            return np.zeros((0, geo.J))
        return np.stack([h.landmark_depths() for h in self.humanoids])

    def heads(self) -> np.ndarray:
        """(n, 3) world positions of the head spheres' centres."""
        if not self.humanoids:
            return np.zeros((0, 3))
        return np.stack([h.head() for h in self.humanoids])

    def heads_uv(self) -> np.ndarray:
        """(n, 2) the heads' directions from the robot's head in part-1 field units.

        u = −a / (π/2) (to the right), v = elevation above ``head_height`` / (π/2).
        """
        if not self.humanoids:
            return np.zeros((0, 2))
        z = self.heads()[:, 2]
        elevation = np.arctan2(z - self.config.head_height, self._r)
        return np.stack([-self._a, elevation], axis=1) / (np.pi / 2)
