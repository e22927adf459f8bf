"""PCA fitted by streaming randomized SVD: round trip error = discarded variance."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from garmentnet.data.pca import PCA, fit_pca


def low_rank(n=60, d=300, rank=12, seed=0):
    rng = np.random.default_rng(seed)
    u = rng.normal(size=(n, rank)) * np.geomspace(10, 0.1, rank)
    return (
        u @ rng.normal(size=(rank, d)) + rng.normal(size=d) + 0.01 * rng.normal(size=(n, d))
    ).astype(np.float64)


def reconstruction_mse(pca: PCA, x: np.ndarray) -> float:
    xt = torch.from_numpy(x).float()
    return float((pca.decode(pca.encode(xt)) - xt).square().sum(1).mean())


def test_full_rank_round_trip_is_exact():
    x = low_rank()
    pca = fit_pca(x, n_components=len(x) - 1)  # l = n_train - 1: spans the centered data
    assert pca.n_components == len(x) - 1
    assert reconstruction_mse(pca, x) < 1e-8 * np.square(x - x.mean(0)).sum(1).mean()
    torch.testing.assert_close(
        pca.explained_variance_ratio.sum(), torch.tensor(1.0), atol=1e-5, rtol=0
    )


@pytest.mark.parametrize("k", [3, 8, 12])  # up to the signal rank (the tail is flat noise)
def test_truncated_error_equals_discarded_variance(k):
    x = low_rank()
    n = len(x)
    pca = fit_pca(x, n_components=k, oversample=10, power_iters=3)
    centered = x - x.mean(0)
    s = np.linalg.svd(centered, compute_uv=False)
    discarded = float((s[k:] ** 2).sum() / n)  # mean squared residual per sample
    assert reconstruction_mse(pca, x) == pytest.approx(discarded, rel=1e-3, abs=1e-6)
    # variances and ratios match the exact SVD
    np.testing.assert_allclose(pca.explained_variance.numpy(), s[:k] ** 2 / (n - 1), rtol=1e-3)
    np.testing.assert_allclose(
        pca.explained_variance_ratio.numpy(), s[:k] ** 2 / (s**2).sum(), rtol=1e-3
    )
    # rows orthonormal
    c = pca.components.double()
    torch.testing.assert_close(c @ c.T, torch.eye(k, dtype=torch.float64), atol=1e-5, rtol=0)


def test_streamed_blocks_equal_in_memory():
    x = low_rank()
    a = fit_pca(x, n_components=5, seed=3)
    b = fit_pca(lambda: (x[i : i + 7] for i in range(0, len(x), 7)), n_components=5, seed=3)
    torch.testing.assert_close(a.components, b.components, atol=1e-5, rtol=0)
    torch.testing.assert_close(a.mean, b.mean)


def test_components_capped_at_training_samples():
    x = low_rank(n=10)
    # N centred samples span N - 1 directions: the N-th axis would be noise
    assert fit_pca(x, n_components=1000).n_components == 9


def test_round_trip_on_the_tiny_training_split(tiny_dataset):
    from garmentnet.data.datamodule import GarmentDataModule

    dm = GarmentDataModule(tiny_dataset, batch_size=4, val="test")
    dm.setup("fit")
    norm, pca = dm.fit_targets(space="pca", n_components=1000)
    n_train = len(dm.indices["train"])
    assert pca.n_components == n_train - 1  # l = 1000 capped at the centred samples' rank
    # the training set is reconstructed exactly (l >= rank of the centered training data)
    train = dm.datasets["train"]
    off = torch.from_numpy(np.concatenate(list(train.offsets_blocks())))
    z = norm.normalize(off)
    rec = norm.denormalize(pca.decode(pca.encode(z)))
    assert float((rec - off).abs().max()) < 1e-4  # metres
    # with fewer components the error is the discarded variance (in normalized units)
    small = dm.fit_targets(space="pca", n_components=3)[1]
    zs = z.double()
    s = torch.linalg.svdvals(zs - zs.mean(0))
    err = float((small.decode(small.encode(z)) - z).double().square().sum(1).mean())
    assert err == pytest.approx(float((s[3:] ** 2).sum()) / len(z), rel=1e-2)


def test_no_axes_past_the_data_rank():
    """Three renders of one frame share its target: 3 × 50 rows, centred, span 49 directions,
    not the 140 asked for (the rest would be noise directions of variance ~0)."""
    rng = np.random.default_rng(0)
    base = rng.normal(size=(50, 300)) * np.logspace(0, -3, 50)[:, None]
    pca = fit_pca(np.concatenate([base] * 3), 140)
    assert pca.n_components == 49 and pca.components.shape == (49, 300)  # centred: 50 - 1
    assert pca.explained_variance.min() > 1e-8
    assert np.allclose(pca.explained_variance_ratio.sum().item(), 1.0, atol=1e-4)
