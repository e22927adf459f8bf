"""Evaluation metrics of DeepGarment's tables, per sample (average them yourself).

- ``vertex_mse_mm2``: mean over vertices of the squared Euclidean distance, in mm², for
  vertices given in metres (the world unit). Same quantity as Eq. 1, in the tables' unit.
- ``ncs``: normal cosine similarity, the mean over faces of the cosine between predicted and
  ground-truth unit *face* normals; 1 is perfect, a face with a reversed normal counts −1.

Both take ``(B, V, 3)`` and return ``(B,)``; neither detaches, so call under
``torch.no_grad()`` in evaluation.
"""

from __future__ import annotations

import torch

from .geometry.normals import face_normals
from .losses.vertex import check_vertices

__all__ = ["M2_TO_MM2", "ncs", "vertex_mse_mm2"]

M2_TO_MM2 = 1e6  # (1000 mm/m)²


def vertex_mse_mm2(pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Mean squared vertex distance in mm²: ``(B, V, 3)`` metres -> ``(B,)``."""
    check_vertices(pred, target, "vertex_mse_mm2")
    return (pred - target).square().sum(-1).mean(-1) * M2_TO_MM2


def ncs(pred: torch.Tensor, target: torch.Tensor, faces: torch.Tensor) -> torch.Tensor:
    """Mean cosine similarity of face normals: ``(B, V, 3), faces (F, 3) -> (B,)``.

    A degenerate (zero-area) face has a zero normal and contributes a cosine of 0.
    """
    check_vertices(pred, target, "ncs")
    if faces.ndim != 2 or faces.shape[0] == 0:
        raise ValueError(f"ncs: expected non-empty faces of shape (F, 3), got {tuple(faces.shape)}")
    return (face_normals(pred, faces) * face_normals(target, faces)).sum(-1).mean(-1)
