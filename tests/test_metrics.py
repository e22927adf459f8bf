"""The tables' metrics on analytic cases: vertex MSE in mm², normal cosine similarity."""

from __future__ import annotations

import math

import pytest
import torch
import trimesh

from garmentnet.metrics import ncs, vertex_mse_mm2


def sphere(b=2):
    mesh = trimesh.creation.icosphere(subdivisions=2)
    v = torch.as_tensor(mesh.vertices, dtype=torch.float32)
    return v.expand(b, -1, -1).clone(), torch.as_tensor(mesh.faces)


def soup(f=50, seed=0):
    """F disjoint random triangles (vertex 3i..3i+2 form face i), batch of one."""
    g = torch.Generator().manual_seed(seed)
    return torch.randn(1, 3 * f, 3, generator=g), torch.arange(3 * f).reshape(f, 3)


def test_identical_meshes():
    v, faces = sphere()
    assert torch.equal(vertex_mse_mm2(v, v), torch.zeros(2))
    assert torch.allclose(ncs(v, v, faces), torch.ones(2))
    assert ncs(v, v, faces).shape == (2,)


@pytest.mark.parametrize("f", [1, 7, 50])
def test_one_reversed_face_costs_exactly_2_over_f(f):
    target, faces = soup(f)
    pred = target.clone()
    pred[0, [0, 1]] = target[0, [1, 0]]  # swap two corners of face 0: its normal reverses
    assert ncs(pred, target, faces).item() == pytest.approx(1 - 2 / f, abs=1e-6)


def test_one_reflected_face_among_a_mesh():
    # Reflecting a face in the xy-plane through the yz-plane keeps its plane but reverses its
    # orientation (a reflection has determinant −1): its normal goes from ±z to ∓z.
    target, faces = soup(10)
    target[0, :3, 2] = 0.0  # face 0 in the xy-plane, normal ±z
    pred = target.clone()
    pred[0, :3, 0] *= -1.0  # reflect x: same plane, reversed orientation
    assert ncs(pred, target, faces).item() == pytest.approx(1 - 2 / 10, abs=1e-6)


def test_translation_gives_d_squared_in_mm2():
    v, _ = sphere()
    d = torch.tensor([0.003, 0.004, 0.0])  # 5 mm
    assert torch.allclose(vertex_mse_mm2(v + d, v), torch.full((2,), 25.0), rtol=1e-4)
    shift = torch.tensor([[[0.01, 0.0, 0.0]], [[0.02, 0.0, 0.0]]])  # 10 mm and 20 mm
    assert torch.allclose(vertex_mse_mm2(v + shift, v), torch.tensor([100.0, 400.0]), rtol=1e-4)


def test_rigid_rotation_gives_cos_theta():
    v, faces = sphere(b=1)
    theta = math.radians(40)
    c, s = math.cos(theta), math.sin(theta)
    rot = torch.tensor([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    # Every face normal turns by at most θ about z: NCS is the mean of their cosines, which is
    # cos θ for normals ⟂ z and 1 for normals ∥ z — strictly between, and translation-free.
    score = ncs(v @ rot.T, v, faces).item()
    assert c < score < 1.0
    assert ncs(v + 5.0, v, faces).item() == pytest.approx(1.0, abs=1e-6)
    # A flat mesh in the xz-plane (normals ⟂ z) rotated by θ about z scores exactly cos θ.
    flat = torch.tensor([[[0.0, 0, 0], [1, 0, 0], [0, 0, 1]]])
    tri = torch.tensor([[0, 1, 2]])
    assert ncs(flat @ rot.T, flat, tri).item() == pytest.approx(c, abs=1e-6)


def test_bad_inputs_raise():
    v, faces = sphere()
    with pytest.raises(ValueError, match="differ in shape"):
        vertex_mse_mm2(v, v[:1])
    with pytest.raises(ValueError, match=r"\(B, V, 3\)"):
        ncs(v[0], v[0], faces)
