"""``RecordedGazeEnv``: gaze control on recorded multi-party sequences (§3.6.1, §3.6.3).

The thesis's fair comparison: on recorded data every policy sees exactly the same people and
speech, whatever its head does (§3.6.1). The protocol of §3.6.3:

* the robot's camera is a 300 × 200 window inside the 1024 × 640 frames (AVDIAR's videos,
  down-sampled), moved by 36 px per action; one action every 5 frames (0.2 s);
* the motor reading θ maps the window centres' range to [−1, 1]² (θ = 0: the window in the
  middle of the frame; ``v`` upwards), so that the observation and action spaces are exactly
  :class:`~.env.SimulatedGazeEnv`'s (:func:`~.contract.gaze_spaces`, asserted); in these units
  the window's half-size is (150 / 362, 100 / 220) and a step (36 / 362, 36 / 220)
  (:attr:`RecordedGazeEnv.view_half`, :attr:`RecordedGazeEnv.step_size`);
* the visual grid V_t: the detected landmarks (the pose estimator's, precomputed per frame in
  the data, :mod:`hri_workbench.data.avdiar`) inside the window on its K × L cells, as the
  simulator does; the audio grid W_t: the detected speech directions on K × L cells over the
  whole frame — on AVDIAR the localiser gives a 2-D map, not the simulator's azimuth-only
  columns (§3.6.5's remark on *AudNet*);
* the reward (eq. 3.1): the faces detected in the window (a person with one of nose, eyes,
  ears detected in it) plus α when a detected speech direction lies in the window;
* every episode starts with no face in the window (§3.6.3), drawn from a generator seeded by
  the episode, so that every experiment and policy meets the same starts; training episodes
  are ``episode_steps`` long from a random sequence (or its flipped copy, which doubles the
  data, §3.6.3) and a random start frame; the **test** split plays each test sequence and its
  flipped copy from its first frame to its end, ``passes`` times (three, §3.6.3), each pass from
  another faceless start. With ``n_envs`` equal to :attr:`RecordedGazeEnv.n_streams` and
  :meth:`RecordedGazeEnv.test_steps` vector steps, every test episode is played exactly once.

A step gathers the precomputed landmarks of each environment's frame and tests them against
the window: numpy only, all environments at once. The perception's miss rates do not apply
(the data's detections are what they are); its grids and landmark mode do.
"""

from __future__ import annotations

from typing import ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ..data import avdiar
from ..validation import check_choice, check_int
from . import geometry as geo
from .config import PerceptionConfig
from .contract import check_targets, end_of_step, gaze_spaces, speaker_weight

__all__ = [
    "DATASETS",
    "FRAME_STEP",
    "MOVE_PX",
    "WINDOW_PX",
    "RecordedGazeEnv",
    "SingleRecordedGazeEnv",
    "check_dataset",
    "dataset_root",
]

#: The robot's camera window in pixels of the 1024 × 640 frames (§3.6.3).
WINDOW_PX = (300, 200)
#: Pixels per action, both axes (§3.6.3).
MOVE_PX = 36
#: Frames per decision: an action every 5 frames, 0.2 s at 25 fps (§3.6.3).
FRAME_STEP = 5
_FAR = np.float32(1e6)


def default_root(sizes=None):
    """The synthetic AVDIAR analogue of ``sizes`` (default: ``hw.profile().gaze``)."""
    if sizes is None:
        from ..profiles import profile

        sizes = profile().gaze
    return avdiar.make_synthetic(
        n_train=sizes.avdiar_sequences[0],
        n_test=sizes.avdiar_sequences[1],
        seconds=sizes.avdiar_seconds,
    )


#: The real data sets the recorded environment plays (their manifest names, ``data_manifests/``).
DATASETS: tuple[str, ...] = ("avdiar",)


def check_dataset(dataset) -> str | None:
    """``None`` for the synthetic analogue (``None`` or ``"synthetic"``), else the real set's name.

    Raises
    ------
    ValueError
        ``dataset`` is none of ``None``, ``"synthetic"`` and :data:`DATASETS`.
    """
    if dataset is None or dataset == "synthetic":
        return None
    if dataset not in DATASETS:
        raise ValueError(
            f"dataset must be None, 'synthetic' or one of {list(DATASETS)} (a registered real "
            f"set), got {dataset!r}"
        )
    return str(dataset)


