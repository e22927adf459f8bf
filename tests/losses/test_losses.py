"""Eq. 1–3 on hand-computed cases, the normal term's gradient, and CompositeLoss."""

from __future__ import annotations

import math

import pytest
import torch

from garmentnet.losses import (
    CompositeLoss,
    NormalTerm,
    VertexMSE,
    WeightedPCAL1,
    normal_cosine,
    normal_term,
    vertex_mse,
    weighted_pca_l1,
)

TRI = torch.tensor([[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]])
FACE = torch.tensor([[0, 1, 2]])


def mesh(b=2, v=30, f=40, seed=0):
    g = torch.Generator().manual_seed(seed)
    faces = torch.stack([torch.randperm(v, generator=g)[:3] for _ in range(f)])
    return torch.randn(b, v, 3, generator=g), faces


def flat_grid(n=4):
    """An n×n grid of vertices in the xy-plane, two counter-clockwise triangles per cell."""
    ys, xs = torch.meshgrid(torch.arange(n), torch.arange(n), indexing="ij")
    v = torch.stack([xs, ys, torch.zeros_like(xs)], -1).reshape(1, -1, 3).float()
    i = torch.arange(n * n).reshape(n, n)[:-1, :-1].flatten()
    faces = torch.cat(
        [torch.stack([i, i + 1, i + n + 1], 1), torch.stack([i, i + n + 1, i + n], 1)]
    )
    return v, faces


# ---- Eq. 1 -------------------------------------------------------------------------------


def test_vertex_mse_identical_is_zero_and_translation_is_d_squared():
    v, _ = mesh()
    assert vertex_mse(v, v).item() == 0.0
    d = torch.tensor([0.3, -0.4, 1.2])  # |d|² = 0.09 + 0.16 + 1.44 = 1.69
    assert vertex_mse(v + d, v).item() == pytest.approx(1.69, rel=1e-5)
    assert vertex_mse(v + d, v, reduction="none").shape == (2,)


def test_vertex_mse_hand_computed():
    pred = torch.tensor([[[1.0, 0, 0], [0, 2, 0]], [[0, 0, 0], [0, 0, 0]]])
    target = torch.zeros_like(pred)
    # sample 0: (1 + 4)/2 = 2.5; sample 1: 0; batch mean 1.25
    assert torch.allclose(vertex_mse(pred, target, reduction="none"), torch.tensor([2.5, 0.0]))
    assert VertexMSE()(pred, target).item() == pytest.approx(1.25)
    assert VertexMSE(reduction="sum")(pred, target).item() == pytest.approx(2.5)


# ---- Eq. 2 -------------------------------------------------------------------------------


