"""Handcrafted gaze policies of Table 3.5 (§3.6.5).

§3.6.5 compares the learned policy (*LFNet*) with two handcrafted strategies of the state of
the art, each reported under two head-speed assumptions:

* **Ban et al. [6]** — *"following a person and orienting the robot head in order to align the
  person's face with the image center"*. [6] does not consider the case where nobody is in the
  field of view, so the thesis completes it with a fallback for when no face is detected:
  *Rand*, *Center*, *Body* or *Audio* (:class:`BanPolicy`).
* **Bennewitz et al. [13]** — *"a heuristic that uses an audio-visual input to detect, track and
  involve multiple persons into interaction"*; on the simulated environment, *"as the speech
  source detector does not provide vertical information [...], in the case where no person has
  been observed so far but a sound is detected, we randomly move along the vertical axis
  corresponding to the horizontal speech source position"* (:class:`BennewitzPolicy`).

Speeds (§3.6.5): *equal* — the policy, like the agent, takes one unit action of
:data:`~.geometry.ACTIONS` a step (:meth:`HandcraftedPolicy.act`, ``env.step``); *infinite* —
*"the unrealistic assumption that the head motion speed is infinite"*: the head jumps to the
orientation the rule wants (:meth:`HandcraftedPolicy.act_target`, ``env.step_to``).

Every policy is written as one rule, :meth:`HandcraftedPolicy.target`: the head orientation
θ* it wants now. The equal-speed action is :func:`~.geometry.action_towards` (θ_t, θ*), the
infinite-speed command is θ* clipped to the reachable field [−1, 1]². Rules that move "one
step" (a random action, *Body*'s ↑) are expressed as a target one displacement away, so that
both speeds follow from the same rule.

Policies act on the **observations only**, as they would on the robot: the motor reading θ_t,
the visual grid V_t (7 × 5 × 18, head-centred; :func:`~.geometry.cell_centres` maps its cells to
field positions) and the audio grid W_t (7 × 5, robot-centred; a speech source lights a whole
column, :func:`~.geometry.audio_column_centres`). ``info`` (the simulator's ground truth) is
accepted for interface compatibility and never read. A face is a detection in a
:data:`~.geometry.FACE` channel, a limb a detection in any other channel (:data:`~.geometry.LIMBS`).

All policies are vectorised over a leading ``n_envs`` axis and keep per-environment memory,
cleared with :meth:`HandcraftedPolicy.reset` (all) or :meth:`HandcraftedPolicy.reset_done`
(the environments whose episode ended). A policy's memory is updated by each call of
``target``/``act``/``act_target``: call exactly one of them per environment step. They follow
the policy protocol of :func:`~.evaluation.evaluate`, which runs them as it runs the agents
(``evaluate_policy`` and ``EvaluationResult``, its former names, are kept here).
"""

from __future__ import annotations

import numpy as np

from .evaluation import Evaluation as EvaluationResult
from .evaluation import evaluate as evaluate_policy
from .geometry import (
    ACTIONS,
    FACE,
    LIMBS,
    STEP,
    VIEW_HALF,
    action_deltas,
    action_towards,
    audio_column_centres,
    audio_columns,
    cell_centres,
)

__all__ = [
    "HANDCRAFTED",
    "BanAudio",
    "BanBody",
    "BanCenter",
    "BanPolicy",
    "BanRand",
    "BennewitzPolicy",
    "EvaluationResult",
    "HandcraftedPolicy",
    "RandomPolicy",
    "evaluate_policy",
    "face_cells",
    "face_target",
    "lit_columns",
]

VIEW_HEIGHT = 2.0 * float(VIEW_HALF[1])  # the height of the view rectangle F_t (A.1)
_STEP = np.asarray(STEP, dtype=np.float64)
_DELTAS = action_deltas()  # (5, 2)


# --------------------------------------------------------------------------------------------
# Reading the observations
# --------------------------------------------------------------------------------------------


