"""The four Q-networks of audio-visual gaze control (thesis §3.4, Fig. 3.2).

Each network maps a window S_t^{Δt} = {O_{t−Δt}, …, O_t} of observations (§3.4; Δ_T = 4, so
T = 5 observations, §3.6.3) to one Q-value per action of 𝒜 = {∅, ←, ↑, →, ↓} (§3.3).
A mini-batch is a dict of float tensors:

* ``"motor"``  (B, T, 2): the head orientation Θ_t;
* ``"visual"`` (B, T, K, L, J) = (B, T, 7, 5, 18): the J binary landmark grids V_t;
* ``"audio"``  (B, T, K, L) = (B, T, 7, 5): the binary speech grid W_t.

What §3.4 states and every network here follows: the J grids of V_t are flattened before the
LSTM; the LSTM has an output size of 30 (§3.6.3); batch normalisation is applied to the output of
the LSTM; the output layer is a fully-connected layer with linear activations and one output per
action (5).

**Our reading of Fig. 3.2.** The figure itself is not in the text we have; its caption says that
dashed lines are "connections only used in the last time step". We read those as the motor
observations Θ_t: they enter at the last time step only, concatenated to the batch-normalised LSTM
output(s) of that step, just before the final linear layer. The audio and visual streams enter the
LSTMs at every time step. Concretely (``BN`` is ``BatchNorm1d`` on the LSTM output at step T,
``⊕`` a concatenation):

* :class:`EFNet` (early fusion, Fig. 3.2a): ``[flat(V_τ) ⊕ flat(W_τ)]_τ → LSTM → BN ⊕ Θ_T → FCL``;
* :class:`LFNet` (late fusion, Fig. 3.2b): ``flat(V_τ) → LSTM_v → BN``,
  ``flat(W_τ) → LSTM_a → BN``, then ``⊕ Θ_T → FCL``;
* :class:`VisNet` (Fig. 3.2c): ``flat(V_τ) → LSTM → BN ⊕ Θ_T → FCL`` (no audio);
* :class:`AudNet` (Fig. 3.2c): ``flat(W_τ) → LSTM → BN ⊕ Θ_T → FCL`` (no vision).

Trainable parameters with the defaults (7 × 5 grids, J = 18, LSTM size 30, 5 actions; torch's
LSTM has two bias vectors where Keras's has one, 120 parameters more per LSTM):

=========  =====================  ==========
network    LSTM input per step    parameters
=========  =====================  ==========
AudNet     35                     8 265
VisNet     630                    79 665
EFNet      665                    83 865
LFNet      630 and 35             87 915
=========  =====================  ==========
"""

from __future__ import annotations

import torch
from torch import nn

__all__ = ["NETWORKS", "AudNet", "EFNet", "GazeQNet", "LFNet", "VisNet", "make_network"]

#: Names accepted by :func:`make_network`, in the order of the thesis's tables.
NETWORKS: tuple[str, ...] = ("AudNet", "VisNet", "EFNet", "LFNet")


class _Stream(nn.Module):
    """An LSTM over a sequence of feature vectors, then batch norm of its last output (§3.4)."""

    def __init__(self, in_features: int, hidden: int) -> None:
        super().__init__()
        self.lstm = nn.LSTM(in_features, hidden, batch_first=True)
        self.bn = nn.BatchNorm1d(hidden)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        _, (h, _) = self.lstm(x)  # h: (1, B, hidden), the output at the last time step
        return self.bn(h[-1])


