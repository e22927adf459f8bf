"""Every registered model × head × fusion mode: shape, backward, gradients; paper sizes."""

from __future__ import annotations

import pytest
import torch

from garmentnet.models import (
    HEADS,
    MODELS,
    ChannelConcatRegressor,
    LateFusionRegressor,
    SqueezeNetRegressor,
    SqueezeNetTrunk,
    count_parameters,
    size_mb,
)

OUT = 7  # small out_dim: the trunk is what is under test, not a 160 M-parameter dense layer
N_TSHIRT = 6436  # vertices of the newton unisex shirt (the paper's resolution)

# (registry name, constructor kwargs, views fed)
VARIANTS = [
    pytest.param("squeezenet", {}, 1, id="squeezenet-rgb"),
    pytest.param("squeezenet", {"in_channels": 1}, 1, id="squeezenet-silhouette"),
    pytest.param("late_fusion", {"pooling": "max"}, 2, id="late_fusion-max"),
    pytest.param("late_fusion", {"pooling": "concat"}, 2, id="late_fusion-concat"),
    pytest.param("late_fusion", {"shared_towers": True}, 2, id="late_fusion-max-shared"),
    pytest.param("channel_concat", {"views": 2}, 2, id="channel_concat"),
]


def test_registry_names():
    assert set(MODELS) == {"squeezenet", "late_fusion", "channel_concat"}
    assert {v.values[0] for v in VARIANTS} == set(MODELS)


@pytest.mark.parametrize("head", HEADS)
@pytest.mark.parametrize(("name", "kwargs", "views"), VARIANTS)
def test_forward_backward(name, kwargs, views, head):
    torch.manual_seed(0)
    model = MODELS[name](OUT, head=head, **kwargs).train()
    channels = kwargs.get("in_channels", 3)
    x = torch.rand(2, views, channels, 64, 64)
    y = model(x)
    assert y.shape == (2, OUT)
    assert torch.isfinite(y).all()
    y.square().mean().backward()
    for pname, p in model.named_parameters():
        assert p.grad is not None, f"{pname} got no gradient"
        assert torch.isfinite(p.grad).all(), f"{pname} has a non-finite gradient"
        assert p.grad.abs().sum() > 0, f"{pname} has an all-zero gradient"


def test_conv_output_is_512x4x4():
    trunk = SqueezeNetTrunk()
    assert trunk(torch.rand(1, 3, 64, 64)).shape == (1, 512, 4, 4)


def test_late_fusion_feature_shapes():
    x = torch.rand(1, 2, 3, 64, 64)
    assert LateFusionRegressor(OUT, pooling="max").forward_features(x).shape == (1, 512, 4, 4)
    assert LateFusionRegressor(OUT, pooling="concat").forward_features(x).shape == (1, 1024, 4, 4)


def test_towers_separate_or_shared():
    separate = LateFusionRegressor(OUT, head="pooled")
    shared = LateFusionRegressor(OUT, head="pooled", shared_towers=True)
    trunk = count_parameters(SqueezeNetTrunk())
    assert len(separate.towers) == 2 and len(shared.towers) == 1
    assert count_parameters(separate) - count_parameters(shared) == trunk


def test_max_pooling_is_elementwise_max_of_towers():
    model = LateFusionRegressor(OUT, pooling="max", head="pooled").eval()
    x = torch.rand(2, 2, 3, 64, 64)
    with torch.no_grad():
        expected = torch.maximum(model.towers[0](x[:, 0]), model.towers[1](x[:, 1]))
        assert torch.equal(model.forward_features(x), expected)


def test_eval_is_deterministic_train_uses_dropout():
    torch.manual_seed(0)
    model = SqueezeNetRegressor(OUT, head="pooled", dropout=0.5)
    x = torch.rand(2, 1, 3, 64, 64)
    with torch.no_grad():
        model.eval()
        assert torch.equal(model(x), model(x))
        model.train()
        assert not torch.equal(model(x), model(x))


@pytest.mark.parametrize(
    ("model", "shape", "match"),
    [
        (SqueezeNetRegressor(OUT, head="pooled"), (2, 2, 3, 64, 64), r"\(B, 1, 3, 64, 64\)"),
        (SqueezeNetRegressor(OUT, head="pooled"), (2, 3, 64, 64), r"\(B, 1, 3, 64, 64\)"),
        (SqueezeNetRegressor(OUT, head="pooled"), (2, 1, 3, 32, 32), "64"),
        (LateFusionRegressor(OUT, head="pooled"), (2, 1, 3, 64, 64), r"\(B, 2, 3"),
        (ChannelConcatRegressor(OUT, head="pooled"), (2, 3, 3, 64, 64), r"\(B, 2, 3"),
    ],
)
def test_bad_input_shape_raises(model, shape, match):
    with pytest.raises(ValueError, match=match):
        model(torch.rand(*shape))


def test_uint8_images_rejected():
    with pytest.raises(ValueError, match="float"):
        SqueezeNetRegressor(OUT)(torch.zeros(1, 1, 3, 64, 64, dtype=torch.uint8))


@pytest.mark.parametrize(
    "kwargs", [{"head": "conv"}, {"dropout": 1.0}], ids=["bad-head", "bad-dropout"]
)
def test_bad_arguments_raise(kwargs):
    with pytest.raises(ValueError):
        SqueezeNetRegressor(OUT, **kwargs)
    with pytest.raises(ValueError, match="pooling"):
        LateFusionRegressor(OUT, pooling="mean")


@pytest.mark.parametrize(
    ("out_dim", "paper_mb"), [(3 * N_TSHIRT, 660.0), (1000, 42.0)], ids=["full", "pca"]
)
def test_flatten_head_matches_paper_size(out_dim, paper_mb):
    # On the meta device nothing is allocated, so the 159 M-parameter model costs nothing.
    with torch.device("meta"):
        model = SqueezeNetRegressor(out_dim, head="flatten")
    trunk = count_parameters(SqueezeNetTrunk())
    assert count_parameters(model) == trunk + 512 * 4 * 4 * out_dim + out_dim
    assert size_mb(model) == pytest.approx(paper_mb, rel=0.15)


def test_full_size_model_allocates_and_runs():
    """The real 159 M-parameter (≈ 0.64 GB) model, built once: parameter count and a forward."""
    model = SqueezeNetRegressor(3 * N_TSHIRT, head="flatten").eval()
    assert count_parameters(model) == pytest.approx(159.2e6, rel=0.01)
    assert size_mb(model) == pytest.approx(636.7, abs=0.5)  # decimal MB (1e6 bytes)
    with torch.no_grad():
        assert model(torch.rand(1, 1, 3, 64, 64)).shape == (1, 3 * N_TSHIRT)


def test_pooled_head_is_compact():
    with torch.device("meta"):
        flat = SqueezeNetRegressor(3 * N_TSHIRT, head="flatten")
        pooled = SqueezeNetRegressor(3 * N_TSHIRT, head="pooled")
    assert size_mb(pooled) < size_mb(flat) / 10