def _theta(obs) -> np.ndarray:
    return np.asarray(obs["motor"], dtype=np.float64).reshape(-1, 2)


def face_cells(visual) -> np.ndarray:
    """Cells of the visual grid holding a face landmark: bool array (n, K, L).

    A face landmark is the nose, an eye or an ear (§3.3).
    """
    return np.asarray(visual)[..., list(FACE)].astype(bool).any(axis=-1)


def limb_detected(visual) -> np.ndarray:
    """Whether any non-face landmark (a limb, neck or torso joint) is detected: bool (n,)."""
    return np.asarray(visual)[..., list(LIMBS)].astype(bool).any(axis=(1, 2, 3))


def face_target(visual, theta, view_half=VIEW_HALF) -> tuple[np.ndarray, np.ndarray]:
    """Mean field position of the cells holding a face landmark, and whether there is any.

    The grid carries no identity (V_t gathers the landmarks of all persons, §3.3), so the
    "faces" are averaged cell-wise: each cell holding at least one face landmark counts once.

    Returns
    -------
    position : (n, 2) float
        Mean of the cells' centres (:func:`~.geometry.cell_centres`); θ where no face.
    has_face : (n,) bool
    """
    theta = np.asarray(theta, dtype=np.float64)
    mask = face_cells(visual)  # (n, K, L)
    centres = cell_centres(theta, mask.shape[1:3], view_half)  # (n, K, L, 2)
    count = mask.sum(axis=(1, 2))
    total = (centres * mask[..., None]).sum(axis=(1, 2))
    has = count > 0
    pos = np.where(has[:, None], total / np.maximum(count, 1)[:, None], theta)
    return pos, has


def lit_columns(audio) -> np.ndarray:
    """Columns of the audio grid where speech is detected (any row lit): bool (n, K)."""
    return np.asarray(audio).astype(bool).any(axis=2)


def _nearest_column(allowed, u) -> tuple[np.ndarray, np.ndarray]:
    """Among the ``allowed`` (n, K) audio columns, the one whose centre is nearest to ``u`` (n,).

    And whether there is any.
    """
    centres = audio_column_centres(allowed.shape[1])
    dist = np.where(allowed, np.abs(centres[None, :] - u[:, None]), np.inf)
    return dist.argmin(axis=1), allowed.any(axis=1)


def _reached(theta, target, step=_STEP) -> np.ndarray:
    """Whether ``target`` is within half a step of θ on both axes.

    Where :func:`~.geometry.action_towards` says "stay". Broadcasts; NaN targets are not reached.
    """
    d = np.abs(np.asarray(target) - np.asarray(theta)) / step
    return (d <= 0.5).all(axis=-1)


# --------------------------------------------------------------------------------------------
# Policies
# --------------------------------------------------------------------------------------------


