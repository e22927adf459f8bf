"""DeepGarment's losses (Eq. 1–3), each as a function and an ``nn.Module``, and their sum.

Pure torch: no files, configs or Hydra. See :mod:`garmentnet.losses.compose` for the batch
keys each module reads.
"""

from __future__ import annotations

from .compose import CompositeLoss
from .normals import NormalTerm, normal_cosine, normal_term
from .pca import WeightedPCAL1, weighted_pca_l1
from .vertex import VertexMSE, vertex_mse

__all__ = [
    "CompositeLoss",
    "NormalTerm",
    "VertexMSE",
    "WeightedPCAL1",
    "normal_cosine",
    "normal_term",
    "vertex_mse",
    "weighted_pca_l1",
]
