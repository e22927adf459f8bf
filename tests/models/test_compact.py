"""The compact ``lowrank`` head: size at the T-shirt's resolution, PCA initialisation (the
decoder reproduces the PCA reconstruction), the init hook, and weights_only checkpoints."""

from __future__ import annotations

import io

import pytest
import torch

from garmentnet.data.pca import fit_pca
from garmentnet.models import (
    MODELS,
    LateFusionRegressor,
    LowRankHead,
    SqueezeNetRegressor,
    count_parameters,
    size_mb,
)

N_TSHIRT = 6436


def test_tshirt_size_is_a_tenth_of_the_paper():
    with torch.device("meta"):
        compact = SqueezeNetRegressor(3 * N_TSHIRT, head="lowrank", rank=512)
        flatten = SqueezeNetRegressor(3 * N_TSHIRT, head="flatten")
    assert size_mb(compact) <= 66.0
    assert size_mb(compact) < size_mb(flatten) / 10
    assert count_parameters(compact) < 12e6


def test_decoder_starts_at_the_pca_reconstruction():
    torch.manual_seed(0)
    d, k = 60, 8
    data = torch.randn(40, 5) @ torch.randn(5, d) + 0.1 * torch.randn(40, d) + 2.0
    pca = fit_pca(data.numpy(), 10)
    head = LowRankHead(32, d, rank=k, reduce=4, decoder_lr_scale=0.1)
    assert head.init_from_pca(pca.components, pca.mean, pca.explained_variance)
    assert bool(head.pca_initialized)
    # a code c decodes to mean + sum_i c_i sqrt(var_i) v_i: the PCA reconstruction
    coeffs = pca.encode(data)[:, :k]
    code = coeffs / pca.explained_variance[:k].sqrt()
    torch.testing.assert_close(
        head.decode(code),
        pca.decode(torch.nn.functional.pad(coeffs, (0, pca.n_components - k))),
        atol=1e-4,
        rtol=1e-4,
    )
    # a basis of another dimension (space=pca outputs) is refused, nothing changes
    assert not LowRankHead(32, d + 1, rank=k).init_from_pca(pca.components, pca.mean)


@pytest.mark.parametrize("name", sorted(MODELS))
def test_every_registered_model_takes_the_hook(name):
    views = 1 if name == "squeezenet" else 2
    model = MODELS[name](30, head="lowrank", rank=6)
    assert model.pca_init_rank == 6
    comps = torch.linalg.qr(torch.randn(30, 4))[0].T  # (4, 30) orthonormal rows
    assert model.init_from_pca(comps, torch.zeros(30), torch.ones(4))
    assert model.pca_init_rank == 0
    y = model(torch.rand(2, views, 3, 64, 64))
    assert y.shape == (2, 30)
    assert MODELS[name](30, head="pooled").pca_init_rank == 0
    assert not MODELS[name](30, head="pooled").init_from_pca(comps, torch.zeros(30))


def test_init_flag_survives_weights_only_state_dict():
    model = SqueezeNetRegressor(30, head="lowrank", rank=6)
    model.init_from_pca(torch.eye(30)[:4], torch.zeros(30))
    buf = io.BytesIO()
    torch.save(model.state_dict(), buf)
    buf.seek(0)
    fresh = SqueezeNetRegressor(30, head="lowrank", rank=6)
    fresh.load_state_dict(torch.load(buf, weights_only=True), strict=True)
    assert fresh.pca_init_rank == 0
    torch.testing.assert_close(fresh.head.decoder_weight, model.head.decoder_weight)


def test_vmap_towers_match_the_loop():
    torch.manual_seed(0)
    model = LateFusionRegressor(7, head="pooled", towers="vmap").eval()
    x = torch.rand(3, 2, 3, 64, 64, requires_grad=True)
    y_vmap = model(x)
    model.tower_mode = "loop"
    y_loop = model(x)
    torch.testing.assert_close(y_vmap, y_loop, atol=1e-5, rtol=1e-5)
    model.tower_mode = "vmap"
    model(x).sum().backward()
    assert all(p.grad is not None and p.grad.abs().sum() > 0 for p in model.towers[1].parameters())
    with pytest.raises(ValueError, match="towers"):
        LateFusionRegressor(7, towers="grouped")