class HandcraftedPolicy:
    """Base class: a rule giving the wanted head orientation θ*, two speeds, per-env memory.

    Parameters
    ----------
    seed : int, optional
        Seed of the policy's own random generator (random actions); the same seed on the same
        observations gives the same decisions.

    Notes
    -----
    Subclasses implement ``_target(obs, theta) -> (n, 2)`` and, if they remember anything,
    ``_init_memory(n)`` and ``_clear_memory(mask)``. The random generator draws the same
    amount at every call whatever the branch taken, so that decisions of one environment do
    not depend on the branches of the others.
    """

    name = "handcrafted"
    #: The view's half-size and the head step in field units: the simulator's (:mod:`.geometry`)
    #: until :meth:`bind` reads an environment's.
    view_half: np.ndarray = np.asarray(VIEW_HALF, dtype=np.float64)
    step: np.ndarray = _STEP

    def __init__(self, seed=None):
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        self.n_envs: int | None = None

    def bind(self, env) -> HandcraftedPolicy:
        """Use ``env``'s view size and head step (``env.view_half``, ``env.step_size``).

        The recorded environment's window and steps differ from the simulator's in field
        units (:mod:`.recorded`); :func:`~.evaluation.evaluate` calls this. Returns ``self``.
        """
        view_half = getattr(env, "view_half", None)
        step = getattr(env, "step_size", None)
        if view_half is not None:
            self.view_half = np.asarray(view_half, dtype=np.float64).reshape(2)
        if step is not None:
            self.step = np.asarray(step, dtype=np.float64).reshape(2)
        return self

    # -- memory ------------------------------------------------------------------------------
    def reset(self, obs, seed=None) -> None:
        """Clear the memory of every environment (call after ``env.reset``).

        ``seed``, if given, reseeds the policy's generator.
        """
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        self.n_envs = _theta(obs).shape[0]
        self._init_memory(self.n_envs)

    def reset_done(self, mask, obs=None) -> None:
        """Clear the memory of the environments whose episode ended (bool ``mask`` (n,)).

        ``obs`` is the new episodes' first observation (unused by the memories here, which start
        empty).
        """
        mask = np.asarray(mask, dtype=bool).reshape(-1)
        if self.n_envs is None or self.n_envs != mask.shape[0]:
            self.n_envs = mask.shape[0]
            self._init_memory(self.n_envs)
            return
        if mask.any():
            self._clear_memory(mask)

    def _init_memory(self, n: int) -> None:
        pass

    def _clear_memory(self, mask: np.ndarray) -> None:
        pass

    def _ensure(self, theta: np.ndarray) -> None:
        if self.n_envs != theta.shape[0]:
            self.n_envs = theta.shape[0]
            self._init_memory(self.n_envs)

    # -- decisions ---------------------------------------------------------------------------
    def target(self, obs, info=None) -> np.ndarray:
        """The head orientation θ* (n, 2) the rule wants now (not clipped to the field).

        ``info`` is ignored: handcrafted policies see only the observations.
        """
        theta = _theta(obs)
        self._ensure(theta)
        return np.asarray(self._target(obs, theta), dtype=np.float64)

    def act(self, obs, info=None) -> np.ndarray:
        """*Equal* speed (§3.6.5): the unit action (n,) towards :meth:`target`.

        One step per time step like the agent (:func:`~.geometry.action_towards`).
        """
        theta = _theta(obs)
        return action_towards(theta, self.target(obs, info), self.step)

    def act_target(self, obs, info=None) -> np.ndarray:
        """*Infinite* speed (§3.6.5): :meth:`target` clipped to the reachable field [−1, 1]².

        The head jumps there with ``env.step_to``.
        """
        return np.clip(self.target(obs, info), -1.0, 1.0)

    def _target(self, obs, theta: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    # -- shared pieces -----------------------------------------------------------------------
    def _random_step(self, theta: np.ndarray) -> np.ndarray:
        """*Rand*: a uniformly random action of 𝒜 (stay included), as a target.

        The target is one displacement away. A random action has no target of its own; at infinite
        speed the head therefore moves by the same single random step.
        """
        a = self.rng.integers(0, len(ACTIONS), size=theta.shape[0])
        return theta + action_deltas(self.step)[a]

    def __repr__(self) -> str:
        return f"{type(self).__name__}(seed={self.seed!r})"


class RandomPolicy(HandcraftedPolicy):
    """Reference policy: a uniformly random action of 𝒜 = {∅, ←, ↑, →, ↓} at every step.

    At infinite speed, the same single random step.
    """

    name = "Random"

    def _target(self, obs, theta):
        return self._random_step(theta)


class BanPolicy(HandcraftedPolicy):
    """Ban et al. [6] (keep the faces centred) with one of the thesis's fallbacks (§3.6.5).

    When faces are visible the target is the mean field position of the cells holding a face
    landmark (:func:`face_target`): [6] *"orient[s] the robot head in order to align the
    person's face with the image center"*. [6] follows one selected person; our grid carries
    no identity, so we align the centroid of the visible faces, which for a single person is
    their face (and keeps a group centred otherwise).

    When no face is visible, the fallback (§3.6.5, *"the following handcrafted policy in the
    case no face is detected in the field of view"*):

    ``"rand"``
        *"A random action is chosen."* Uniform over the 5 actions, stay included. At infinite
        speed a random action has no target, so the head moves by the same single random step.
    ``"center"``
        *"Go towards the center of the acoustic field-of-view"*: the target (0, 0), the centre
        of the audio grid's field [−1, 1]²; at infinite speed the head jumps there.
    ``"body"``
        *"If a limb is detected, the action ↑ is chosen in order to find the corresponding
        head. Otherwise, Rand is followed."* Target θ + (0, h) with h the view height
        2·VIEW_HALF[1]: at equal speed the action ↑; at infinite speed (our reading: the thesis
        gives no jump length) the head jumps up by one view, so that the new view starts where
        the old one ended, above the detected limbs. ``up_jump`` changes that length (e.g.
        ``STEP[1]``: the same single step ↑ at both speeds).
    ``"audio"``
        *"Go towards the position of the last detected speaker."* Horizontal target: the centre
        of the last lit audio column (remembered per environment across steps, updated at
        every step with speech, faces visible or not; with several lit columns, the one
        nearest to the head's u). Vertical: the current v — the speech detector gives no
        elevation (§3.6.3, A.1) — except where the audio map has rows (the recorded
        environment's 2-D map, §3.6.5): there the mean height of the column's lit cells.
        Once there the head stays (the rule gives nothing more).
        Before any speech in the episode: *Rand*.
    """

    FALLBACKS = ("rand", "center", "body", "audio")

    def __init__(self, fallback: str = "rand", seed=None, up_jump: float | None = None):
        fallback = fallback.lower()
        if fallback not in self.FALLBACKS:
            raise ValueError(f"fallback must be one of {self.FALLBACKS}, got {fallback!r}")
        if up_jump is not None and not up_jump > 0:
            raise ValueError(f"up_jump must be positive, got {up_jump}")
        self.fallback = fallback
        self._up_jump = None if up_jump is None else float(up_jump)
        self.name = f"Ban+{fallback.capitalize()}"
        super().__init__(seed=seed)

    @property
    def up_jump(self) -> float:
        """*Body*'s jump at infinite speed: ``up_jump``, or the view's height by default."""
        return self._up_jump if self._up_jump is not None else 2.0 * float(self.view_half[1])

    def _init_memory(self, n):
        self.speaker_u = np.full(n, np.nan)  # "audio": u of the last detected speaker
        self.speaker_v = np.full(n, np.nan)  # and v, where the audio map has rows

    def _clear_memory(self, mask):
        self.speaker_u[mask] = np.nan
        self.speaker_v[mask] = np.nan

    def _target(self, obs, theta):
        face_pos, has_face = face_target(obs["visual"], theta, self.view_half)
        random_step = self._random_step(theta)  # drawn at every call (see the base class)
        if self.fallback == "rand":
            fallback = random_step
        elif self.fallback == "center":
            fallback = np.zeros_like(theta)
        elif self.fallback == "body":
            up = theta + np.array([0.0, self.up_jump])
            fallback = np.where(limb_detected(obs["visual"])[:, None], up, random_step)
        else:  # "audio"
            audio = np.asarray(obs["audio"]).astype(bool)
            col, speech = _nearest_column(lit_columns(audio), theta[:, 0])
            centres = audio_column_centres(audio.shape[1])
            self.speaker_u = np.where(speech, centres[col], self.speaker_u)
            # a 2-D audio map (the recorded environment's) also gives the speaker's height
            column = audio[np.arange(len(col)), col]  # (n, L)
            rows = 1.0 - (np.arange(audio.shape[2]) + 0.5) * 2.0 / audio.shape[2]
            partial = speech & column.any(1) & ~column.all(1)
            height = (column * rows).sum(1) / np.maximum(column.sum(1), 1)
            self.speaker_v = np.where(partial, height, np.where(speech, np.nan, self.speaker_v))
            known = ~np.isnan(self.speaker_u)
            v = np.where(np.isnan(self.speaker_v), theta[:, 1], self.speaker_v)
            towards = np.stack([np.where(known, self.speaker_u, theta[:, 0]), v], -1)
            fallback = np.where(known[:, None], towards, random_step)
        return np.where(has_face[:, None], face_pos, fallback)

    def __repr__(self) -> str:
        return f"BanPolicy(fallback={self.fallback!r}, seed={self.seed!r})"


class BanRand(BanPolicy):
    """Ban et al. [6] + *Rand* (:class:`BanPolicy`)."""

    def __init__(self, seed=None, **kwargs):
        super().__init__("rand", seed=seed, **kwargs)


class BanCenter(BanPolicy):
    """Ban et al. [6] + *Center* (:class:`BanPolicy`)."""

    def __init__(self, seed=None, **kwargs):
        super().__init__("center", seed=seed, **kwargs)


class BanBody(BanPolicy):
    """Ban et al. [6] + *Body* (:class:`BanPolicy`)."""

    def __init__(self, seed=None, **kwargs):
        super().__init__("body", seed=seed, **kwargs)


class BanAudio(BanPolicy):
    """Ban et al. [6] + *Audio* (:class:`BanPolicy`)."""

    def __init__(self, seed=None, **kwargs):
        super().__init__("audio", seed=seed, **kwargs)


class BennewitzPolicy(HandcraftedPolicy):
    """Bennewitz et al. [13]: audio-visual attention over multiple persons, as in Table 3.5.

    [13] *"uses an audio-visual input to detect, track and involve multiple persons into
    interaction"* (§3.2, §3.6.5): it keeps a belief of where the persons are, and *"depending on
    the audio-visual input, [the] robot shifts its attention between different persons"* — a
    person who speaks attracts the gaze. The thesis gives no rule list; ours, per environment,
    the first that applies:

    1. **Speech** — a lit audio column whose centre lies outside the view's horizontal extent
       (|u_c − θ_u| > VIEW_HALF[0]), or any lit column while no face is visible: turn towards
       the source (nearest such column to θ_u). Horizontal target: the column's centre.
       Vertical: the remembered height of a face seen earlier in that column (the "belief" of
       [13]) if any; else, *"in the case where no person has been observed so far but a sound
       is detected, we randomly move along the vertical axis corresponding to the horizontal
       speech source position"* (§3.6.5): the head first goes to the source's u keeping its v,
       then walks randomly along v — at each step up or down with probability ½ (reflected
       when the step would leave [−1, 1]), by one unit action at equal speed and by one view
       height at infinite speed (each jump shows a new band of the column, as for
       :class:`BanPolicy` *Body*; ``walk_jump`` changes that length).
       *Our choice*: the "or while no face is visible" clause, without which the vertical
       search could never start (the source enters the view horizontally before a face does).
    2. **Faces visible** — centre them, like Ban et al. [6] (:func:`face_target`).
    3. **Persons seen earlier** in the episode — go back to the last seen face position (the
       centroid of the faces at the last step with faces). *Our choice*: this memory is
       forgotten once the head is there (within half a step) and still sees no face.
    4. Otherwise a **random** action (uniform over 𝒜).

    Memory of faces per audio column: whenever faces are visible, the mean height v of the face
    cells falling in each column (by their u) is remembered; "near that horizontal position"
    means the same audio column. A remembered height is forgotten when the head reaches it
    (within half a step) and sees no face.
    """

    name = "Bennewitz"

    def __init__(self, seed=None, walk_jump: float | None = None):
        if walk_jump is not None and not walk_jump > 0:
            raise ValueError(f"walk_jump must be positive, got {walk_jump}")
        self._walk_jump = None if walk_jump is None else float(walk_jump)
        super().__init__(seed=seed)

    @property
    def walk_jump(self) -> float:
        """The vertical walk's jump at infinite speed: ``walk_jump``, or the view's height."""
        return self._walk_jump if self._walk_jump is not None else 2.0 * float(self.view_half[1])

    def _init_memory(self, n):
        self.face_pos = np.full((n, 2), np.nan)  # last seen face centroid
        self.col_height: np.ndarray | None = None  # (n, K) remembered face height per column

    def _clear_memory(self, mask):
        self.face_pos[mask] = np.nan
        if self.col_height is not None:
            self.col_height[mask] = np.nan

    def _target(self, obs, theta):
        visual = np.asarray(obs["visual"])
        lit = lit_columns(obs["audio"])  # (n, K)
        n, n_cols = lit.shape
        centres = audio_column_centres(n_cols)
        if self.col_height is None or self.col_height.shape != (n, n_cols):
            self.col_height = np.full((n, n_cols), np.nan)

        # observations of this step
        face_pos, has_face = face_target(visual, theta, self.view_half)
        mask = face_cells(visual)  # (n, K, L)
        cells = cell_centres(theta, mask.shape[1:3], self.view_half)  # (n, K, L, 2)
        col_of_cell = audio_columns(cells[..., 0], n_cols)[0]  # (n, K, L)
        onehot = (col_of_cell[..., None] == np.arange(n_cols)) & mask[..., None]  # (n,K,L,C)
        count = onehot.sum(axis=(1, 2))  # (n, C)
        height = (onehot * cells[..., 1:2]).sum(axis=(1, 2)) / np.maximum(count, 1)
        random_step = self._random_step(theta)
        vdir = np.where(self.rng.random(n) < 0.5, 1.0, -1.0)

        # memory: remember what is seen, forget what was looked for and is not there
        self.face_pos = np.where(has_face[:, None], face_pos, self.face_pos)
        self.col_height = np.where(count > 0, height, self.col_height)
        gone = ~has_face
        self.face_pos[gone & _reached(theta, self.face_pos, self.step)] = np.nan
        remembered = np.stack([np.broadcast_to(centres, (n, n_cols)), self.col_height], -1)
        self.col_height[gone[:, None] & _reached(theta[:, None, :], remembered, self.step)] = np.nan

        # 1. speech
        outside = np.abs(centres[None, :] - theta[:, :1]) > self.view_half[0]
        col, speech = _nearest_column(lit & (outside | gone[:, None]), theta[:, 0])
        src_u = centres[col]
        known_v = self.col_height[np.arange(n), col]
        aligned = np.abs(src_u - theta[:, 0]) <= 0.5 * self.step[0]
        vstep = np.where(aligned, 1.0, 0.0) * self._vertical_step(theta[:, 1], vdir)
        src_v = np.where(np.isnan(known_v), theta[:, 1] + vstep, known_v)
        speech_target = np.stack([src_u, src_v], -1)

        # 3. memory of the last seen face, 4. random
        seen = ~np.isnan(self.face_pos).any(axis=1)
        fallback = np.where(seen[:, None], self.face_pos, random_step)
        # 2. faces
        out = np.where(has_face[:, None], face_pos, fallback)
        return np.where(speech[:, None], speech_target, out)

    def _vertical_step(self, v, vdir):
        """One step of the vertical random walk, reflected at the field's edge.

        ``walk_jump`` long (at equal speed :func:`~.geometry.action_towards` turns it into one ↑ or
        ↓).
        """
        leaves = np.abs(v + vdir * self.step[1]) > 1.0
        return np.where(leaves, -vdir, vdir) * self.walk_jump


HANDCRAFTED = {
    "Ban+Rand": BanRand,
    "Ban+Center": BanCenter,
    "Ban+Body": BanBody,
    "Ban+Audio": BanAudio,
    "Bennewitz": BennewitzPolicy,
}
"""The handcrafted policies of Table 3.5, by row name: ``HANDCRAFTED[name](seed=...)``."""
