"""The human parser network: shapes, a backward pass that reaches every parameter, no NaN."""

from __future__ import annotations

import pytest
import torch

from garmentnet.segment.ccp import PARSER_CLASSES
from garmentnet.segment.parser_net import INPUT_SIZE, HumanParser


@pytest.mark.parametrize("size", [INPUT_SIZE, (64, 96)])
def test_forward_backward_every_parameter(size):
    torch.manual_seed(0)
    net = HumanParser()
    logits = net(torch.rand(2, 3, *size))
    assert logits.shape == (2, len(PARSER_CLASSES), *size)
    assert torch.isfinite(logits).all()
    labels = torch.randint(0, len(PARSER_CLASSES), (2, *size))
    torch.nn.functional.cross_entropy(logits, labels).backward()
    for name, p in net.named_parameters():
        assert p.grad is not None and torch.isfinite(p.grad).all(), name
        assert p.grad.abs().sum() > 0, f"{name} gets no gradient"


def test_small_enough_to_ship():
    n = sum(p.numel() for p in HumanParser().parameters())
    assert n * 2 < 1_000_000, "the float16 weights must stay under 1 MB"


def test_bad_shape():
    with pytest.raises(ValueError, match=r"\(B, 3, H, W\)"):
        HumanParser()(torch.rand(3, 64, 64))