class GazeQNet(nn.Module):
    """Common part of the four networks: the motor input at the last step and the output layer.

    Subclasses define :meth:`features`, the batch-normalised LSTM output(s) at the last step.

    Parameters
    ----------
    lstm_size : int
        Output size of each LSTM, 30 (§3.6.3).
    grid : (int, int)
        K × L of the visual and audio grids, (7, 5) (§3.6.3).
    n_landmarks : int
        J, the number of visual landmark grids, 18 (§3.3).
    n_actions : int
        Number of actions, 5 (§3.3): the output size.
    """

    name: str = ""
    n_streams: int = 1  # LSTM streams whose outputs reach the output layer

    def __init__(
        self,
        lstm_size: int = 30,
        grid: tuple[int, int] = (7, 5),
        n_landmarks: int = 18,
        n_actions: int = 5,
    ) -> None:
        super().__init__()
        for key, value in (
            ("lstm_size", lstm_size),
            ("n_landmarks", n_landmarks),
            ("n_actions", n_actions),
        ):
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{key} must be a positive integer, got {value!r}")
        grid = tuple(grid)
        if len(grid) != 2 or any(
            isinstance(g, bool) or not isinstance(g, int) or g < 1 for g in grid
        ):
            raise ValueError(f"grid must be two positive integers (K, L), got {grid!r}")
        self.lstm_size = lstm_size
        self.grid = grid
        self.n_landmarks = n_landmarks
        self.n_actions = n_actions
        self.n_visual = grid[0] * grid[1] * n_landmarks  # flattened V_t
        self.n_audio = grid[0] * grid[1]  # flattened W_t
        self.head = nn.Linear(self.n_streams * lstm_size + 2, n_actions)  # FCL, linear

    @property
    def kwargs(self) -> dict:
        """The arguments that rebuild this network with :func:`make_network`."""
        return {
            "lstm_size": self.lstm_size,
            "grid": self.grid,
            "n_landmarks": self.n_landmarks,
            "n_actions": self.n_actions,
        }

    def features(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        """The batch-normalised LSTM output(s) at the last step, (B, n_streams · lstm_size)."""
        raise NotImplementedError

    def forward(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        """Q-values (B, n_actions) of a window batch (see the module docstring)."""
        motor_last = batch["motor"][:, -1].float()  # Θ_T only: the dashed connections
        return self.head(torch.cat([self.features(batch), motor_last], dim=1))

    def _visual(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        return batch["visual"].float().flatten(2)  # (B, T, K·L·J): grids flattened, §3.4

    def _audio(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        return batch["audio"].float().flatten(2)  # (B, T, K·L)


class EFNet(GazeQNet):
    """Early fusion (Fig. 3.2a): visual and audio grids concatenated at every step, one LSTM."""

    name = "EFNet"

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.stream = _Stream(self.n_visual + self.n_audio, self.lstm_size)

    def features(self, batch):
        """The last step's features: visual and audio grids, concatenated, through one LSTM."""
        return self.stream(torch.cat([self._visual(batch), self._audio(batch)], dim=2))


class LFNet(GazeQNet):
    """Late fusion (Fig. 3.2b): one LSTM per modality, fused after batch norm."""

    name = "LFNet"
    n_streams = 2

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.visual_stream = _Stream(self.n_visual, self.lstm_size)
        self.audio_stream = _Stream(self.n_audio, self.lstm_size)

    def features(self, batch):
        """The last step's features: the visual and the audio LSTM's, concatenated."""
        return torch.cat(
            [self.visual_stream(self._visual(batch)), self.audio_stream(self._audio(batch))], dim=1
        )


class VisNet(GazeQNet):
    """Visual only (Fig. 3.2c): the audio grids are not read."""

    name = "VisNet"

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.stream = _Stream(self.n_visual, self.lstm_size)

    def features(self, batch):
        """The last step's features: the visual LSTM's."""
        return self.stream(self._visual(batch))


class AudNet(GazeQNet):
    """Audio only (Fig. 3.2c): the visual grids are not read."""

    name = "AudNet"

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.stream = _Stream(self.n_audio, self.lstm_size)

    def features(self, batch):
        """The last step's features: the audio LSTM's."""
        return self.stream(self._audio(batch))


_CLASSES = {cls.name: cls for cls in (AudNet, VisNet, EFNet, LFNet)}


def make_network(
    name: str,
    lstm_size: int = 30,
    grid: tuple[int, int] = (7, 5),
    n_landmarks: int = 18,
    n_actions: int = 5,
) -> GazeQNet:
    """Build one of the networks of §3.4 by name.

    Parameters
    ----------
    name : {"AudNet", "VisNet", "EFNet", "LFNet"}
    lstm_size, grid, n_landmarks, n_actions
        See :class:`GazeQNet`; the defaults are the thesis's (§3.3, §3.6.3).

    Returns
    -------
    GazeQNet
        A freshly initialised network (torch's default initialisation).
    """
    if name not in _CLASSES:
        raise ValueError(f"network must be one of {', '.join(NETWORKS)}; got {name!r}")
    return _CLASSES[name](
        lstm_size=lstm_size, grid=tuple(grid), n_landmarks=n_landmarks, n_actions=n_actions
    )
