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
  neighbouring anchors in every frame, so the offsets are as smooth as the garment;
- ``gfb_blend`` (garment from body, the GfB rows): ``offset = garment − W · body_vertices`` with
  ``W (n, nb)`` a fixed blend of the :data:`BLEND_ANCHORS` reference-body vertices nearest each
  template vertex, Gaussian in distance (σ = :data:`BLEND_SIGMA_M`; :func:`blend_weights`).
  One anchor per vertex follows one body part: at the armpit and the shoulder neighbouring
  garment vertices are anchored to the arm and to the torso, and when the arm moves the
  input-blind mean offset there shears the cloth. The blend moves the anchors as skinning
  weights would. Measured on the reproduction T-shirt set, random split, input-blind (mean
  offset) reconstruction: one anchor MSE 1646 mm², NCS 0.877; the blend of 64 (σ 6 cm)
  1583 mm², NCS 0.931 (the GfG mean shape: 3702 mm², 0.914). Dress: 1267 / 0.905 → 1196 / 0.920.

All are ``offset = garment − anchor`` with a per-sample ``anchor (n, 3)``, so the inverse is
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
    "blend_weights",
    "fixed_closest",
    "from_offsets",
    "to_offsets",
    "torch_sparse",
]

REPRESENTATIONS = ("gfg", "gfb", "gfb_fixed", "gfb_blend")
BODY_REPRESENTATIONS = ("gfb", "gfb_fixed", "gfb_blend")  # anchored on the body: need its vertices
# gfb_blend's anchors: measured on both reproduction sets (module docstring), k = 8 / 32 / 64 / 128
# at σ = 2 / 4 / 6 / 8 cm gave blind NCS 0.924 / 0.930 / 0.931 / 0.931 (T-shirt): 64 is where it
# stops improving, and a wider blend would reach across the body (both arms, the legs for a dress)
BLEND_ANCHORS = 64
BLEND_SIGMA_M = 0.06
STD_MODES = ("axis", "coordinate", "none")


def _check_kind(kind: str) -> None:
    if kind not in REPRESENTATIONS:
        raise ValueError(f"representation must be one of {REPRESENTATIONS}, got {kind!r}")


def anchors(
    kind: str, *, template_vertices=None, body_vertices=None, body_closest=None, blend=None
):
    """The points offsets are measured from.

    ``gfg``: ``template_vertices (n, 3)`` (returned as is, broadcasts over a batch);
    ``gfb``: ``body_vertices (B, nb, 3)`` gathered at ``body_closest (B, n)`` -> ``(B, n, 3)``
    (unbatched ``(nb, 3)`` / ``(n,)`` give ``(n, 3)``); ``gfb_fixed``: the same at one
    ``body_closest (n,)`` for every sample (:func:`fixed_closest`); ``gfb_blend``: ``blend (n, nb)``
    (:func:`blend_weights`, a scipy sparse matrix) times ``body_vertices (B, nb, 3)`` or ``(nb, 3)``.
    numpy in, numpy out; torch in, torch out.
    """
    _check_kind(kind)
    if kind == "gfg":
        if template_vertices is None:
            raise ValueError("gfg needs template_vertices")
        return template_vertices
    if kind == "gfb_blend":
        if body_vertices is None or blend is None:
            raise ValueError("gfb_blend needs body_vertices and blend")
        return _blend(blend, body_vertices)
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


def blend_weights(
    template_vertices, body_vertices, *, k: int = BLEND_ANCHORS, sigma: float = BLEND_SIGMA_M
):
    """``W (n, nb)`` scipy CSR, rows summing to 1: each template vertex's ``k`` nearest vertices of
    ``body_vertices (nb, 3)`` (the reference body, same frame), weighted
    ``exp(−(d² − d_min²) / 2σ²)`` so the nearest weighs most (``gfb_blend``'s anchors)."""
    import scipy.sparse as sp
    from scipy.spatial import cKDTree

    body = np.asarray(body_vertices, np.float64)
    k = min(int(k), len(body))
    d, j = cKDTree(body).query(np.asarray(template_vertices, np.float64), k=k)
    d, j = d.reshape(len(d), k), j.reshape(len(j), k)
    w = np.exp(-(d**2 - d[:, :1] ** 2) / (2.0 * float(sigma) ** 2))
    w /= w.sum(1, keepdims=True)
    rows = np.repeat(np.arange(len(j)), k)
    return sp.csr_matrix((w.ravel(), (rows, j.ravel())), shape=(len(j), len(body)))


def torch_sparse(matrix, *, dtype=torch.float32, device=None) -> torch.Tensor:
    """A scipy sparse matrix as a coalesced torch COO tensor (for ``torch.sparse.mm``)."""
    m = matrix.tocoo()
    idx = torch.as_tensor(np.stack([m.row, m.col]), dtype=torch.int64)
    return torch.sparse_coo_tensor(idx, m.data, m.shape, dtype=dtype, device=device).coalesce()


def _blend(weights, body_vertices):
    """``weights (n, nb)`` sparse times ``body_vertices (…, nb, 3)`` -> ``(…, n, 3)``."""
    if isinstance(body_vertices, torch.Tensor):
        wt = torch_sparse(weights, dtype=body_vertices.dtype, device=body_vertices.device)
        flat = body_vertices.movedim(-2, 0).reshape(body_vertices.shape[-2], -1)
        out = torch.sparse.mm(wt, flat).reshape(weights.shape[0], *body_vertices.shape[:-2], 3)
        return out.movedim(0, -2)
    body = np.asarray(body_vertices)
    flat = np.moveaxis(body, -2, 0).reshape(body.shape[-2], -1)
    out = np.asarray(weights @ flat).reshape(weights.shape[0], *body.shape[:-2], 3)
    return np.moveaxis(out, 0, -2).astype(body.dtype, copy=False)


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
