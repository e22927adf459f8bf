"""Image -> garment regressors (pure torch; no files, configs or Hydra).

All models take images ``x (B, S, C, 64, 64)`` float in [0, 1] and return ``(B, out_dim)``.
``MODELS`` maps the registry name to the class (used by tests and configs).
"""

from __future__ import annotations

from torch import nn

from .compact import LowRankHead, PCAInitMixin
from .fire import Fire
from .fusion import POOLINGS, TOWER_MODES, ChannelConcatRegressor, LateFusionRegressor
from .squeezenet import (
    FEATURE_CHANNELS,
    FEATURE_SIZE,
    HEADS,
    IMAGE_SIZE,
    SqueezeNetRegressor,
    SqueezeNetTrunk,
    count_parameters,
    make_head,
    size_mb,
)

MODELS: dict[str, type[nn.Module]] = {
    "squeezenet": SqueezeNetRegressor,
    "late_fusion": LateFusionRegressor,
    "channel_concat": ChannelConcatRegressor,
}

__all__ = [
    "FEATURE_CHANNELS",
    "FEATURE_SIZE",
    "HEADS",
    "IMAGE_SIZE",
    "MODELS",
    "POOLINGS",
    "TOWER_MODES",
    "ChannelConcatRegressor",
    "Fire",
    "LateFusionRegressor",
    "LowRankHead",
    "PCAInitMixin",
    "SqueezeNetRegressor",
    "SqueezeNetTrunk",
    "count_parameters",
    "make_head",
    "size_mb",
]
