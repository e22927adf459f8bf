"""The parser's training helpers: weights saved at any width load back as they were."""

from __future__ import annotations

import pytest
import torch

from garmentnet.segment.parser_net import INPUT_SIZE, WIDTHS, HumanParser
from garmentnet.segment.parser_train import init_parser, predict_batches, save_parser
from garmentnet.segment.person import load_parser

WIDE = (24, 32, 48, 80, 128)


def test_a_wider_parser_saves_and_loads_with_its_widths(tmp_path):
    torch.manual_seed(0)
    net = init_parser(None, widths=WIDE).eval()
    assert net.widths == WIDE
    path = tmp_path / "wide.pt"
    save_parser(net, path, meta={"epoch": 1})
    payload = torch.load(path, map_location="cpu", weights_only=True)
    assert payload["widths"] == list(WIDE)
    assert all(v.dtype != torch.float32 for v in payload["state_dict"].values())  # float16
    loaded = load_parser(path)
    assert loaded.widths == WIDE and loaded.input_size == INPUT_SIZE
    x = torch.rand(1, 3, 64, 96)
    with torch.no_grad():  # float16 storage: close, not equal
        assert torch.allclose(loaded(x), net.half().float()(x), atol=1e-2)


def test_a_payload_without_widths_is_the_shipped_size():
    payload = {"state_dict": HumanParser().state_dict(), "pose_channels": 0}
    assert HumanParser.from_payload(payload).widths == WIDTHS


def test_warm_start_keeps_its_own_widths(tmp_path):
    path = tmp_path / "p.pt"
    save_parser(init_parser(None, widths=WIDE), path, meta={})
    assert init_parser(str(path)).widths == WIDE
    with pytest.raises(ValueError, match="a parser of widths"):
        init_parser(str(path), widths=WIDTHS)


def test_predict_batches_gives_class_ids_on_the_cpu():
    net = HumanParser()
    ids = predict_batches(net, torch.rand(3, 3, 80, 50), batch=2)
    assert ids.shape == (3, *INPUT_SIZE) and ids.device.type == "cpu"
    assert ids.dtype == torch.long and int(ids.max()) < net.head[-1].out_channels
