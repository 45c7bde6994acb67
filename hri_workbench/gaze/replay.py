"""The replay memory of DQN (§3.3, as in ref. [118]): transitions stored compactly.

S_{t+1} is S_t shifted by one observation, the new one appended (:mod:`.windows`), so a
transition (S_t, A_t, R_t, S_{t+1}) is stored as one sequence of W + 1 observations, with the
binary visual and audio grids packed to bits (``np.packbits``): 561 bytes per transition with
the default sizes, 56 MB for 10⁵.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from .contract import OBS_KEYS

__all__ = ["ReplayBuffer"]


class ReplayBuffer:
    """Uniform replay memory of transitions stored as packed observation sequences.

    A transition is the sequence of W + 1 observations (S_t = ``[:-1]``, S_{t+1} = ``[1:]``),
    the action, the reward and the ``terminated`` flag. The binary visual and audio grids are
    packed to bits (one ``np.packbits`` per add, one ``np.unpackbits`` per sample; any non-zero
    value is stored as 1), the motor observations kept as float32. When full, the oldest
    transitions are overwritten.

    Parameters
    ----------
    capacity : int
        Maximum number of transitions.
    window : int
        W; the sequences have W + 1 observations.
    grid : (int, int)
        K × L.
    n_landmarks : int
        J.
    """

    def __init__(
        self, capacity: int, window: int, grid: tuple[int, int] = (7, 5), n_landmarks: int = 18
    ) -> None:
        self.capacity = int(capacity)
        self.seq_len = int(window) + 1
        self.grid = tuple(grid)
        self.n_landmarks = int(n_landmarks)
        k, l = self.grid  # noqa: E741
        self._shapes = {
            "visual": (self.seq_len, k, l, self.n_landmarks),
            "audio": (self.seq_len, k, l),
        }
        self._bits = {key: math.prod(shape) for key, shape in self._shapes.items()}
        self.packed = {
            key: np.zeros((self.capacity, (bits + 7) // 8), dtype=np.uint8)
            for key, bits in self._bits.items()
        }
        self.motor = np.zeros((self.capacity, self.seq_len, 2), dtype=np.float32)
        self.actions = np.zeros(self.capacity, dtype=np.int64)
        self.rewards = np.zeros(self.capacity, dtype=np.float32)
        self.terminated = np.zeros(self.capacity, dtype=bool)
        self.pos = 0
        self.size = 0

    def __len__(self) -> int:
        return self.size

    @property
    def nbytes(self) -> int:
        """Memory held, in bytes."""
        arrays = [*self.packed.values(), self.motor, self.actions, self.rewards, self.terminated]
        return sum(a.nbytes for a in arrays)

    def add(
        self,
        seq: dict[str, np.ndarray],
        actions: np.ndarray,
        rewards: np.ndarray,
        terminated: np.ndarray,
    ) -> None:
        """Store n transitions: ``seq`` as returned by :meth:`ObservationWindows.step`."""
        n = len(actions)
        if n > self.capacity:
            raise ValueError(f"cannot add {n} transitions to a memory of {self.capacity}")
        idx = (self.pos + np.arange(n)) % self.capacity
        for key in self.packed:
            self.packed[key][idx] = np.packbits(np.asarray(seq[key]).reshape(n, -1), axis=1)
        self.motor[idx] = seq["motor"]
        self.actions[idx] = actions
        self.rewards[idx] = rewards
        self.terminated[idx] = terminated
        self.pos = (self.pos + n) % self.capacity
        self.size = min(self.size + n, self.capacity)

    def get(self, idx: np.ndarray) -> dict[str, np.ndarray]:
        """Transitions ``idx``, unpacked.

        A dict with ``motor`` (B, W+1, 2) float32, ``visual`` and ``audio`` (B, W+1, ...) uint8,
        ``actions``, ``rewards``, ``terminated`` (B,).
        """
        idx = np.asarray(idx)
        out = {
            key: np.unpackbits(self.packed[key][idx], axis=1, count=self._bits[key]).reshape(
                len(idx), *self._shapes[key]
            )
            for key in self.packed
        }
        out["motor"] = self.motor[idx]
        out["actions"] = self.actions[idx]
        out["rewards"] = self.rewards[idx]
        out["terminated"] = self.terminated[idx]
        return out

    def sample(self, batch_size: int, rng: np.random.Generator) -> dict[str, torch.Tensor]:
        """A uniform mini-batch (with replacement) as torch tensors: the sequences as float."""
        if self.size == 0:
            raise ValueError("cannot sample from an empty replay memory")
        b = self.get(rng.integers(0, self.size, size=batch_size))
        out = {k: torch.from_numpy(b[k]).float() for k in OBS_KEYS}
        out["actions"] = torch.from_numpy(b["actions"])
        out["rewards"] = torch.from_numpy(b["rewards"])
        out["terminated"] = torch.from_numpy(b["terminated"])
        return out
