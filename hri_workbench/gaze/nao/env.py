"""``NaoGazeEnv``: the gaze-control task on a simulated NAO in a PyBullet scene (§3.6.2).

The thesis runs the network trained in its simulated environment on a real NAO, unchanged
(§3.6.2, §3.6.5, Fig. 3.7). Here the robot is :class:`~.robot.NaoRobot` (a URDF of primitive
shapes with NAO's documented head joints and camera), the people are the articulated humanoids
of :class:`~.people.Crowd` moving by Algorithm 3 on the floor, and perception stands in for the
thesis's pose detector (ref. [18]) and sound-source localisation (ref. [103]):

* **landmarks**: each of a person's 18 landmarks is projected through the head camera
  (pinhole, 640 × 480, :meth:`~.robot.NaoRobot.project`); it is detected when it falls in the
  image, in front of the camera, is not occluded (one ``rayTestBatch`` from the camera, a
  person's own limbs and head hiding their far side), and is not missed at random (a whole face
  with probability ``face_miss``, any landmark with ``landmark_miss``: part 1's
  :class:`~hri_workbench.gaze.config.PerceptionConfig`). The image's K × L = 7 × 5 cells are
  the visual grid;
* **speech**: the azimuth of each speaking person's head relative to the robot's body (fixed
  while the head turns) plus 𝒩(0, 10°) noise, missed with probability ``ssl_miss``, and a false
  source (at a random azimuth in the acoustic field and a random height) with probability
  ``false_speech``; binned into the audio grid's columns (u = −azimuth / 90°);
* **reward** (eq. 3.1): the faces detected plus α when a heard source lies in the camera's
  image (a person's source is their head).

Observation and action spaces are exactly :class:`~hri_workbench.gaze.env.SimulatedGazeEnv`'s
(:func:`~hri_workbench.gaze.contract.gaze_spaces`; θ = (−HeadYaw, −HeadPitch) / 90° in field
units; HeadYaw limited to the 180° motor field of §3.6.3, HeadPitch to NAO's limits), so an
agent trained in part 1 runs unchanged. An action turns HeadYaw by 0.15 rad or HeadPitch by
0.10 rad (§3.6.3); one step is 0.3 s of scene time. :meth:`NaoGazeEnv.as_vector` wraps the
environment in the one-environment vector API that part 1's evaluation loop uses
(:func:`~hri_workbench.gaze.evaluation.evaluate`).
"""

from __future__ import annotations

from typing import ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from hri_workbench.data.humanoid import visible_from

from ..._pybullet import pybullet as p
from ...validation import check_choice, check_int, check_real
from .. import geometry as geo
from ..config import PerceptionConfig
from ..contract import gaze_spaces, speaker_weight
from .people import STEP_SECONDS, Crowd, CrowdConfig
from .robot import HEAD_PITCH_LIMITS, IMAGE_SIZE, NaoRobot
from .scene_frames import shapes_from_pybullet

YAW_LIMIT = np.pi / 2  # the 180° motor field of §3.6.3
AZIMUTH_NOISE = np.radians(10.0)  # the speech localisation's error


