"""Baselines a trained row must beat to have read its image: input-blind and nearest neighbour.

- **blind**: the training mean of the row's own target (normalized offsets 0, denormalized), added
  to each test sample's anchor: the mean garment for GfG, the mean offset on the test frame's own
  body for GfB. It ignores the image entirely; it is smooth, so its NCS is high too.
- **k-NN**: the mean offsets of the ``k`` training samples whose fed images (the row's views and
  input, as raw pixels) are closest in Euclidean distance, added to the test sample's anchor;
  ``k`` is chosen on the validation split from :data:`KS`. It reads the image without learning.

Both work on arrays (no model, no files): :func:`knn_offsets` takes ``(N, D)`` image vectors and
``(N, n, 3)`` offsets. Distances are brute force in blocks (``torch.cdist``): at the project's
sizes (10³-10⁵ training images of 12 288 pixels) that is seconds, and exact.
"""

from __future__ import annotations

import numpy as np
import torch

__all__ = ["KS", "choose_k", "flat_images", "knn_offsets"]

KS = (1, 3, 5, 10, 20)


def flat_images(images: np.ndarray) -> torch.Tensor:
    """``(N, ...)`` uint8 images -> ``(N, D)`` float32 in [0, 1] (the k-NN's feature)."""
    x = torch.from_numpy(np.ascontiguousarray(images)).reshape(len(images), -1)
    return x.float().div_(255.0)


def _neighbours(train: torch.Tensor, query: torch.Tensor, k: int, block: int = 512) -> torch.Tensor:
    """``(Q, k)`` indices of the ``k`` nearest training rows of each query row."""
    out = []
    for start in range(0, len(query), block):
        d = torch.cdist(query[start : start + block], train)
        out.append(d.topk(min(k, len(train)), dim=1, largest=False).indices)
    return torch.cat(out)


def knn_offsets(
    train_x: torch.Tensor, train_offsets: np.ndarray, query_x: torch.Tensor, k: int
) -> np.ndarray:
    """Mean offsets ``(Q, n, 3)`` of each query's ``k`` nearest training images.

    Args:
        train_x: (N, D) training image vectors (:func:`flat_images`).
        train_offsets: (N, n, 3) the training samples' targets (vertices − anchor).
        query_x: (Q, D) image vectors to predict.
    """
    if train_x.ndim != 2 or query_x.ndim != 2 or train_x.shape[1] != query_x.shape[1]:
        raise ValueError(
            f"knn: image vectors (N, D) and (Q, D), got {train_x.shape}, {query_x.shape}"
        )
    if len(train_offsets) != len(train_x):
        raise ValueError(f"knn: {len(train_x)} training images but {len(train_offsets)} targets")
    idx = _neighbours(train_x, query_x, k).numpy()
    return np.asarray(train_offsets)[idx].mean(axis=1)


def choose_k(
    train_x: torch.Tensor,
    train_offsets: np.ndarray,
    val_x: torch.Tensor,
    val_offsets: np.ndarray,
    ks: tuple[int, ...] = KS,
) -> tuple[int, dict[int, float]]:
    """The ``k`` of :data:`KS` with the lowest validation vertex MSE; (k, {k: MSE in mm²})."""
    idx = _neighbours(train_x, val_x, max(ks)).numpy()  # sorted nearest first
    offsets = np.asarray(train_offsets)
    scores = {}
    for k in ks:
        pred = offsets[idx[:, :k]].mean(axis=1)
        scores[k] = float((np.square(pred - val_offsets).sum(-1).mean(-1) * 1e6).mean())
    return min(scores, key=scores.get), scores