def test_weighted_pca_l1_hand_computed():
    pred = torch.tensor([[1.0, -2.0, 3.0], [0.0, 0.0, 0.0]])
    target = torch.tensor([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    w = torch.tensor([0.5, 0.3, 0.2])
    # sample 0: (0.5·1 + 0.3·2 + 0.2·3)/3 = 1.7/3; sample 1: 0.2·1/3
    expected = torch.tensor([1.7 / 3, 0.2 / 3])
    assert torch.allclose(weighted_pca_l1(pred, target, w, reduction="none"), expected)
    assert weighted_pca_l1(pred, target, w).item() == pytest.approx(1.9 / 6)
    assert WeightedPCAL1(w)(pred, target).item() == pytest.approx(1.9 / 6)
    assert WeightedPCAL1()(pred, target, w).item() == pytest.approx(1.9 / 6)


def test_weighted_pca_l1_errors():
    p = torch.zeros(2, 3)
    with pytest.raises(ValueError, match=r"weights of shape \(3,\)"):
        weighted_pca_l1(p, p, torch.ones(4))
    with pytest.raises(ValueError, match=r"\(B, l\)"):
        weighted_pca_l1(p[0], p[0], torch.ones(3))
    with pytest.raises(ValueError, match="no weights"):
        WeightedPCAL1()(p, p)


# ---- Eq. 3 normal term -------------------------------------------------------------------


def test_normal_term_values():
    v, faces = mesh()
    # identical meshes: every used vertex has cos = 1 -> −λ·k^e on the fraction of used vertices
    used = torch.zeros(v.shape[1], dtype=torch.bool)
    used[faces.flatten()] = True
    frac = used.float().mean().item()
    assert normal_term(v, v, faces).item() == pytest.approx(-1000 * 27 * frac, rel=1e-5)
    linear = normal_term(v, v, faces, lam=2.0, k=1.0, exponent=1)
    assert linear.item() == pytest.approx(-2.0 * frac, rel=1e-5)
    # An odd exponent keeps the sign: mirroring a flat mesh reverses every normal -> +λ·k^e.
    flat, grid = flat_grid()
    mirrored = flat * torch.tensor([-1.0, 1.0, 1.0])
    assert normal_term(mirrored, flat, grid).item() == pytest.approx(27000.0, rel=1e-5)
    linear = normal_term(mirrored, flat, grid, lam=2.0, k=1.0, exponent=1)
    assert linear.item() == pytest.approx(2.0)
    assert normal_term(mirrored, flat, grid, exponent=2).item() == pytest.approx(-9000.0)
    assert normal_cosine(v, v, faces).shape == v.shape[:2]


@pytest.mark.parametrize(
    ("lam", "k", "exponent"), [(1.0, 1.0, 1), (1000.0, 3.0, 3)], ids=["normals", "normals_exp"]
)
def test_normal_term_gradient_turns_face_to_target(lam, k, exponent):
    target = TRI.clone()  # normal +z
    tilt = math.radians(60)
    rot = torch.tensor(
        [[1, 0, 0], [0, math.cos(tilt), -math.sin(tilt)], [0, math.sin(tilt), math.cos(tilt)]]
    )
    pred = (TRI @ rot.T).requires_grad_(True)  # normal tilted 60° about x
    cos = [normal_cosine(pred, target, FACE).mean().item()]
    assert cos[0] == pytest.approx(0.5, abs=1e-5)
    # Normalized steps: the term's scale (λ·k^e) differs by 4 orders between the variants.
    for _ in range(200):
        loss = normal_term(pred, target, FACE, lam=lam, k=k, exponent=exponent)
        (grad,) = torch.autograd.grad(loss, pred)
        with torch.no_grad():
            pred -= 0.01 * grad / grad.norm()
        cos.append(normal_cosine(pred, target, FACE).mean().item())
        if cos[-1] > 0.9999:
            break
    assert all(b >= a - 1e-6 for a, b in zip(cos, cos[1:], strict=False)), "not monotonic"
    assert cos[-1] > 0.9999


def test_normal_term_module_and_errors():
    v, faces = mesh()
    assert NormalTerm(faces)(v, v).item() == pytest.approx(normal_term(v, v, faces).item())
    assert NormalTerm()(v, v, faces).item() == pytest.approx(normal_term(v, v, faces).item())
    with pytest.raises(ValueError, match="positive integer"):
        normal_term(v, v, faces, exponent=1.5)
    with pytest.raises(ValueError, match="no faces"):
        NormalTerm()(v, v)
    with pytest.raises(ValueError, match="differ in shape"):
        normal_term(v, v[:, :-1], faces)


# ---- CompositeLoss -----------------------------------------------------------------------


def test_composite_eq3_is_mse_plus_normal_term():
    v, faces = mesh()
    pred = (v + 0.1 * torch.randn_like(v)).requires_grad_(True)
    loss = CompositeLoss({"mse": VertexMSE(), "normals": (NormalTerm(lam=1000, k=3), 1.0)})
    total, parts = loss(pred_vertices=pred, target_vertices=v, faces=faces)
    assert set(parts) == {"mse", "normals"}
    assert torch.allclose(total, vertex_mse(pred, v) + normal_term(pred, v, faces))
    total.backward()
    assert torch.isfinite(pred.grad).all() and pred.grad.abs().sum() > 0


def test_composite_weights_mappings_and_input_override():
    w = torch.tensor([0.5, 0.3, 0.2])
    a, b = torch.rand(4, 3), torch.rand(4, 3)
    loss = CompositeLoss(
        {
            "pca": {"module": WeightedPCAL1(), "weight": 2.0},
            "coeff_mse": {"module": VertexMSE(), "weight": 0.5,
                          "inputs": {"pred": "pv", "target": "tv"}},
        }
    )  # fmt: skip
    pv, tv = torch.rand(4, 5, 3), torch.rand(4, 5, 3)
    batch = {"pred_coeffs": a, "target_coeffs": b, "pca_weights": w, "pv": pv, "tv": tv}
    total, parts = loss(batch)
    expected = 2.0 * weighted_pca_l1(a, b, w) + 0.5 * vertex_mse(pv, tv)
    assert torch.allclose(total, expected)
    assert torch.allclose(parts["pca"], weighted_pca_l1(a, b, w))  # unweighted
    assert loss.required_keys == {"pred_coeffs", "target_coeffs", "pv", "tv"}


def test_composite_errors():
    loss = CompositeLoss({"mse": VertexMSE()})
    with pytest.raises(ValueError, match="needs 'target_vertices'"):
        loss(pred_vertices=torch.zeros(1, 3, 3))
    with pytest.raises(ValueError):
        CompositeLoss({})
    with pytest.raises(ValueError, match="not an nn.Module"):
        CompositeLoss({"x": ("mse", 1.0)})
    with pytest.raises(ValueError, match="has no input"):
        CompositeLoss({"x": {"module": VertexMSE(), "inputs": {"faces": "f"}}})


def test_composite_from_hydra_config():
    """The loss is built from a config by ``_target_``, as conf/loss/*.yaml will do."""
    from hydra.utils import instantiate
    from omegaconf import OmegaConf

    cfg = OmegaConf.create(
        {
            "_target_": "garmentnet.losses.CompositeLoss",
            "terms": {
                "mse": {"module": {"_target_": "garmentnet.losses.VertexMSE"}, "weight": 1.0},
                "normals_exp": {
                    "module": {"_target_": "garmentnet.losses.NormalTerm", "lam": 1000.0,
                               "k": 3.0, "exponent": 3},
                    "weight": 1.0,
                },
            },
        }
    )  # fmt: skip
    loss = instantiate(cfg)
    assert isinstance(loss.terms["normals_exp"], NormalTerm)
    v, faces = mesh()
    total, _ = loss(pred_vertices=v, target_vertices=v, faces=faces)
    assert torch.allclose(total, normal_term(v, v, faces))