def dataset_root(dataset=None, sizes=None, registry_root=None):
    """The AVDIAR root the recorded environment plays: the synthetic analogue or a real set.

    Parameters
    ----------
    dataset : {None, "synthetic", "avdiar"}
        None (or "synthetic"): :func:`default_root` of ``sizes``, the synthetic analogue.
        ``"avdiar"``: the registered real set's files
        (:meth:`hri_workbench.data.registry.Registry.path`), resolved here, in the process that
        plays them (a worker resolves it itself from the name).
    sizes : Chapter3Sizes, optional
        The synthetic analogue's sizes (not used for a real set, whose sequences are all
        played, split by its ``splits.json`` or 16 / rest, :func:`hri_workbench.data.avdiar.
        sequence_names`).
    registry_root : path, optional
        The registry's root (default ``$HRI_DATA``, :func:`hri_workbench.data.registry.
        data_root`).

    Returns
    -------
    Path

    Raises
    ------
    NotRegisteredError
        The real set is not registered (the message says ``hri-workbench data add avdiar``).
    """
    name = check_dataset(dataset)
    if name is None:
        return default_root(sizes)
    from ..data.registry import Registry

    path = Registry(registry_root).path(name)
    # an archive unpacked with its top folder (AVDIAR/Seq01-…): the one folder below that holds
    # the sequences
    if not _has_sequences(path):
        below = [d for d in sorted(path.iterdir()) if d.is_dir() and _has_sequences(d)]
        if len(below) == 1:
            return below[0]
    return path


def _has_sequences(folder) -> bool:
    return any(d.is_dir() and avdiar._SEQ_NAME.match(d.name) for d in folder.iterdir())


