"""Eq. 1 of DeepGarment: mean squared vertex distance in the full vertex space.

    L_full = (1/n) Σ_i ‖Y_i^P − Y_i^GT‖²        (per sample; averaged over the batch)

Note the sum over x, y, z: this is the mean *squared Euclidean distance* per vertex, which is
3× ``torch.nn.functional.mse_loss`` (that one also averages over the coordinates).
"""

from __future__ import annotations

import torch
from torch import nn

__all__ = ["VertexMSE", "check_vertices", "vertex_mse"]

REDUCTIONS = ("mean", "sum", "none")


def check_vertices(pred: torch.Tensor, target: torch.Tensor, name: str) -> None:
    """Raise ValueError unless ``pred`` and ``target`` are matching float ``(B, V, 3)``."""
    for what, t in (("pred", pred), ("target", target)):
        if not isinstance(t, torch.Tensor) or t.ndim != 3 or t.shape[-1] != 3:
            shape = tuple(t.shape) if isinstance(t, torch.Tensor) else type(t).__name__
            raise ValueError(f"{name}: expected {what} vertices of shape (B, V, 3), got {shape}")
        if not t.is_floating_point():
            raise ValueError(f"{name}: expected float {what} vertices, got dtype {t.dtype}")
    if pred.shape != target.shape:
        raise ValueError(
            f"{name}: pred {tuple(pred.shape)} and target {tuple(target.shape)} differ in shape"
        )


def reduce(x: torch.Tensor, reduction: str) -> torch.Tensor:
    """Reduce per-sample values ``(B,)`` by ``"mean"``, ``"sum"`` or ``"none"``."""
    if reduction == "mean":
        return x.mean()
    if reduction == "sum":
        return x.sum()
    if reduction == "none":
        return x
    raise ValueError(f"reduction must be one of {REDUCTIONS}, got {reduction!r}")


def vertex_mse(
    pred: torch.Tensor, target: torch.Tensor, *, reduction: str = "mean"
) -> torch.Tensor:
    """Eq. 1: ``(1/n) Σ_i ‖pred_i − target_i‖²`` per sample.

    Args:
        pred, target: vertices ``(B, V, 3)`` (any unit; the loss is in that unit squared).
        reduction: ``"mean"`` over the batch (scalar), ``"sum"``, or ``"none"`` -> ``(B,)``.
    """
    check_vertices(pred, target, "vertex_mse")
    per_sample = (pred - target).square().sum(-1).mean(-1)
    return reduce(per_sample, reduction)


class VertexMSE(nn.Module):
    """Module form of :func:`vertex_mse`; reads ``pred_vertices``, ``target_vertices``."""

    inputs = {"pred": "pred_vertices", "target": "target_vertices"}
    optional_inputs: tuple[str, ...] = ()

    def __init__(self, *, reduction: str = "mean") -> None:
        super().__init__()
        if reduction not in REDUCTIONS:
            raise ValueError(f"reduction must be one of {REDUCTIONS}, got {reduction!r}")
        self.reduction = reduction

    def forward(self, pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        return vertex_mse(pred, target, reduction=self.reduction)
