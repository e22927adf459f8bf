"""Face and vertex normals of triangle meshes, batched and differentiable (pure torch).

Conventions: vertices ``(B, V, 3)`` (or an unbatched ``(V, 3)``, returned unbatched), faces
``(F, 3)`` integer indices shared by the batch, counter-clockwise winding -> outward normal
(right-hand rule). Degenerate faces (zero area) get a zero normal and a finite gradient,
never NaN; a vertex that no face uses also gets a zero normal.
"""

from __future__ import annotations

import torch

__all__ = ["face_areas", "face_cross", "face_normals", "safe_normalize", "vertex_normals"]

EPS = 1e-12


def safe_normalize(x: torch.Tensor, *, eps: float = EPS) -> torch.Tensor:
    """``x / |x|`` along the last dim; vectors shorter than ``eps`` become zero.

    The gradient of ``x / |x|`` is unbounded at the origin (and 0/0 for autograd), so a
    degenerate vector gets a zero output and a zero gradient instead: the square root only
    ever sees a positive argument, which keeps the backward pass free of NaN.
    """
    sq = (x * x).sum(-1, keepdim=True)
    ok = sq > eps * eps
    inv = torch.rsqrt(torch.where(ok, sq, torch.ones_like(sq)))
    return torch.where(ok, x * inv, torch.zeros_like(x))


def _check(v: torch.Tensor, faces: torch.Tensor, name: str) -> tuple[torch.Tensor, bool]:
    """Validate shapes; return ``v`` as ``(B, V, 3)`` and whether it came unbatched."""
    if not isinstance(v, torch.Tensor) or v.ndim not in (2, 3) or v.shape[-1] != 3:
        shape = tuple(v.shape) if isinstance(v, torch.Tensor) else type(v).__name__
        raise ValueError(f"{name}: expected vertices of shape (B, V, 3) or (V, 3), got {shape}")
    if not v.is_floating_point():
        raise ValueError(f"{name}: expected float vertices, got dtype {v.dtype}")
    if not isinstance(faces, torch.Tensor) or faces.ndim != 2 or faces.shape[1] != 3:
        shape = tuple(faces.shape) if isinstance(faces, torch.Tensor) else type(faces).__name__
        raise ValueError(f"{name}: expected faces of shape (F, 3), got {shape}")
    if faces.dtype.is_floating_point or faces.dtype == torch.bool:
        raise ValueError(f"{name}: expected integer faces, got dtype {faces.dtype}")
    if faces.device != v.device:
        raise ValueError(f"{name}: faces on {faces.device} but vertices on {v.device}")
    unbatched = v.ndim == 2
    return (v.unsqueeze(0) if unbatched else v), unbatched


def face_cross(v: torch.Tensor, faces: torch.Tensor) -> torch.Tensor:
    """Unnormalized face normals ``(v1 − v0) × (v2 − v0)``: ``(B, V, 3) -> (B, F, 3)``.

    Its length is twice the face area, which is what area weighting needs.
    """
    vb, unbatched = _check(v, faces, "face_cross")
    faces = faces.long()
    v0, v1, v2 = (vb[:, faces[:, i]] for i in range(3))
    n = torch.linalg.cross(v1 - v0, v2 - v0, dim=-1)
    return n[0] if unbatched else n


def face_areas(v: torch.Tensor, faces: torch.Tensor) -> torch.Tensor:
    """Triangle areas: ``(B, V, 3) -> (B, F)``."""
    return 0.5 * torch.linalg.vector_norm(face_cross(v, faces), dim=-1)


def face_normals(v: torch.Tensor, faces: torch.Tensor, *, eps: float = EPS) -> torch.Tensor:
    """Unit face normals: ``v (B, V, 3), faces (F, 3) -> (B, F, 3)``."""
    return safe_normalize(face_cross(v, faces), eps=eps)


def vertex_normals(v: torch.Tensor, faces: torch.Tensor, *, eps: float = EPS) -> torch.Tensor:
    """Area-weighted unit vertex normals: ``v (B, V, 3), faces (F, 3) -> (B, V, 3)``.

    Each vertex sums the unnormalized normals of its faces (length = 2·area, so larger faces
    count more), then the sum is normalized.
    """
    vb, unbatched = _check(v, faces, "vertex_normals")
    faces = faces.long()
    fn = face_cross(vb, faces)  # (B, F, 3)
    acc = torch.zeros_like(vb)
    for i in range(3):
        # index_add (out of place) scatters each face's normal onto its i-th corner; autograd
        # passes the gradient back as a gather.
        acc = acc.index_add(1, faces[:, i], fn)
    n = safe_normalize(acc, eps=eps)
    return n[0] if unbatched else n
