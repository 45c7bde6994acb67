"""Stable-Baselines3 can drive every gaze environment: :class:`SB3GazeVecEnv`.

SB3 (``stable_baselines3``) does not take a gymnasium ``VectorEnv`` (it wants its own
:class:`~stable_baselines3.common.vec_env.VecEnv`, and wraps single ``gymnasium.Env`` copies in
a Python loop, ``DummyVecEnv``), and its ``VecFrameStack`` accepts ``Box`` and ``Dict``
observations only, not the contract's multi-dimensional ``MultiBinary`` grids
(:mod:`.contract`). The adapter exposes any gaze vector environment — the simulator
(:class:`~.env.SimulatedGazeEnv`), the recorded sequences (:class:`~.recorded.RecordedGazeEnv`)
or the NAO scene (:meth:`~.nao.env.NaoGazeEnv.as_vector`) — as one SB3 ``VecEnv`` that steps
all its environments in one call of the vector environment (no loop over copies), with one of
two observation forms:

``"flat"`` (default)
    One ``Box(-1, 1, (2 + K_v·L_v·J + K_a·L_a,), float32)``: θ_t, then V_t and W_t flattened
    (C order), as 0.0 / 1.0. SB3's ``MlpPolicy`` and ``VecFrameStack`` (stacking the last W
    observations along this axis: the window S_t of §3.4 for a feed-forward Q-network) take it.
``"dict"``
    ``Dict`` of ``Box`` with the contract's keys and shapes (float32): for
    ``MultiInputPolicy`` and a ``VecFrameStack`` per key.

Episode ends follow SB3's convention: ``dones[i]`` with ``infos[i]["terminal_observation"]``
(the last observation, from the contract's ``info["final_obs"]``) and
``infos[i]["TimeLimit.truncated"]`` (gaze episodes end by truncation); ``infos[i]`` also holds
the step's ``faces``, ``persons`` and ``speaker_in_view``. Example::

    from stable_baselines3 import DQN
    from stable_baselines3.common.vec_env import VecFrameStack
    venv = VecFrameStack(SB3GazeVecEnv(SimulatedGazeEnv(1, seed=0)), n_stack=5)
    DQN("MlpPolicy", venv, seed=0).learn(50_000)

:func:`train_dqn_sb3` does this and returns an :class:`SB3GreedyPolicy`, which
:func:`~.evaluation.evaluate` runs on the same seeded episodes as our agents.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv

from ..validation import check_choice
from .contract import OBS_KEYS

__all__ = [
    "OBS_FORMS",
    "SB3GazeVecEnv",
    "SB3GreedyPolicy",
    "flatten_observation",
    "train_dqn_sb3",
]

#: Observation forms of :class:`SB3GazeVecEnv`.
OBS_FORMS: tuple[str, ...] = ("flat", "dict")
_INFO_KEYS = ("faces", "persons", "speaker_in_view")


def flatten_observation(obs: dict) -> np.ndarray:
    """The contract's batched observation dict → (n, 2 + K·L·J + K·L) float32 (``"flat"``)."""
    n = len(obs["motor"])
    return np.concatenate(
        [np.asarray(obs[k], dtype=np.float32).reshape(n, -1) for k in OBS_KEYS], axis=1
    )


