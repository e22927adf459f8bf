"""Face and vertex normals: analytic cases, a sphere, degenerate faces, gradients."""

from __future__ import annotations

import math

import pytest
import torch
import trimesh

from garmentnet.geometry.normals import face_areas, face_normals, vertex_normals

TRI = torch.tensor([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
FACE = torch.tensor([[0, 1, 2]])


def test_face_normal_follows_winding():
    assert torch.allclose(face_normals(TRI[None], FACE), torch.tensor([[[0.0, 0.0, 1.0]]]))
    flipped = face_normals(TRI[None], FACE.flip(1))
    assert torch.allclose(flipped, torch.tensor([[[0.0, 0.0, -1.0]]]))
    assert face_areas(TRI[None], FACE).item() == pytest.approx(0.5)


def test_vertex_normal_is_area_weighted():
    # Vertex 0 is shared by a face in the xy-plane (area 2, normal +z) and one in the
    # xz-plane (area 1/2, normal −y): its normal is ∝ 2·(0,0,1) + 0.5·(0,−1,0).
    v = torch.tensor([[0.0, 0, 0], [2, 0, 0], [0, 2, 0], [1, 0, 0], [0, 0, 1]])
    faces = torch.tensor([[0, 1, 2], [0, 3, 4]])
    n = vertex_normals(v[None], faces)[0]
    expected = torch.tensor([0.0, -0.5, 2.0]) / math.hypot(0.5, 2.0)
    assert torch.allclose(n[0], expected, atol=1e-6)
    assert torch.allclose(n[2], torch.tensor([0.0, 0, 1]))  # only the first face
    assert torch.allclose(n[4], torch.tensor([0.0, -1, 0]))  # only the second face


def test_sphere_vertex_normals_are_radial():
    mesh = trimesh.creation.icosphere(subdivisions=3)
    v = torch.as_tensor(mesh.vertices, dtype=torch.float32)[None]
    faces = torch.as_tensor(mesh.faces)
    n = vertex_normals(v, faces)
    radial = v / v.norm(dim=-1, keepdim=True)
    cos = (n * radial).sum(-1)
    assert cos.min() > 0.999
    assert torch.allclose(n.norm(dim=-1), torch.ones(1, v.shape[1]), atol=1e-5)
    # Face normals point outward too (trimesh's winding is counter-clockwise from outside).
    centroids = v[0, faces].mean(1)
    assert ((face_normals(v, faces)[0] * centroids).sum(-1) > 0).all()


def test_rotation_equivariance_and_batch():
    torch.manual_seed(0)
    mesh = trimesh.creation.icosphere(subdivisions=1)
    v = torch.as_tensor(mesh.vertices, dtype=torch.float32) * torch.tensor([1.0, 2.0, 0.5])
    faces = torch.as_tensor(mesh.faces)
    rot, _ = torch.linalg.qr(torch.randn(3, 3))
    rot = rot * torch.linalg.det(rot)  # a proper rotation keeps the winding's handedness
    batch = torch.stack([v, v @ rot.T])
    n = vertex_normals(batch, faces)
    assert torch.allclose(n[1], n[0] @ rot.T, atol=1e-5)
    assert torch.allclose(vertex_normals(v, faces), n[0])  # unbatched (V, 3) works too
    assert face_normals(v, faces).shape == (faces.shape[0], 3)


def test_degenerate_face_is_zero_with_finite_gradient():
    v = torch.tensor([[[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0], [5, 5, 5]]])
    v.requires_grad_(True)
    faces = torch.tensor([[0, 1, 2], [0, 1, 3]])  # the second face is a line: zero area
    fn = face_normals(v, faces)
    vn = vertex_normals(v, faces)
    assert torch.equal(fn[0, 1], torch.zeros(3))
    assert torch.equal(vn[0, 3], torch.zeros(3))  # only used by the degenerate face
    assert torch.equal(vn[0, 4], torch.zeros(3))  # used by no face
    (fn.sum() + vn.sum()).backward()
    assert torch.isfinite(v.grad).all()


def test_gradcheck():
    mesh = trimesh.creation.icosphere(subdivisions=0)
    v = torch.as_tensor(mesh.vertices, dtype=torch.float64)[None].requires_grad_(True)
    faces = torch.as_tensor(mesh.faces)
    assert torch.autograd.gradcheck(lambda x: vertex_normals(x, faces), (v,))
    assert torch.autograd.gradcheck(lambda x: face_normals(x, faces), (v,))


@pytest.mark.parametrize(
    ("v", "faces", "match"),
    [
        (torch.zeros(1, 4, 2), FACE, r"\(B, V, 3\)"),
        (torch.zeros(1, 1, 4, 3), FACE, r"\(B, V, 3\)"),
        (TRI[None], torch.tensor([0, 1, 2]), r"\(F, 3\)"),
        (TRI[None], FACE.float(), "integer"),
        (TRI[None].long(), FACE, "float"),
    ],
)
def test_bad_inputs_raise(v, faces, match):
    with pytest.raises(ValueError, match=match):
        vertex_normals(v, faces)