class NaoGazeEnv(gym.Env):
    """One NAO among 1–3 people in a PyBullet scene (see the module docstring).

    Parameters
    ----------
    reward : {"face", "speaker"}
    alpha : float, optional
        Default 0 for "face", :data:`~hri_workbench.gaze.contract.SPEAKER_ALPHA` for "speaker".
    episode_steps : int, default 100
    render_mode : {"rgb_array", None}
        ``render()`` returns the head camera's 640 × 480 image with the detected landmarks.
    perception : PerceptionConfig, optional
        The grids, the landmarks observed and perception's miss and false-detection rates:
        part 1's by default.
    azimuth_noise : float
        Standard deviation (rad) of the speech direction, default 10°.
    crowd : CrowdConfig, optional
        How the people move (:class:`~.people.Crowd`).
    """

    metadata: ClassVar[dict] = {"render_modes": ["rgb_array"], "render_fps": 1 / STEP_SECONDS}

    def __init__(
        self,
        reward: str = "face",
        alpha: float | None = None,
        episode_steps: int = 100,
        render_mode: str | None = None,
        *,
        perception: PerceptionConfig | None = None,
        azimuth_noise: float = AZIMUTH_NOISE,
        crowd: CrowdConfig | None = None,
    ) -> None:
        if perception is not None and not isinstance(perception, PerceptionConfig):
            raise TypeError(f"perception must be a PerceptionConfig, got {type(perception)}")
        self.perception = PerceptionConfig() if perception is None else perception
        self.observation_space, self.action_space = gaze_spaces(
            self.perception.grid, self.perception.audio_grid
        )
        self.alpha = speaker_weight(reward, alpha)
        self.reward_kind = reward
        self.episode_steps = check_int(episode_steps, "episode_steps", low=1)
        self.render_mode = check_choice(render_mode, "render_mode", (None, "rgb_array"))
        self.azimuth_noise = check_real(azimuth_noise, "azimuth_noise", low=0.0)
        self._observable = np.ones(geo.J, dtype=bool)
        if self.perception.landmarks == "face":
            self._observable[list(geo.LIMBS)] = False
        self._face = np.zeros(geo.J, dtype=bool)
        self._face[list(geo.FACE)] = True
        self.client = p.connect(p.DIRECT)
        floor = p.createCollisionShape(
            p.GEOM_BOX, halfExtents=[6, 6, 0.01], physicsClientId=self.client
        )
        floor_vis = p.createVisualShape(
            p.GEOM_BOX, halfExtents=[6, 6, 0.01], rgbaColor=[0.75, 0.72, 0.65, 1],
            physicsClientId=self.client,
        )  # fmt: skip
        self.floor_id = p.createMultiBody(
            0, floor, floor_vis, basePosition=[0, 0, -0.01], physicsClientId=self.client
        )
        self.robot = NaoRobot(self.client)
        self.crowd = Crowd(self.client, crowd)
        self.t = 0
        self._detected = np.zeros((0, geo.J), dtype=bool)
        self._pixels = np.zeros((0, geo.J, 2))
        self._closed = False

    # ----------------------------------------------------------------------------------------
    # head

    @property
    def theta(self) -> np.ndarray:
        """θ = (u, v) in part-1 field units."""
        yaw, pitch = self.robot.head_angles()
        return np.array([-yaw, -pitch]) / (np.pi / 2)

    def _set_theta(self, theta) -> None:
        u, v = np.asarray(theta, dtype=np.float64)
        yaw = np.clip(-u * np.pi / 2, -YAW_LIMIT, YAW_LIMIT)
        pitch = np.clip(-v * np.pi / 2, *HEAD_PITCH_LIMITS)
        self.robot.set_head(yaw, pitch)

    # ----------------------------------------------------------------------------------------
    # perception

    def _heads_in_view(self) -> np.ndarray:
        heads = self.crowd.heads()
        if len(heads) == 0:
            return np.zeros(0, dtype=bool)
        px, depth = self.robot.project(heads)
        return self.robot.in_image(px, depth)

    def _landmark_visibility(self):
        """Landmarks in the image and not occluded: (n, J) bool, and their pixels (n, J, 2)."""
        pts = self.crowd.landmarks()
        n = len(pts)
        if n == 0:
            return np.zeros((0, geo.J), dtype=bool), np.zeros((0, geo.J, 2))
        flat = pts.reshape(-1, 3)
        px, depth = self.robot.project(flat)
        inside = self.robot.in_image(px, depth)
        visible = np.zeros(len(flat), dtype=bool)
        if inside.any():
            cam, _ = self.robot.camera_pose()
            tol = self.crowd.landmark_depths().reshape(-1) + 0.02
            owner = np.repeat(self.crowd.body_ids, geo.J)
            idx = np.flatnonzero(inside)
            visible[idx] = visible_from(self.client, cam, flat[idx], tol[idx], owner[idx])
        return visible.reshape(n, geo.J), px.reshape(n, geo.J, 2)

    def _visual(self, seen: np.ndarray, px: np.ndarray):
        """The detections (n, J) after the random misses, and the visual grid V_t."""
        rng, sense = self.np_random, self.perception
        n = len(seen)
        kept = rng.random((n, geo.J)) >= sense.landmark_miss
        face_kept = rng.random(n) >= sense.face_miss
        kept &= ~self._face | face_kept[:, None]
        det = seen & kept & self._observable
        (columns, rows), (w, h) = sense.grid, IMAGE_SIZE
        k = np.clip((px[..., 0] / w * columns).astype(int), 0, columns - 1)
        l = np.clip((px[..., 1] / h * rows).astype(int), 0, rows - 1)  # noqa: E741
        visual = np.zeros((*sense.grid, geo.J), dtype=np.int8)
        q, j = np.nonzero(det)
        visual[k[q, j], l[q, j], j] = 1
        return det, visual

    def _speech(self, n: int):
        """The audio grid W_t, and whether a heard speech source is in the image (Σ, eq. 3.1).

        The speaking people's azimuths relative to the body, with noise and misses, and now and
        then a false source (see the module docstring).
        """
        rng, sense = self.np_random, self.perception
        # the speaking people's azimuths relative to the body, and a false source
        heard = self.crowd.speaking & (rng.random(n) >= sense.ssl_miss)
        az = self.crowd.azimuths + rng.normal(0.0, self.azimuth_noise, n)
        heads_in_view = self._heads_in_view()
        false_on = rng.random() < sense.false_speech
        false_az = rng.uniform(-YAW_LIMIT, YAW_LIMIT)
        false_point = np.array(
            [2.0 * np.cos(false_az), 2.0 * np.sin(false_az), rng.uniform(0.5, 1.8)]
        )
        px_f, depth_f = self.robot.project(false_point[None])
        false_in_view = bool(self.robot.in_image(px_f, depth_f)[0])
        sources = np.asarray(list(az[heard]) + ([false_az] if false_on else []), dtype=np.float64)
        audio = np.zeros(sense.audio_grid, dtype=np.int8)
        col, inside = geo.audio_columns(-sources / (np.pi / 2), sense.audio_grid[0])
        audio[col[inside], :] = 1
        speaker_in_view = bool((heard & heads_in_view).any() or (false_on and false_in_view))
        return audio, speaker_in_view

    def _observe(self):
        seen, px = self._landmark_visibility()
        det, visual = self._visual(seen, px)
        audio, speaker_in_view = self._speech(len(seen))
        faces = int((det & self._face).any(axis=1).sum())
        persons = int(det.any(axis=1).sum())
        self._detected, self._pixels = det, px  # for render()'s marks
        obs = {"motor": self.theta.astype(np.float32), "visual": visual, "audio": audio}
        info = {"faces": faces, "persons": persons, "speaker_in_view": speaker_in_view}
        return obs, info

    # ----------------------------------------------------------------------------------------
    # gymnasium API

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """New people, and the head turned where it sees no face (§3.6.3)."""
        super().reset(seed=seed)
        self.crowd.reset(self.np_random)
        self.t = 0
        # §3.6.3: start where no face is in view (the first of 32 random head poses)
        for _ in range(32):
            self._set_theta([self.np_random.uniform(-1, 1), self.np_random.uniform(-0.328, 0.428)])
            seen, _ = self._landmark_visibility()
            if not seen[:, list(geo.FACE)].any():
                break
        return self._observe()

    def step(self, action):
        """Turn the head by one step of ``action``, then move the people and observe."""
        if not self.action_space.contains(action):
            raise ValueError(f"action must be in {self.action_space}, got {action!r}")
        return self._advance(self.theta + geo.action_deltas()[int(action)])

    def step_to(self, target):
        """The head jumps to ``target`` (2,) (field units; infinite speed, Table 3.5)."""
        t = np.asarray(target, dtype=np.float64)
        if t.shape != (2,):
            raise ValueError(f"target must have shape (2,), got {t.shape}")
        if not np.isfinite(t).all():
            raise ValueError("target must be finite")
        return self._advance(t)

    def _advance(self, theta):
        self._set_theta(np.clip(theta, -1.0, 1.0))
        yaw, pitch = self.robot.head_angles()
        self.crowd.step(STEP_SECONDS, self._heads_in_view(), (yaw, pitch))
        obs, info = self._observe()
        reward = float(info["faces"] + self.alpha * info["speaker_in_view"])
        self.t += 1
        return obs, reward, False, self.t >= self.episode_steps, info

    def render(self):
        """The head camera's RGB image (480, 640, 3) with the detected landmarks marked."""
        img = self.robot.camera_image()
        for q, j in zip(*np.nonzero(self._detected), strict=True):
            x, y = self._pixels[q, j].astype(int)
            colour = (255, 0, 0) if j in geo.FACE else (0, 200, 255)
            img[max(0, y - 3) : y + 4, max(0, x - 3) : x + 4] = colour
        return img

    def frame(self) -> dict:
        """The scene as a :mod:`~.scene_frames` frame for the viewer.

        Every shape, the camera, the gaze ray and the speakers' heads.
        """
        cam, rot = self.robot.camera_pose()
        pose = np.eye(4)
        pose[:3, :3] = rot
        pose[:3, 3] = cam
        heads = self.crowd.heads()
        return {
            "shapes": shapes_from_pybullet(
                self.client, [self.robot.body_id, *[int(b) for b in self.crowd.body_ids]]
            ),
            "camera": {"pose": pose, "fov_deg": tuple(geo.CAMERA_FOV_DEG), "range": 3.5},
            "gaze": (cam.tolist(), (cam + 3.0 * rot[:, 2]).tolist()),
            "speakers": [h.tolist() for h in heads[self.crowd.speaking]],
            "time": self.t * STEP_SECONDS,
        }

    def close(self):
        """Disconnect the scene's pybullet client (safe to call more than once)."""
        if not self._closed and p.isConnected(physicsClientId=self.client):
            p.disconnect(physicsClientId=self.client)
        self._closed = True

    def as_vector(self) -> NaoVectorEnv:
        """The environment behind part 1's one-environment vector API (:class:`NaoVectorEnv`)."""
        return NaoVectorEnv(self)