class SB3GazeVecEnv(VecEnv):
    """A gaze vector environment as a Stable-Baselines3 ``VecEnv`` (see the module docstring).

    Parameters
    ----------
    env : gymnasium.vector.VectorEnv
        A gaze environment of the contract (:mod:`.contract`): same-step autoreset,
        ``info["final_obs"]`` / ``info["_final_obs"]``.
    obs : {"flat", "dict"}
        The observation form.
    """

    def __init__(self, env, obs: str = "flat") -> None:
        self.env = env
        self.obs_form = check_choice(obs, "obs", OBS_FORMS)
        single = env.single_observation_space
        if not isinstance(single, spaces.Dict) or set(single.spaces) != set(OBS_KEYS):
            raise TypeError(f"env must have the gaze contract's Dict observations, got {single}")
        shapes = {k: tuple(single[k].shape) for k in OBS_KEYS}
        if obs == "flat":
            size = sum(int(np.prod(s)) for s in shapes.values())
            observation_space = spaces.Box(-1.0, 1.0, shape=(size,), dtype=np.float32)
        else:
            observation_space = spaces.Dict(
                {
                    "motor": spaces.Box(-1.0, 1.0, shapes["motor"], np.float32),
                    "visual": spaces.Box(0.0, 1.0, shapes["visual"], np.float32),
                    "audio": spaces.Box(0.0, 1.0, shapes["audio"], np.float32),
                }
            )
        self._actions = np.zeros(env.num_envs, dtype=np.int64)
        self.render_mode = None
        super().__init__(env.num_envs, observation_space, env.single_action_space)

    # -- observations ----------------------------------------------------------------------
    def _convert(self, obs: dict):
        if self.obs_form == "flat":
            return flatten_observation(obs)
        return {k: np.asarray(obs[k], dtype=np.float32) for k in OBS_KEYS}

    def _one(self, converted, i: int):
        if self.obs_form == "flat":
            return converted[i]
        return {k: v[i] for k, v in converted.items()}

    # -- VecEnv API --------------------------------------------------------------------------
    def reset(self):
        """Reset every environment (with the seed given to :meth:`seed`, if any)."""
        seed = self._seeds[0]
        obs, _ = self.env.reset(seed=seed)
        self._reset_seeds()
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return self._convert(obs)

    def step_async(self, actions) -> None:
        """Store the actions of the next :meth:`step_wait`."""
        self._actions = np.asarray(actions, dtype=np.int64).reshape(self.num_envs)

    def step_wait(self):
        """One step of every environment: obs, rewards, dones, infos (SB3's conventions)."""
        obs, reward, terminated, truncated, info = self.env.step(self._actions)
        done = np.logical_or(terminated, truncated)
        converted = self._convert(obs)
        infos = [{k: info[k][i] for k in _INFO_KEYS if k in info} for i in range(self.num_envs)]
        if done.any():
            final = info.get("final_obs")
            last = self._convert(final) if isinstance(final, dict) else None
            for i in np.flatnonzero(done):
                infos[i]["terminal_observation"] = (
                    self._one(last, i) if last is not None else self._one(converted, i)
                )
                infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        return converted, np.asarray(reward, dtype=np.float32), done, infos

    def seed(self, seed: int | None = None):
        """Seed of the next reset (the vector environment has one generator)."""
        self._seeds = [seed] * self.num_envs
        return [seed] * self.num_envs

    def close(self) -> None:
        """Close the vector environment."""
        close = getattr(self.env, "close", None)
        if callable(close):
            close()

    def _indices(self, indices):
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return indices

    def get_attr(self, attr_name: str, indices=None) -> list:
        """The vector environment's attribute, once per index (its environments share it)."""
        value = getattr(self.env, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value, indices=None) -> None:
        """Set an attribute of the vector environment."""
        setattr(self.env, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list:
        """Call a method of the vector environment once; its result for every index."""
        result = getattr(self.env, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        """Gaze vector environments are not gymnasium-wrapped."""
        return [False for _ in self._indices(indices)]


class SB3GreedyPolicy:
    """A trained SB3 model as a gaze policy of :func:`~.evaluation.evaluate`'s protocol.

    It keeps the same frame stack as SB3's ``VecFrameStack`` (zeros, then the newest flat
    observation last; zeroed when an episode ends) and acts greedily
    (``model.predict(..., deterministic=True)``), so that an SB3 agent meets exactly the
    evaluation episodes of ours and of the handcrafted policies.

    Parameters
    ----------
    model : stable_baselines3 algorithm
        Trained on :class:`SB3GazeVecEnv` (``"flat"``) wrapped in ``VecFrameStack(n_stack)``.
    n_stack : int
    name : str
    """

    def __init__(self, model, n_stack: int = 5, name: str = "SB3 DQN") -> None:
        self.model, self.n_stack, self.name = model, int(n_stack), name
        self.stack: np.ndarray | None = None

    def reset(self, obs) -> None:
        """Start every environment's stack afresh."""
        flat = flatten_observation(obs)
        self.stack = np.zeros((len(flat), self.n_stack * flat.shape[1]), dtype=np.float32)

    def reset_done(self, mask) -> None:
        """Zero the stacks of the environments whose episode ended."""
        if self.stack is not None:
            self.stack[np.asarray(mask, dtype=bool)] = 0.0

    def act(self, obs, info=None) -> np.ndarray:
        """The greedy action of every environment (n,)."""
        flat = flatten_observation(obs)
        if self.stack is None or len(self.stack) != len(flat):
            self.reset(obs)
        d = flat.shape[1]
        self.stack = np.concatenate([self.stack[:, d:], flat], axis=1)
        actions, _ = self.model.predict(self.stack, deterministic=True)
        return np.asarray(actions, dtype=np.int64).reshape(len(flat))


def train_dqn_sb3(env, steps: int, seed: int = 0, n_stack: int = 5, **kwargs):
    """Train SB3's DQN on a gaze vector env (flat observations, a frame stack of ``n_stack``).

    ``kwargs`` go to ``stable_baselines3.DQN`` (its defaults otherwise, on the CPU); returns
    the :class:`SB3GreedyPolicy` of the trained model.
    """
    from stable_baselines3 import DQN
    from stable_baselines3.common.vec_env import VecFrameStack

    venv = VecFrameStack(SB3GazeVecEnv(env), n_stack=n_stack)
    venv.seed(seed)
    model = DQN("MlpPolicy", venv, seed=seed, device="cpu", **kwargs)
    model.learn(total_timesteps=int(steps))
    return SB3GreedyPolicy(model, n_stack)
