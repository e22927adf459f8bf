"""The normal term of DeepGarment's Eq. 3.

    L* = (1/n) Σ_i ‖Y_i^P − Y_i^GT‖²  −  λ · mean_i [k (N_i^P)ᵀ N_i^GT]^e

This module is the subtracted part, ``normal_term = −λ · mean_i (k · cos_i)^e``, with
``cos_i`` the cosine between the area-weighted *vertex* normals of the predicted and the
ground-truth mesh; add :class:`~garmentnet.losses.vertex.VertexMSE` for the full Eq. 3.

- "normalsExp" (the paper's Eq. 3): λ = 1000, k = 3, e = 3. An odd exponent keeps the sign of
  the cosine, so a flipped normal is penalized, and k = 3 stretches the range to [−27, 27] so
  the cube rewards alignment strongly near cos = 1.
- "normals" (linear cosine term): k = 1, e = 1, λ set by the config.

The value is negative and reaches −λ·k^e when every normal matches; only its gradient
matters for training.
"""

from __future__ import annotations

import torch
from torch import nn

from ..geometry.normals import vertex_normals
from .vertex import REDUCTIONS, check_vertices, reduce

__all__ = ["NormalTerm", "normal_cosine", "normal_term"]


def _check_exponent(exponent: float) -> int:
    # A fractional power of a negative cosine is NaN; only integer exponents make sense here.
    if float(exponent) != int(exponent) or int(exponent) < 1:
        raise ValueError(f"normal_term: exponent must be a positive integer, got {exponent}")
    return int(exponent)


def normal_cosine(
    pred_v: torch.Tensor, target_v: torch.Tensor, faces: torch.Tensor
) -> torch.Tensor:
    """Per-vertex cosine between predicted and target vertex normals: ``(B, V, 3) -> (B, V)``.

    A vertex that no face uses has a zero normal and a cosine of 0.
    """
    check_vertices(pred_v, target_v, "normal_term")
    n_pred = vertex_normals(pred_v, faces)
    n_gt = vertex_normals(target_v, faces)
    return (n_pred * n_gt).sum(-1)


def normal_term(
    pred_v: torch.Tensor,
    target_v: torch.Tensor,
    faces: torch.Tensor,
    *,
    lam: float = 1000.0,
    k: float = 3.0,
    exponent: int = 3,
    reduction: str = "mean",
) -> torch.Tensor:
    """``−λ · mean_i (k · (N_i^P)ᵀ N_i^GT)^exponent`` per sample (Eq. 3's subtracted term).

    Args:
        pred_v, target_v: predicted and ground-truth vertices ``(B, V, 3)``.
        faces: ``(F, 3)`` integer triangle indices shared by the batch.
        lam, k, exponent: λ, the stretch k and the (positive integer) power.
        reduction: ``"mean"`` over the batch (scalar), ``"sum"``, or ``"none"`` -> ``(B,)``.
    """
    e = _check_exponent(exponent)
    cos = normal_cosine(pred_v, target_v, faces)
    per_sample = -lam * (k * cos).pow(e).mean(-1)
    return reduce(per_sample, reduction)


class NormalTerm(nn.Module):
    """Module form of :func:`normal_term`; reads ``pred_vertices``, ``target_vertices``,
    ``faces``.

    ``faces`` may be fixed at construction (a non-persistent buffer) or passed to ``forward``.
    """

    inputs = {"pred_v": "pred_vertices", "target_v": "target_vertices", "faces": "faces"}
    optional_inputs: tuple[str, ...] = ("faces",)

    def __init__(
        self,
        faces: torch.Tensor | None = None,
        *,
        lam: float = 1000.0,
        k: float = 3.0,
        exponent: int = 3,
        reduction: str = "mean",
    ) -> None:
        super().__init__()
        if reduction not in REDUCTIONS:
            raise ValueError(f"reduction must be one of {REDUCTIONS}, got {reduction!r}")
        self.lam, self.k, self.exponent = float(lam), float(k), _check_exponent(exponent)
        self.reduction = reduction
        faces = None if faces is None else torch.as_tensor(faces, dtype=torch.long)
        self.register_buffer("faces", faces, persistent=False)

    def forward(
        self, pred_v: torch.Tensor, target_v: torch.Tensor, faces: torch.Tensor | None = None
    ) -> torch.Tensor:
        faces = self.faces if faces is None else faces
        if faces is None:
            raise ValueError("NormalTerm: no faces given, neither at construction nor call")
        return normal_term(
            pred_v, target_v, faces,
            lam=self.lam, k=self.k, exponent=self.exponent, reduction=self.reduction,
        )  # fmt: skip

    def extra_repr(self) -> str:
        return f"lam={self.lam}, k={self.k}, exponent={self.exponent}"