class NaoVectorEnv(VectorEnv):
    """One :class:`NaoGazeEnv` behind part 1's vector API.

    The API of :class:`~hri_workbench.gaze.env.SimulatedGazeEnv` (leading axis of 1, ``step_to``,
    same-step autoreset with ``final_obs``), so that part 1's agents and evaluation loops run on it
    unchanged.
    """

    metadata: ClassVar[dict] = {"autoreset_mode": AutoresetMode.SAME_STEP}

    def __init__(self, env: NaoGazeEnv) -> None:
        self.env = env
        self.num_envs = 1
        self.single_observation_space = env.observation_space
        self.single_action_space = env.action_space
        self.observation_space = batch_space(env.observation_space, 1)
        self.action_space = batch_space(env.action_space, 1)
        self.alpha = env.alpha

    @staticmethod
    def _batch(obs: dict, info: dict):
        return (
            {k: np.asarray(v)[None] for k, v in obs.items()},
            {k: np.asarray([v]) for k, v in info.items()},
        )

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """The environment's reset, batched."""
        return self._batch(*self.env.reset(seed=seed, options=options))

    def _finish(self, result):
        obs, reward, terminated, truncated, info = result
        obs_b, info_b = self._batch(obs, info)
        if truncated or terminated:
            info_b["final_obs"] = obs_b
            info_b["_final_obs"] = np.array([True])
            obs_b, _ = self._batch(*self.env.reset())
        return (
            obs_b,
            np.array([reward], dtype=np.float64),
            np.array([terminated]),
            np.array([truncated]),
            info_b,
        )

    def step(self, actions):
        """One step of the action (1,); an ended episode resets in the same step."""
        a = np.asarray(actions).reshape(-1)
        if a.shape != (1,):
            raise ValueError(f"actions must have shape (1,), got {np.asarray(actions).shape}")
        return self._finish(self.env.step(int(a[0])))

    def step_to(self, targets):
        """The head jumps to ``targets`` (1, 2) (infinite speed, Table 3.5)."""
        t = np.asarray(targets, dtype=np.float64)
        if t.shape != (1, 2):
            raise ValueError(f"targets must have shape (1, 2), got {t.shape}")
        return self._finish(self.env.step_to(t[0]))

    def close(self, **kwargs):
        """Close the environment."""
        self.env.close()
