"""Fire module: the building block of SqueezeNet (Iandola et al., 2016).

A Fire module squeezes the channels with a 1×1 convolution, then expands them again with
parallel 1×1 and 3×3 convolutions whose outputs are concatenated. ReLU follows every
convolution. The 3×3 branch is padded so that both branches keep the spatial size.

    x (B, C_in, H, W) -> squeeze 1×1 (s) -> [expand 1×1 (e1) ‖ expand 3×3 (e3)]
                      -> (B, e1 + e3, H, W)
"""

from __future__ import annotations

import torch
from torch import nn

__all__ = ["Fire"]


class Fire(nn.Module):
    """SqueezeNet Fire module.

    Args:
        in_channels: channels of the input feature map.
        squeeze: channels after the 1×1 squeeze convolution.
        expand1x1: output channels of the 1×1 expand branch.
        expand3x3: output channels of the 3×3 expand branch.

    Shape:
        x: ``(B, in_channels, H, W)`` -> ``(B, expand1x1 + expand3x3, H, W)``.
    """

    def __init__(self, in_channels: int, squeeze: int, expand1x1: int, expand3x3: int) -> None:
        super().__init__()
        self.in_channels = in_channels
        self.out_channels = expand1x1 + expand3x3
        self.squeeze = nn.Conv2d(in_channels, squeeze, kernel_size=1)
        self.expand1x1 = nn.Conv2d(squeeze, expand1x1, kernel_size=1)
        self.expand3x3 = nn.Conv2d(squeeze, expand3x3, kernel_size=3, padding=1)
        self.act = nn.ReLU(inplace=True)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = self.act(self.squeeze(x))
        return torch.cat([self.act(self.expand1x1(x)), self.act(self.expand3x3(x))], dim=1)

    def extra_repr(self) -> str:
        return (
            f"{self.in_channels} -> {self.squeeze.out_channels} -> "
            f"{self.expand1x1.out_channels}+{self.expand3x3.out_channels}"
        )
