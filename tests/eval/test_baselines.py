"""The k-NN baseline: neighbours in raw pixels, k chosen on validation."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from garmentnet.eval.baselines import KS, choose_k, flat_images, knn_offsets


def test_one_nearest_neighbour_returns_its_target():
    rng = np.random.default_rng(0)
    images = rng.integers(0, 255, (6, 1, 8, 8, 3), dtype=np.uint8)
    offsets = rng.normal(size=(6, 5, 3)).astype(np.float32)
    x = flat_images(images)
    assert x.shape == (6, 192) and float(x.max()) <= 1.0
    np.testing.assert_allclose(knn_offsets(x, offsets, x[[4, 1]], k=1), offsets[[4, 1]])
    mean3 = knn_offsets(x, offsets, x[:1], k=3)
    assert mean3.shape == (1, 5, 3)


def test_k_is_chosen_on_validation():
    # two clusters of images with different targets: one neighbour is right, twenty mix them
    rng = np.random.default_rng(1)
    a, b = rng.normal(0.2, 0.01, (12, 50)), rng.normal(0.8, 0.01, (12, 50))
    train_x = torch.from_numpy(np.concatenate([a[:10], b[:10]])).float()
    val_x = torch.from_numpy(np.concatenate([a[10:], b[10:]])).float()
    target = np.zeros((20, 4, 3), np.float32)
    target[10:] = 0.1  # 10 cm apart
    val_target = np.zeros((4, 4, 3), np.float32)
    val_target[2:] = 0.1
    k, scores = choose_k(train_x, target, val_x, val_target)
    assert set(scores) == set(KS) and scores[k] == min(scores.values())
    assert scores[1] == pytest.approx(0.0, abs=1e-6) and scores[20] > 100  # mm²
    assert k <= 10


def test_mismatched_shapes_are_refused():
    x = torch.zeros(3, 4)
    with pytest.raises(ValueError, match="knn"):
        knn_offsets(x, np.zeros((2, 1, 3)), x, k=1)
    with pytest.raises(ValueError, match="knn"):
        knn_offsets(x, np.zeros((3, 1, 3)), torch.zeros(2, 5), k=1)
