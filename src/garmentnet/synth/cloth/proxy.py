"""A coarse simulation proxy of a garment, and the template's vertices carried on it.

Where a sample's time goes (``bench/bench_generate.py``): the cloth solver, whose cost grows with
the cloth's vertex count (VBD's per-colour sweeps over every vertex, 40 substeps a frame). The
garment the networks learn keeps the template's full resolution (its vertex order is the dataset's
identity), but the physics does not need it: the cloth is simulated on a quadric-decimated copy
(:func:`make_proxy`, ~1,600 vertices for the 6,436-vertex T-shirt) and every template vertex
rides on the proxy triangle it lies over (:class:`ClothProxy`).

The embedding: at rest each template vertex ``p`` is projected onto the plane of its closest
proxy triangle, giving barycentric coordinates ``b`` (of the projection; they may leave [0, 1]
slightly where the proxy is smaller than the template) and a signed distance ``d`` along that
triangle's normal. A simulated proxy frame ``x`` gives ``p' = sum_i b_i x_i + d n(x)``, exact at
rest and following each triangle's stretch, shear and rotation. ``d`` is what the decimation
flattened (millimetres), so the error a triangle's change of normal brings is ``d`` times that
angle. (Interpolated vertex normals instead of the face's were tried: on the T-shirt's collar and
hems, where the normals turn fast, the projection they need does not converge, 7.5 mm off at
rest.)

Decimation is Fast-Quadric-Mesh-Simplification (``fast-simplification``, the library trimesh's
own ``simplify_quadric_decimation`` calls); closest triangles come from trimesh's proximity query.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from garmentnet.synth.cloth.params import ClothParams, SimError

__all__ = ["ClothProxy", "keep_outside", "make_proxy", "proxy_params"]


def _unit(a: np.ndarray) -> np.ndarray:
    return a / np.maximum(np.linalg.norm(a, axis=-1, keepdims=True), 1e-20)


def _face_normals(corners: np.ndarray) -> np.ndarray:
    """Unit normals of triangles given as corners (..., 3, 3)."""
    c = corners
    return _unit(np.cross(c[..., 1, :] - c[..., 0, :], c[..., 2, :] - c[..., 0, :]))


@dataclass(frozen=True)
class ClothProxy:
    """A coarse cloth (``vertices`` (k, 3), ``faces`` (mk, 3) int32) and the embedding of the
    ``n`` template vertices in it: ``triangle`` (n,) int64, ``barycentric`` (n, 3), ``offset``
    (n,) metres along the triangle's normal."""

    vertices: np.ndarray
    faces: np.ndarray
    triangle: np.ndarray
    barycentric: np.ndarray
    offset: np.ndarray

    @property
    def num_template_vertices(self) -> int:
        return len(self.triangle)

    def carry(self, frames: np.ndarray) -> np.ndarray:
        """Template vertices (..., n, 3) float32 from proxy frames (..., k, 3)."""
        x = np.asarray(frames, np.float64)
        if x.shape[-2:] != self.vertices.shape:
            raise SimError(f"proxy frames: expected (..., {len(self.vertices)}, 3), got {x.shape}")
        corners = x[..., self.faces[self.triangle], :]  # (..., n, 3 corners, 3)
        base = np.einsum("...nij,ni->...nj", corners, self.barycentric)
        return (base + self.offset[:, None] * _face_normals(corners)).astype(np.float32)


def _decimate(vertices: np.ndarray, faces: np.ndarray, target: int) -> tuple:
    import fast_simplification

    reduction = 1.0 - target / len(vertices)
    v, f = fast_simplification.simplify(
        np.asarray(vertices, np.float32), np.asarray(faces, np.int32), target_reduction=reduction
    )
    v, f = np.asarray(v, np.float64), np.asarray(f, np.int64)
    # drop what the collapse left without a face, keeping the order of the rest
    used = np.zeros(len(v), bool)
    used[f.ravel()] = True
    remap = np.cumsum(used) - 1
    return v[used], remap[f]


def make_proxy(vertices: np.ndarray, faces: np.ndarray, target_vertices: int) -> ClothProxy:
    """Decimate the template ``vertices`` (n, 3), ``faces`` (m, 3) to about ``target_vertices``
    and embed every template vertex in the result. Deterministic for the same input."""
    import trimesh

    v = np.asarray(vertices, np.float64)
    f = np.asarray(faces, np.int64)
    if not 3 <= target_vertices < len(v):
        raise SimError(
            f"sim.cloth_vertices={target_vertices}: must be between 3 and the template's "
            f"{len(v)} vertices (null simulates the template itself)"
        )
    cv, cf = _decimate(v, f, target_vertices)
    if len(cf) == 0:
        raise SimError(f"sim.cloth_vertices={target_vertices}: decimation left no triangles")
    mesh = trimesh.Trimesh(cv, cf, process=False)
    _, _, tri = trimesh.proximity.closest_point(mesh, v)
    tri = np.asarray(tri, np.int64)
    corners = cv.astype(np.float32).astype(np.float64)[cf[tri]]  # as the simulation sees it
    normal = _face_normals(corners)
    offset = np.einsum("ni,ni->n", v - corners[:, 0], normal)
    projected = v - offset[:, None] * normal
    bary = trimesh.triangles.points_to_barycentric(corners, projected)
    return ClothProxy(
        vertices=cv.astype(np.float32),
        faces=cf.astype(np.int32),
        triangle=tri,
        barycentric=np.asarray(bary, np.float64),
        offset=offset,
    )


def keep_outside(verts, faces, body_frames, body_faces, max_fraction=0.15, max_depth=0.04) -> int:
    """Push the carried template's penetrating vertices out of the body, in place, on frames
    where at most ``max_fraction`` of them are inside and none deeper than ``max_depth`` metres;
    returns how many frames it changed.

    Contact holds the proxy's particles off the skin, but they sit ~3 cm apart, and where an arm
    presses the cloth to the torso (a dribble, crossed arms) or the body folds on it (bending
    over, a knee raised into the hem) a coarse triangle is folded through the skin. The paper's
    own interpenetration removal (Algorithm 1,
    :func:`garmentnet.geometry.interpenetration.resolve`: penetrating vertices moved 2 mm
    outside, the push spread smoothly over their neighbours) puts those vertices back on the
    surface. The limits come from ``bench/bench_push_out.py`` (the depths it measured on CMU
    frames and what the solve left inside: docs/generator.md). A frame past either limit stays
    as simulated, and is rejected.
    """
    from garmentnet.geometry.interpenetration import resolve

    changed = 0
    for t in range(len(verts)):
        pushed, info = resolve(verts[t], faces, body_frames[t], body_faces, max_iter=8)
        inside = info["penetrating_before"]
        if 0 < inside <= max_fraction * len(pushed) and info["max_depth_before"] <= max_depth:
            verts[t] = pushed
            changed += 1
    return changed


def proxy_params(params: ClothParams | None, template_vertices: int, proxy_vertices: int):
    """``params`` for a proxy of the cloth: the same fabric and total mass, so each of its fewer
    particles is ``template / proxy`` times heavier, and the contact stiffness and damping scale
    with it. Contact then accelerates a particle as it does on the template: at the template's
    2e3 N/m a 4x heavier particle sank into the shoulders when a walk started (2 % of the proxy
    inside the body), and the friction VBD gives depends on stiffness over mass (ClothParams)."""
    import dataclasses

    p = params or ClothParams()
    ratio = template_vertices / proxy_vertices
    return dataclasses.replace(p, contact_ke=p.contact_ke * ratio, contact_kd=p.contact_kd * ratio)
