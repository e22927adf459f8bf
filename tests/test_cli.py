"""What the entry points share: the device choice (auto, cpu, cuda) and its one-line errors."""

from __future__ import annotations

import pytest
import torch

from garmentnet.cli import torch_device
from garmentnet.errors import UserError


def test_auto_is_cuda_only_where_there_is_one():
    assert torch_device("auto") == ("cuda" if torch.cuda.is_available() else "cpu")
    assert torch_device("cpu") == "cpu"


@pytest.mark.skipif(torch.cuda.is_available(), reason="this machine has CUDA")
def test_cuda_without_a_gpu_is_one_line():
    with pytest.raises(UserError, match="device=cuda: no CUDA device available"):
        torch_device("cuda")


def test_bad_names_and_thread_counts():
    with pytest.raises(UserError, match="choose auto, cpu or cuda"):
        torch_device("tpu")
    for bad in (0, -1, True, 1.5):
        with pytest.raises(UserError, match="a positive integer"):
            torch_device("cpu", bad)
    before = torch.get_num_threads()
    try:
        assert torch_device("cpu", 1) == "cpu" and torch.get_num_threads() == 1
    finally:
        torch.set_num_threads(before)
