"""The left-right mirror of a garment template: which surface point each vertex maps to.

A horizontally flipped input image shows the mirrored scene: the body, the garment, the gravity
and the cameras reflected about the body's sagittal plane (root-frame ``x = 0``; anny is exactly
symmetric there). In the root frame the flipped image's garment is ``reflect(garment)``, but a
template's vertices are not in mirror pairs (the T-shirt's mesh is not symmetric: the nearest
vertex to a reflected vertex is 4.7 mm away on average, up to 20 mm), so the reflected garment
is resampled at the template's own vertices: vertex ``i`` of the mirrored garment is the
barycentric blend of the reflected garment at the face the reflected vertex ``i`` lands on.

:func:`mirror_map` returns that resampling as a sparse ``(n, n)`` matrix ``P`` (3 entries per
row), so ``mirrored = P @ (garment * [-1, 1, 1])`` for any garment of the template's topology.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from garmentnet.errors import GarmentnetError

__all__ = ["MIRROR_AXIS", "MirrorError", "mirror_map", "reflect"]

MIRROR_AXIS = 0  # root-frame x: anny faces -y with z up, so x runs from the body's left to right


class MirrorError(GarmentnetError):
    """A template is too far from left-right symmetric for its mirror to be a training sample."""


def reflect(points: np.ndarray, axis: int = MIRROR_AXIS) -> np.ndarray:
    """``points (…, 3)`` reflected about the plane ``points[..., axis] = 0``."""
    out = np.array(points, copy=True)
    out[..., axis] *= -1
    return out


def mirror_map(
    vertices: np.ndarray, faces: np.ndarray, *, axis: int = MIRROR_AXIS, max_error_m: float = 0.01
) -> tuple[sp.csr_matrix, np.ndarray]:
    """``P (n, n)`` CSR (rows sum to 1) and the per-vertex symmetry error ``(n,)`` in metres.

    Row ``i`` holds the barycentric weights of the point of the template surface closest to the
    reflected vertex ``i`` (:func:`_closest_on_surface`); the error is that point's distance,
    how far the template's own shape is from symmetric there. Raises :class:`MirrorError` when
    the mean error exceeds ``max_error_m`` (a garment that is not left-right symmetric).
    """
    v = np.asarray(vertices, np.float64)
    f = np.asarray(faces, np.int64)
    query = reflect(v, axis)
    closest, dist, tri = _closest_on_surface(v, f, query)
    corners = v[f[tri]]  # (n, 3, 3)
    import trimesh

    bary = trimesh.triangles.points_to_barycentric(corners, closest)
    bary = np.clip(bary, 0.0, None)
    bary /= bary.sum(1, keepdims=True)
    if float(dist.mean()) > max_error_m:
        raise MirrorError(
            f"template: its mirror image lies {1e3 * dist.mean():.1f} mm from its surface on "
            f"average (limit {1e3 * max_error_m:.0f} mm); the garment is not left-right "
            "symmetric, so a flipped image has no label (data.mirror=false)"
        )
    rows = np.repeat(np.arange(len(v)), 3)
    p = sp.csr_matrix((bary.ravel(), (rows, f[tri].ravel())), shape=(len(v), len(v)))
    return p, dist


def _closest_on_surface(v: np.ndarray, f: np.ndarray, query: np.ndarray, k: int = 8):
    """Closest surface points ``(q, 3)``, distances ``(q,)`` and faces ``(q,)`` of ``query``.

    trimesh's ``proximity.closest_point`` needs the optional rtree package; the candidates here
    are the faces around each query's ``k`` nearest vertices (a garment mesh is fine and even,
    so the closest face touches one of them), measured with trimesh's vectorised
    point-triangle projection."""
    import trimesh
    from scipy.spatial import cKDTree

    _, near = cKDTree(v).query(query, k=k)
    vf = sp.csr_matrix((np.ones(f.size), (f.ravel(), np.repeat(np.arange(len(f)), 3))),
                       shape=(len(v), len(f)))  # fmt: skip
    pick = sp.csr_matrix((np.ones(near.size), (np.repeat(np.arange(len(query)), k), near.ravel())),
                         shape=(len(query), len(v))) @ vf  # fmt: skip
    pick = pick.tocoo()
    q_idx, f_idx = pick.row, pick.col
    pts = trimesh.triangles.closest_point(v[f[f_idx]], query[q_idx])
    d = np.linalg.norm(pts - query[q_idx], axis=1)
    order = np.lexsort((d, q_idx))  # per query, nearest first
    first = order[np.r_[True, q_idx[order][1:] != q_idx[order][:-1]]]
    return pts[first], d[first], f_idx[first]
