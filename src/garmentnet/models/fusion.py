"""Multi-view regressors: late fusion after the last conv layer, and early channel concat.

DeepGarment's two-view model runs one SqueezeNet tower per view (front, back) and pools the
views after the last conv layer, before the dense head (Sec. 4, Tables 1–2):

- ``pooling="max"`` ("viewMaxPool"): elementwise max over views, ``(B, 512, 4, 4)``;
- ``pooling="concat"`` ("viewConcat"): channel concat, ``(B, 512·S, 4, 4)``.

Early fusion instead stacks the views' channels into one ``S·C``-channel image for a single
tower (the design notes' check: it does worse than one view).
"""

from __future__ import annotations

import torch
from torch import nn

from .squeezenet import SqueezeNetRegressor, SqueezeNetTrunk, check_images, make_head

__all__ = ["POOLINGS", "ChannelConcatRegressor", "LateFusionRegressor"]

POOLINGS = ("max", "concat")


class LateFusionRegressor(nn.Module):
    """One SqueezeNet tower per view, views pooled after the last conv layer, then the head.

    Args:
        out_dim: number of outputs.
        views: number of views S (front and back: 2).
        in_channels: channels per view.
        pooling: ``"max"`` (elementwise over views) or ``"concat"`` (along channels).
        head: ``"flatten"`` or ``"pooled"``, see :func:`~garmentnet.models.squeezenet.make_head`.
        dropout: dropout probability before the dense layer.
        shared_towers: one tower applied to every view instead of separate weights per view
            (the paper's two-view model has separate towers).

    Shape:
        x: ``(B, views, in_channels, 64, 64)`` float -> ``(B, out_dim)``.
    """

    def __init__(
        self,
        out_dim: int,
        *,
        views: int = 2,
        in_channels: int = 3,
        pooling: str = "max",
        head: str = "flatten",
        dropout: float = 0.5,
        shared_towers: bool = False,
    ) -> None:
        super().__init__()
        if pooling not in POOLINGS:
            raise ValueError(f"pooling must be one of {POOLINGS}, got {pooling!r}")
        if views < 1:
            raise ValueError(f"views must be positive, got {views}")
        self.out_dim = out_dim
        self.views = views
        self.in_channels = in_channels
        self.pooling = pooling
        self.head_kind = head
        self.shared_towers = shared_towers
        n_towers = 1 if shared_towers else views
        self.towers = nn.ModuleList(SqueezeNetTrunk(in_channels) for _ in range(n_towers))
        feat = self.towers[0].out_channels
        self.head = make_head(
            head, feat * views if pooling == "concat" else feat, out_dim, dropout=dropout
        )

    def forward_features(self, x: torch.Tensor) -> torch.Tensor:
        """``(B, S, C, 64, 64) -> (B, 512, 4, 4)`` (max) or ``(B, 512·S, 4, 4)`` (concat)."""
        check_images(x, views=self.views, channels=self.in_channels, name=type(self).__name__)
        if self.shared_towers:
            # Fold views into the batch: one pass through the shared tower.
            b, s = x.shape[:2]
            f = self.towers[0](x.flatten(0, 1))
            per_view = f.unflatten(0, (b, s)).unbind(1)
        else:
            per_view = [tower(x[:, i]) for i, tower in enumerate(self.towers)]
        if self.pooling == "max":
            return torch.stack(per_view, dim=0).amax(dim=0)
        return torch.cat(per_view, dim=1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(self.forward_features(x))


class ChannelConcatRegressor(SqueezeNetRegressor):
    """Early fusion: the S views' channels stacked into one image for a single tower.

    Args:
        out_dim: number of outputs.
        views: number of views S; the tower sees ``views·in_channels`` input channels.
        in_channels: channels per view.
        head, dropout: as for :class:`SqueezeNetRegressor`.

    Shape:
        x: ``(B, views, in_channels, 64, 64)`` float -> ``(B, out_dim)``.
    """

    def __init__(
        self,
        out_dim: int,
        *,
        views: int = 2,
        in_channels: int = 3,
        head: str = "flatten",
        dropout: float = 0.5,
    ) -> None:
        if views < 1:
            raise ValueError(f"views must be positive, got {views}")
        super().__init__(out_dim, in_channels=views * in_channels, head=head, dropout=dropout)
        self.views = views
        self.view_channels = in_channels

    def forward_features(self, x: torch.Tensor) -> torch.Tensor:
        """``(B, S, C, 64, 64) -> (B, 512, 4, 4)``."""
        check_images(x, views=self.views, channels=self.view_channels, name=type(self).__name__)
        return self.trunk(x.flatten(1, 2))
