"""Eq. 5 inside test and closest vertices on a real closed mesh (an icosphere)."""

import numpy as np
import pytest
import trimesh

from garmentnet.geometry.proximity import (
    ProximityError,
    body_vertex_normals,
    closest_vertices,
    inside_body,
)


@pytest.fixture(scope="module")
def sphere():
    m = trimesh.creation.icosphere(subdivisions=3, radius=0.2)
    return np.asarray(m.vertices), np.asarray(m.faces)


def test_closest_vertices_exact_hits(sphere):
    v, _ = sphere
    idx, dist = closest_vertices(v[[5, 17, 100]] * 1.0, v)
    assert idx.dtype == np.int64 and idx.tolist() == [5, 17, 100]
    assert np.allclose(dist, 0.0)


def test_vertex_normals_point_outward(sphere):
    v, f = sphere
    n = body_vertex_normals(v, f)
    assert n.shape == v.shape
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0)
    assert (np.einsum("ij,ij->i", n, v / np.linalg.norm(v, axis=1, keepdims=True)) > 0.99).all()


def test_inside_body_scaled_copies(sphere):
    v, f = sphere
    rng = np.random.default_rng(0)
    dirs = rng.normal(size=(500, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    assert inside_body(dirs * 0.15, v, f).all()
    assert not inside_body(dirs * 0.25, v, f).any()
    idx, _ = closest_vertices(dirs * 0.15, v)
    normals = body_vertex_normals(v, f)
    assert inside_body(dirs * 0.15, v, f, idx=idx, normals=normals).all()


def test_bad_input_names_the_array(sphere):
    v, f = sphere
    with pytest.raises(ProximityError, match="points"):
        inside_body(np.zeros((4, 2)), v, f)
    with pytest.raises(ProximityError, match="body_f"):
        body_vertex_normals(v, f + len(v))
    with pytest.raises(ProximityError, match="NaN"):
        closest_vertices(np.full((1, 3), np.nan), v)
