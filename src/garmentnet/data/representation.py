"""Garment representations (what a network regresses) and the target normalization.

DeepGarment regresses vertex *offsets* rather than absolute positions:

- ``gfg`` (garment from garment): ``offset = garment − template_vertices`` — offsets from the
  reference garment dressed on the reference body in its rest pose;
- ``gfb`` (garment from body, the paper's definition): ``offset = garment −
  body_vertices[body_closest]`` — offsets from each garment vertex's closest body vertex *of the
  same frame* (``body_closest`` is stored per sample by the generator). The closest vertex
  changes from frame to frame, so neighbouring garment vertices jump between anchors and any
  prediction error opens a seam along those switches;
- ``gfb_fixed`` (garment from body, crack-free): ``offset = garment − body_vertices[closest₀]``
  with ``closest₀`` chosen once, the reference body's vertex closest to each template vertex
  (:func:`fixed_closest`, what inference starts from too): neighbouring garment vertices keep
  neighbouring anchors in every frame, so the offsets are as smooth as the garment.

Both are ``offset = garment − anchor`` with a per-sample ``anchor (n, 3)``, so the inverse is
``garment = offset + anchor``; :func:`anchors` computes the anchor for a batch and works on
numpy arrays and torch tensors alike.

:class:`Normalizer` standardizes the flattened offsets ``(B, 3n)`` with statistics of the
training split: a mean per coordinate (3n values) and a standard deviation either per axis
(``std_mode="axis"``, 3 values pooled over vertices and samples — the default: the normalized
MSE stays proportional to the metric vertex MSE, Eq. 1) or per coordinate (``"coordinate"``,
3n values; weighs rarely-moving vertices up) or none (``"none"``). Its buffers travel in the
checkpoint.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import torch
from torch import nn

__all__ = [
    "REPRESENTATIONS",
    "STD_MODES",
    "Normalizer",
    "anchors",
    "fixed_closest",
    "from_offsets",
    "to_offsets",
]

REPRESENTATIONS = ("gfg", "gfb", "gfb_fixed")
BODY_REPRESENTATIONS = ("gfb", "gfb_fixed")  # anchored on the body: need body vertices
STD_MODES = ("axis", "coordinate", "none")


def _check_kind(kind: str) -> None:
    if kind not in REPRESENTATIONS:
        raise ValueError(f"representation must be one of {REPRESENTATIONS}, got {kind!r}")


def anchors(kind: str, *, template_vertices=None, body_vertices=None, body_closest=None):
    """The points offsets are measured from.

    ``gfg``: ``template_vertices (n, 3)`` (returned as is, broadcasts over a batch);
    ``gfb``: ``body_vertices (B, nb, 3)`` gathered at ``body_closest (B, n)`` -> ``(B, n, 3)``
    (unbatched ``(nb, 3)`` / ``(n,)`` give ``(n, 3)``); ``gfb_fixed``: the same at one
    ``body_closest (n,)`` for every sample (:func:`fixed_closest`). numpy in, numpy out; torch in,
    torch out.
    """
    _check_kind(kind)
    if kind == "gfg":
        if template_vertices is None:
            raise ValueError("gfg needs template_vertices")
        return template_vertices
    if body_vertices is None or body_closest is None:
        raise ValueError(f"{kind} needs body_vertices and body_closest")
    if kind == "gfb_fixed":
        if isinstance(body_vertices, torch.Tensor):
            body_closest = torch.as_tensor(body_closest, device=body_vertices.device).long()
        return body_vertices[..., body_closest, :]
    if isinstance(body_vertices, torch.Tensor):
        idx = torch.as_tensor(body_closest, device=body_vertices.device).long()
        if body_vertices.ndim == 2:
            return body_vertices[idx]
        return torch.gather(body_vertices, 1, idx[..., None].expand(*idx.shape, 3))
    body_vertices = np.asarray(body_vertices)
    idx = np.asarray(body_closest).astype(np.int64)
    if body_vertices.ndim == 2:
        return body_vertices[idx]
    return np.take_along_axis(body_vertices, idx[..., None], axis=1)


def fixed_closest(template) -> np.ndarray:
    """``(n,)`` the reference body's vertex closest to each template vertex (``gfb_fixed``'s
    anchors), from a dataset template (``vertices``, ``body_vertices``: the reference garment on
    the reference body at rest, both in its root frame)."""
    from garmentnet.geometry.proximity import closest_vertices

    return closest_vertices(template["vertices"], template["body_vertices"])[0]


def to_offsets(garment, anchor):
    """``garment (…, n, 3) − anchor`` (the forward representation)."""
    return garment - anchor


def from_offsets(offsets, anchor):
    """``offsets (…, n, 3) + anchor`` (the inverse representation: back to vertices)."""
    return offsets + anchor


class Normalizer(nn.Module):
    """Standardize flattened offsets ``(B, 3n)``: ``z = (x − mean) / std``; buffers in the checkpoint.

    Args:
        num_vertices: n (the buffers are sized from it so a checkpoint can be rebuilt empty).
        std_mode: ``"axis"`` (3 stds, pooled), ``"coordinate"`` (3n stds) or ``"none"``.
    """

    def __init__(self, num_vertices: int, std_mode: str = "axis", eps: float = 1e-6) -> None:
        super().__init__()
        if std_mode not in STD_MODES:
            raise ValueError(f"std_mode must be one of {STD_MODES}, got {std_mode!r}")
        self.num_vertices = int(num_vertices)
        self.std_mode = std_mode
        self.eps = float(eps)
        dim = 3 * self.num_vertices
        self.register_buffer("mean", torch.zeros(dim))
        self.register_buffer("std", torch.ones(dim))  # always stored expanded to 3n

    @property
    def dim(self) -> int:
        return 3 * self.num_vertices

    @torch.no_grad()
    def fit(self, batches: Iterable[np.ndarray | torch.Tensor]) -> Normalizer:
        """Fit from an iterable of offset blocks ``(b, n, 3)`` or ``(b, 3n)`` (one pass, float64)."""
        dim = self.dim
        count, total, total_sq = 0, np.zeros(dim), np.zeros(dim)
        for block in batches:
            block = np.asarray(block, dtype=np.float64).reshape(len(block), -1)
            if block.shape[1] != dim:
                raise ValueError(
                    f"Normalizer.fit: expected {dim} values per sample, got {block.shape[1]}"
                )
            count += len(block)
            total += block.sum(0)
            total_sq += np.square(block).sum(0)
        if count == 0:
            raise ValueError("Normalizer.fit: no samples")
        mean = total / count
        var = np.maximum(total_sq / count - mean**2, 0.0)  # per coordinate, population variance
        if self.std_mode == "coordinate":
            std = np.sqrt(var)
        elif self.std_mode == "axis":
            per_axis = np.sqrt(var.reshape(-1, 3).mean(0))  # mean variance over vertices, per xyz
            std = np.tile(per_axis, self.num_vertices)
        else:
            std = np.ones(dim)
        std = np.maximum(std, self.eps)
        self.mean.copy_(torch.from_numpy(mean).float())
        self.std.copy_(torch.from_numpy(std).float())
        return self

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.normalize(x)

    def normalize(self, x: torch.Tensor) -> torch.Tensor:
        """``(B, 3n)`` or ``(B, n, 3)`` offsets -> ``(B, 3n)`` normalized."""
        x = x.reshape(x.shape[0], -1)
        return (x - self.mean) / self.std

    def denormalize(self, z: torch.Tensor) -> torch.Tensor:
        """``(B, 3n)`` normalized -> ``(B, n, 3)`` offsets (metres)."""
        return (z * self.std + self.mean).reshape(z.shape[0], self.num_vertices, 3)
