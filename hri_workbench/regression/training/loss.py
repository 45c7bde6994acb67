"""The training loss: L2, weighted per sample or per output component (DeepGUM's rₙ, eq. 5.8)."""

from __future__ import annotations

from collections.abc import Callable

import torch
import torch.nn.functional as F

__all__ = ["LossFn", "weighted_l2"]

#: ``loss(pred, target, weights) -> scalar tensor``, what :func:`~.loop.fit` minimises.
LossFn = Callable[[torch.Tensor, torch.Tensor, torch.Tensor | None], torch.Tensor]


def weighted_l2(
    pred: torch.Tensor, target: torch.Tensor, weights: torch.Tensor | None = None
) -> torch.Tensor:
    """Mean over samples and components of ``w · (pred − target)²``.

    With per-sample weights this is DeepGUM's loss (eq. 5.8) divided by N·D — the rₙ multiply each
    sample's learning rate (§5.3.3); per-component weights give the landmark- or component-wise
    rₙ of §5.3.1 (or rₙ·Σ⁻¹, or GLLiM's per-component precisions).

    Parameters
    ----------
    pred, target : torch.Tensor, shape (N, D)
    weights : torch.Tensor, shape (N,) or (N, D), optional
        ``None`` is the plain mean squared error, computed by ``F.mse_loss`` itself; unit weights
        give the same value exactly (same elementwise squares, same reduction). Shape (N,)
        broadcasts over the D components.

    Returns
    -------
    torch.Tensor
        A scalar. The normalisation is N·D whatever the weights, so a zero weight removes a
        sample's influence without rescaling the others.

    Raises
    ------
    ValueError
        When the shapes do not fit, naming them.
    """
    if pred.ndim != 2 or pred.shape != target.shape:
        raise ValueError(
            f"pred and target must have the same shape (N, D); got pred {tuple(pred.shape)} "
            f"and target {tuple(target.shape)}"
        )
    if weights is None:
        return F.mse_loss(pred, target)
    n, d = pred.shape
    if weights.shape == (n,):
        weights = weights.unsqueeze(1)
    elif weights.shape != (n, d):
        raise ValueError(
            f"weights must have shape (N,) = ({n},) or (N, D) = ({n}, {d}); "
            f"got {tuple(weights.shape)}"
        )
    return (weights * (pred - target) ** 2).mean()