class RecordedGazeEnv(VectorEnv):
    """``n_envs`` gaze-control environments on recorded sequences (see the module docstring).

    Parameters
    ----------
    n_envs : int, default 1
    reward : {"face", "speaker"}
    split : {"train", "test"}
    seed : int, optional
        Seed of the first :meth:`reset` without one (training episodes; the test episodes'
        starts are seeded by the episode and ``seed``).
    alpha : float, optional
        α of eq. (3.1).
    episode_steps : int, default 100
        Length of a training episode (test episodes run to the sequence's end).
    root : path, optional
        An AVDIAR root (:func:`hri_workbench.data.avdiar.load`); by default the synthetic
        analogue of the profile's size.
    sequences : list of Sequence, optional
        Sequences to play instead of ``root``'s ``split`` (flipped copies not added).
    perception : PerceptionConfig, optional
        Grids and landmark mode; the miss rates are not used.
    flip : bool, default True
        Add the flipped copy of every sequence (§3.6.3).
    passes : int, default 3
        Passes over the test episodes (§3.6.3).
    evaluation : bool, optional
        Play the split's sequences by the test protocol (each from its first frame, ``passes``
        times, seeded starts); default: for the test split only. ``split="train",
        evaluation=True`` scores a policy on the training sequences (the *Training* columns of
        Tables 3.1–3.4).
    """

    metadata: ClassVar[dict] = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(
        self,
        n_envs: int = 1,
        reward: str = "face",
        split: str = "train",
        seed: int | None = None,
        *,
        alpha: float | None = None,
        episode_steps: int = 100,
        root=None,
        sequences=None,
        perception: PerceptionConfig | None = None,
        flip: bool = True,
        passes: int = 3,
        evaluation: bool | None = None,
    ) -> None:
        self.num_envs = check_int(n_envs, "n_envs", low=1)
        self.reward_kind = reward
        self.alpha = speaker_weight(reward, alpha)
        self.split = check_choice(split, "split", ("train", "test"))
        self.episode_steps = check_int(episode_steps, "episode_steps", low=1)
        self.passes = check_int(passes, "passes", low=1)
        self.evaluation = split == "test" if evaluation is None else bool(evaluation)
        self.perception = perception if perception is not None else PerceptionConfig()
        if not isinstance(self.perception, PerceptionConfig):
            raise TypeError(f"perception must be a PerceptionConfig, got {type(perception)}")
        if sequences is None:
            root = default_root() if root is None else root
            sequences = avdiar.load(root, split, flip=flip)
        if not sequences:
            raise ValueError(f"no sequence to play in split {split!r}")
        self.sequences = list(sequences)
        self._prepare(self.sequences)

        self.single_observation_space, self.single_action_space = gaze_spaces(
            self.perception.grid, self.perception.audio_grid
        )
        sim_obs, sim_act = gaze_spaces()
        if self.perception.grid == geo.GRID and self.perception.audio_grid == geo.GRID:
            assert self.single_observation_space == sim_obs
            assert self.single_action_space == sim_act
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._seed = seed
        self._rng = np.random.default_rng(seed)
        n = self.num_envs
        self.theta = np.zeros((n, 2))
        self.t = np.zeros(n, dtype=np.int64)
        self.frame = np.zeros(n, dtype=np.int64)  # global frame index of the current step
        self.length = np.zeros(n, dtype=np.int64)  # steps of the current episode
        self.stream = np.zeros(n, dtype=np.int64)
        self.episode = np.arange(n, dtype=np.int64) - n  # test: index of the current episode
        self._reset_envs(np.ones(n, dtype=bool))

    # ------------------------------------------------------------------------------------
    # the data, in field units

    def _prepare(self, seqs) -> None:
        w, h = seqs[0].width, seqs[0].height
        if any((s.width, s.height) != (w, h) for s in seqs):
            raise ValueError("all sequences must have the same frame size")
        ww, wh = WINDOW_PX
        if ww >= w or wh >= h:
            raise ValueError(f"the {WINDOW_PX} window must be smaller than the {w} × {h} frame")
        self.frame_size = (w, h)
        self._reach_px = np.array([(w - ww) / 2.0, (h - wh) / 2.0])
        self.view_half = np.array([ww / 2.0, wh / 2.0]) / self._reach_px
        self.step_size = MOVE_PX / self._reach_px
        self._deltas = geo.action_deltas(self.step_size)
        P = max(s.n_persons for s in seqs)
        S = max(s.sources.shape[1] for s in seqs)
        observable = np.ones(geo.J, dtype=bool)
        if self.perception.landmarks == "face":
            observable[list(geo.LIMBS)] = False
        pts, det, src = [], [], []
        offsets, lengths = [], []
        start = 0
        for s in seqs:
            T = s.n_frames
            lm = np.full((T, P, geo.J, 2), _FAR, dtype=np.float32)
            lm[:, : s.n_persons] = np.nan_to_num(self._to_field(s.landmarks), nan=_FAR)
            d = np.zeros((T, P, geo.J), dtype=bool)
            d[:, : s.n_persons] = s.detected & observable
            so = np.full((T, S, 2), np.nan, dtype=np.float32)
            so[:, : s.sources.shape[1]] = self._to_field(s.sources)
            pts.append(lm)
            det.append(d)
            src.append(so)
            offsets.append(start)
            lengths.append(max((T - 1) // FRAME_STEP, 1))
            start += T
        self._pts = np.concatenate(pts)
        self._det = np.concatenate(det)
        src = np.concatenate(src)
        self._src_on = ~np.isnan(src[..., 0])
        self._src = np.nan_to_num(src, nan=_FAR)
        self._offsets = np.array(offsets, dtype=np.int64)
        self._lengths = np.array(lengths, dtype=np.int64)  # decisions per sequence
        self._face = np.zeros(geo.J, dtype=bool)
        self._face[list(geo.FACE)] = True

    def _to_field(self, px: np.ndarray) -> np.ndarray:
        """Pixels (x right, y down) → field units (u right, v up), θ's units."""
        w, h = self.frame_size
        out = np.empty_like(px, dtype=np.float32)
        out[..., 0] = (px[..., 0] - w / 2.0) / self._reach_px[0]
        out[..., 1] = (h / 2.0 - px[..., 1]) / self._reach_px[1]
        return out

    def to_pixels(self, field: np.ndarray) -> np.ndarray:
        """Field units → pixels of the frames."""
        field = np.asarray(field, dtype=np.float64)
        w, h = self.frame_size
        x = w / 2.0 + field[..., 0] * self._reach_px[0]
        return np.stack([x, h / 2.0 - field[..., 1] * self._reach_px[1]], -1)

    @property
    def n_streams(self) -> int:
        """Sequences played (flipped copies included)."""
        return len(self.sequences)

    @property
    def n_test_episodes(self) -> int:
        """Test episodes: every sequence, ``passes`` times."""
        return self.n_streams * self.passes

    @property
    def test_episode_steps(self) -> int:
        """Steps of the longest test episode (every one, where the sequences are equally long)."""
        return int(self._lengths.max())

    def test_steps(self) -> int:
        """Vector steps that play every test episode once when ``n_envs == n_streams``.

        Exact where the sequences are equally long (the synthetic analogue's are); with real
        sequences of different lengths the shorter ones' environments go on to the next
        episodes of the list, which are then played twice (a limitation of this protocol).
        """
        return self.test_episode_steps * self.passes

    # ------------------------------------------------------------------------------------
    # episodes

    def _reset_envs(self, mask: np.ndarray) -> None:
        idx = np.flatnonzero(mask)
        if len(idx) == 0:
            return
        if not self.evaluation:
            stream = self._rng.integers(0, self.n_streams, size=len(idx))
            room = np.maximum(self._lengths[stream] - self.episode_steps, 0)
            first = (self._rng.random(len(idx)) * (room + 1)).astype(np.int64)
            length = np.minimum(self._lengths[stream] - first, self.episode_steps)
            rngs = [self._rng] * len(idx)
        else:
            self.episode[idx] += self.num_envs
            e = self.episode[idx] % self.n_test_episodes
            stream = e % self.n_streams
            first = np.zeros(len(idx), dtype=np.int64)
            length = self._lengths[stream]
            base = 0 if self._seed is None else int(self._seed)
            rngs = [np.random.default_rng([base, int(k)]) for k in e]
        self.stream[idx] = stream
        self.frame[idx] = self._offsets[stream] + first * FRAME_STEP
        self.length[idx] = length
        self.t[idx] = 0
        self.theta[idx] = self._faceless_start(idx, rngs)

    def _faceless_start(self, idx, rngs, candidates: int = 32) -> np.ndarray:
        """Window positions with no face in view at the episode's first frame (§3.6.3)."""
        if all(r is rngs[0] for r in rngs):
            cand = rngs[0].uniform(-1.0, 1.0, size=(len(idx), candidates, 2))
        else:
            cand = np.stack([r.uniform(-1.0, 1.0, size=(candidates, 2)) for r in rngs])
        g = self.frame[idx]
        face = list(geo.FACE)
        pts = self._pts[g][:, :, face]  # (m, P, 5, 2)
        det = self._det[g][:, :, face]
        seen = geo.in_view(pts[:, None], cand[:, :, None, None, :], self.view_half)
        faces = (seen & det[:, None]).any(axis=3).sum(axis=2)  # (m, candidates)
        best = np.where((faces == 0).any(axis=1), np.argmax(faces == 0, axis=1), faces.argmin(1))
        return cand[np.arange(len(idx)), best]

    def _observe(self):
        g = self.frame
        n, sense = self.num_envs, self.perception
        pts = self._pts[g]  # (n, P, J, 2)
        th = self.theta[:, None, None, :]
        det = self._det[g] & geo.in_view(pts, th, self.view_half)
        k, l = geo.view_cells(pts, th, sense.grid, self.view_half)  # noqa: E741
        visual = np.zeros((n, *sense.grid, geo.J), dtype=np.int8)
        e, q, j = np.nonzero(det)
        visual[e, k[e, q, j], l[e, q, j], j] = 1
        faces = (det & self._face).any(axis=2).sum(axis=1)
        persons = det.any(axis=2).sum(axis=1)
        src, on = self._src[g], self._src_on[g]  # (n, S, 2), (n, S)
        K, L = sense.audio_grid
        col = np.clip(np.floor((src[..., 0] + 1.0) / 2.0 * K).astype(np.int64), 0, K - 1)
        row = np.clip(np.floor((1.0 - src[..., 1]) / 2.0 * L).astype(np.int64), 0, L - 1)
        audio = np.zeros((n, K, L), dtype=np.int8)
        e, s = np.nonzero(on)
        audio[e, col[e, s], row[e, s]] = 1
        speaker = (on & geo.in_view(src, self.theta[:, None, :], self.view_half)).any(axis=1)
        obs = {"motor": self.theta.astype(np.float32), "visual": visual, "audio": audio}
        return obs, {"faces": faces, "persons": persons, "speaker_in_view": speaker}

    # ------------------------------------------------------------------------------------
    # gymnasium API

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start new episodes everywhere; ``seed`` reseeds (the test split restarts its list)."""
        if seed is not None:
            self._seed = seed
            self._rng = np.random.default_rng(seed)
        self.episode = np.arange(self.num_envs, dtype=np.int64) - self.num_envs
        self._reset_envs(np.ones(self.num_envs, dtype=bool))
        return self._observe()

    def step(self, actions):
        """Move each window by one action, then advance to the next decision's frame."""
        a = np.asarray(actions)
        if a.shape != (self.num_envs,):
            raise ValueError(f"actions must have shape ({self.num_envs},), got {a.shape}")
        if not np.issubdtype(a.dtype, np.integer) or a.min() < 0 or a.max() >= len(self._deltas):
            raise ValueError(f"actions must be integers in 0 … {len(self._deltas) - 1}, got {a}")
        return self._advance(self.theta + self._deltas[a])

    def step_to(self, targets):
        """Like :meth:`step`, but each window jumps to its target (Table 3.5's infinite speed)."""
        return self._advance(check_targets(targets, self.num_envs))

    def _advance(self, theta):
        self.theta = np.clip(theta, -1.0, 1.0)
        self.frame += FRAME_STEP
        obs, info = self._observe()
        reward = info["faces"] + self.alpha * info["speaker_in_view"]
        self.t += 1
        truncated = self.t >= self.length
        return end_of_step(self, obs, reward, truncated, info)

    def snapshot(self, i: int = 0) -> dict:
        """Environment ``i``'s frame for drawing (Fig. 3.6), in pixels.

        The sequence, the frame number, the window (left, top, width, height), every person's
        landmarks and detections, the speech directions and the audio grid.
        """
        s = int(self.stream[i])
        seq = self.sequences[s]
        f = int(self.frame[i] - self._offsets[s])
        centre = self.to_pixels(self.theta[i])
        obs, _ = self._observe()
        return {
            "sequence": seq.name + (" (flipped)" if seq.flipped else ""),
            "frame": f,
            "size": self.frame_size,
            "window": (centre[0] - WINDOW_PX[0] / 2, centre[1] - WINDOW_PX[1] / 2, *WINDOW_PX),
            "landmarks": seq.landmarks[min(f, seq.n_frames - 1)],
            "detected": seq.detected[min(f, seq.n_frames - 1)],
            "sources": seq.sources[min(f, seq.n_frames - 1)],
            "audio": obs["audio"][i],
            "t": int(self.t[i]),
        }


class SingleRecordedGazeEnv(gym.Env):
    """One recorded environment as a :class:`gymnasium.Env` (passes ``check_env``).

    Takes :class:`RecordedGazeEnv`'s arguments but ``n_envs``; no autoreset (call
    :meth:`reset` after truncation).
    """

    metadata: ClassVar[dict] = {"render_modes": []}

    def __init__(self, reward: str = "face", split: str = "train", seed=None, **kwargs):
        self._vec = RecordedGazeEnv(1, reward, split, seed, **kwargs)
        self.observation_space = self._vec.single_observation_space
        self.action_space = self._vec.single_action_space

    @property
    def vector(self) -> RecordedGazeEnv:
        """The underlying one-environment :class:`RecordedGazeEnv`."""
        return self._vec

    @staticmethod
    def _first(tree: dict) -> dict:
        return {k: v[0] for k, v in tree.items() if not k.startswith("_") and k != "final_info"}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start a new episode; ``seed`` reseeds the environment's generator."""
        super().reset(seed=seed)
        vec = self._vec
        vec._rng = self.np_random
        if seed is not None:
            vec._seed = seed
            vec.episode[:] = -1
        vec._reset_envs(np.ones(1, dtype=bool))
        obs, info = vec._observe()
        return self._first(obs), self._first(info)

    def step(self, action):
        """Move the window by one action."""
        if not self.action_space.contains(action):
            raise ValueError(f"action must be in {self.action_space}, got {action!r}")
        vec = self._vec
        vec.theta = np.clip(vec.theta + vec._deltas[int(action)], -1.0, 1.0)
        vec.frame += FRAME_STEP
        obs, info = vec._observe()
        reward = float(info["faces"][0] + vec.alpha * info["speaker_in_view"][0])
        vec.t += 1
        truncated = bool(vec.t[0] >= vec.length[0])
        return self._first(obs), reward, False, truncated, self._first(info)
