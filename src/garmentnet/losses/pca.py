"""Eq. 2 of DeepGarment: variance-weighted L1 on PCA coefficients.

    L_PCA = (1/l) Σ_i w_i |Y_i^P − Y_i^GT|,     w_i = explained-variance ratio of component i

so errors in the components that explain most of the garment's shape weigh most. Per sample,
averaged over the batch.
"""

from __future__ import annotations

import torch
from torch import nn

from .vertex import REDUCTIONS, reduce

__all__ = ["WeightedPCAL1", "weighted_pca_l1"]


def _check(pred: torch.Tensor, target: torch.Tensor, weights: torch.Tensor) -> None:
    for what, t in (("pred", pred), ("target", target)):
        if not isinstance(t, torch.Tensor) or t.ndim != 2 or not t.is_floating_point():
            desc = f"{tuple(t.shape)} {t.dtype}" if isinstance(t, torch.Tensor) else type(t)
            raise ValueError(f"weighted_pca_l1: expected float {what} of shape (B, l), got {desc}")
    if pred.shape != target.shape:
        raise ValueError(
            f"weighted_pca_l1: pred {tuple(pred.shape)} and target {tuple(target.shape)} differ"
        )
    if not isinstance(weights, torch.Tensor) or weights.shape != pred.shape[1:]:
        shape = tuple(weights.shape) if isinstance(weights, torch.Tensor) else type(weights)
        raise ValueError(
            f"weighted_pca_l1: expected weights of shape ({pred.shape[1]},), got {shape}"
        )


def weighted_pca_l1(
    pred: torch.Tensor, target: torch.Tensor, weights: torch.Tensor, *, reduction: str = "mean"
) -> torch.Tensor:
    """Eq. 2: ``(1/l) Σ_i w_i |pred_i − target_i|`` per sample.

    Args:
        pred, target: PCA coefficients ``(B, l)``.
        weights: ``(l,)`` per-component weights, the PCA explained-variance ratios.
        reduction: ``"mean"`` over the batch (scalar), ``"sum"``, or ``"none"`` -> ``(B,)``.
    """
    _check(pred, target, weights)
    per_sample = ((pred - target).abs() * weights.to(pred.dtype)).mean(-1)
    return reduce(per_sample, reduction)


class WeightedPCAL1(nn.Module):
    """Module form of :func:`weighted_pca_l1`.

    The weights may be fixed at construction (kept as a non-persistent buffer, so it moves with
    ``.to(device)`` but does not enter checkpoints: the PCA basis owns them) or passed to
    ``forward``. Reads ``pred_coeffs``, ``target_coeffs`` and, if present, ``pca_weights``.
    """

    inputs = {"pred": "pred_coeffs", "target": "target_coeffs", "weights": "pca_weights"}
    optional_inputs: tuple[str, ...] = ("weights",)

    def __init__(self, weights: torch.Tensor | None = None, *, reduction: str = "mean") -> None:
        super().__init__()
        if reduction not in REDUCTIONS:
            raise ValueError(f"reduction must be one of {REDUCTIONS}, got {reduction!r}")
        self.reduction = reduction
        if weights is not None:
            weights = torch.as_tensor(weights, dtype=torch.float32)
            if weights.ndim != 1:
                raise ValueError(f"WeightedPCAL1: weights must be (l,), got {tuple(weights.shape)}")
        self.register_buffer("weights", weights, persistent=False)

    def forward(
        self, pred: torch.Tensor, target: torch.Tensor, weights: torch.Tensor | None = None
    ) -> torch.Tensor:
        weights = self.weights if weights is None else weights
        if weights is None:
            raise ValueError("WeightedPCAL1: no weights given, neither at construction nor call")
        return weighted_pca_l1(pred, target, weights, reduction=self.reduction)
