"""PCA of garment targets, fitted on the training split only (DeepGarment's PCA space, Eq. 2).

:func:`fit_pca` is a *streaming* randomized SVD (Halko, Martinsson & Tropp 2011, Alg. 4.4 with
power iterations): it only touches the data through passes over row blocks, so the paper's
100k samples × 19308 coordinates (7.7 GB as float32) never has to sit in memory; what it keeps
is ``N × (l + oversample)`` and ``D × (l + oversample)`` (≈ 0.4 GB and 0.08 GB at paper scale).
When ``l + oversample`` reaches the rank bound ``min(N, D)`` the result is exact.

:class:`PCA` holds the basis as torch buffers — ``mean (D,)``, ``components (l, D)`` (rows are
orthonormal principal axes), ``explained_variance (l,)`` and ``explained_variance_ratio (l,)``
(the weights of Eq. 2) — so it travels inside a checkpoint. ``l`` is capped at the number of
training samples.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterable, Iterator

import numpy as np
import torch
from torch import nn

log = logging.getLogger(__name__)

__all__ = ["PCA", "fit_pca"]

Blocks = Callable[[], Iterable[np.ndarray | torch.Tensor]]


class PCA(nn.Module):
    """A fitted PCA basis: ``encode (B, D) -> (B, l)``, ``decode (B, l) -> (B, D)``."""

    def __init__(self, dim: int, n_components: int) -> None:
        super().__init__()
        self.dim = int(dim)
        self.n_components = int(n_components)
        self.register_buffer("mean", torch.zeros(self.dim))
        self.register_buffer("components", torch.zeros(self.n_components, self.dim))
        self.register_buffer("explained_variance", torch.zeros(self.n_components))
        self.register_buffer("explained_variance_ratio", torch.zeros(self.n_components))

    def encode(self, x: torch.Tensor) -> torch.Tensor:
        return (x.reshape(x.shape[0], -1) - self.mean) @ self.components.T

    def decode(self, coeffs: torch.Tensor) -> torch.Tensor:
        return coeffs @ self.components + self.mean

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.encode(x)

    def extra_repr(self) -> str:
        return f"dim={self.dim}, n_components={self.n_components}"


def _as_blocks(data) -> Blocks:
    if callable(data):
        return data
    array = data

    def blocks() -> Iterator[np.ndarray]:
        step = 4096
        for start in range(0, len(array), step):
            yield np.asarray(array[start : start + step])

    return blocks


def _range_projection(centered, dim: int, k: int, power_iters: int, gen, dtype):
    """Halko et al.'s randomized range finder over streamed centred blocks: ``B = Qᵀ X`` (k, D)
    for an orthonormal basis Q of the range of ``X Ω`` (after ``power_iters`` subspace
    iterations), and the total sum of squares of X."""
    # pass 2: Y = (X - mu) Omega, and the total variance
    omega = torch.randn(dim, k, generator=gen, dtype=torch.float64).to(dtype)
    rows, total_ss = [], 0.0
    for block in centered():
        rows.append(block @ omega)
        total_ss += float(block.double().square().sum())
    y = torch.cat(rows)
    for _ in range(power_iters):
        q, _ = torch.linalg.qr(y)
        z = torch.zeros(dim, k, dtype=dtype)
        start = 0
        for block in centered():
            z += block.T @ q[start : start + len(block)]
            start += len(block)
        qz, _ = torch.linalg.qr(z)
        rows = [block @ qz for block in centered()]
        y = torch.cat(rows)
    q, _ = torch.linalg.qr(y)  # (N, k) orthonormal basis of the range
    b = torch.zeros(k, dim, dtype=dtype)
    start = 0
    for block in centered():
        b += q[start : start + len(block)].T @ block
        start += len(block)
    return b, total_ss


def fit_pca(
    data,
    n_components: int = 1000,
    *,
    oversample: int = 10,
    power_iters: int = 2,
    seed: int = 0,
    dtype: torch.dtype | None = None,
) -> PCA:
    """Fit a PCA basis by streaming randomized SVD.

    Args:
        data: an ``(N, D)`` array-like (sliced in row blocks) or a zero-argument callable that
            returns a fresh iterable of ``(b, D)`` blocks each time (several passes are made).
        n_components: l; capped at N (the training samples), D and the data's numerical rank.
        oversample, power_iters: accuracy knobs of the randomized range finder.
        seed: the Gaussian test matrix's seed (the fit is deterministic given the data).
        dtype: working precision; float64 unless N·D exceeds 5·10⁸ (then float32).
    """
    blocks = _as_blocks(data)

    def passes():
        for block in blocks():
            block = torch.as_tensor(
                np.asarray(block) if not isinstance(block, torch.Tensor) else block
            )
            yield block.reshape(len(block), -1)

    # pass 1: count, mean
    count, total, dim = 0, None, None
    for block in passes():
        block = block.double()
        dim = block.shape[1]
        total = block.sum(0) if total is None else total + block.sum(0)
        count += len(block)
    if count < 2:
        raise ValueError(f"fit_pca: needs at least 2 samples, got {count}")
    mean64 = total / count
    if dtype is None:
        dtype = torch.float64 if count * dim <= 5e8 else torch.float32
    mean = mean64.to(dtype)
    n_components = int(min(n_components, count, dim))
    if n_components < 1:
        raise ValueError("fit_pca: n_components must be positive")
    k = min(n_components + oversample, count, dim)
    gen = torch.Generator().manual_seed(int(seed))

    def centered():
        for block in passes():
            yield block.to(dtype) - mean

    b, total_ss = _range_projection(centered, dim, k, power_iters, gen, dtype)
    _, s, vt = torch.linalg.svd(b, full_matrices=False)
    # no axis past the data's rank: several renders of one simulated frame share its target, so
    # 3 × 573 training rows span only 573 directions, and the axes beyond them (variance ~1e-31,
    # numerical noise) would be regressed by the network as pure noise (their coefficients are
    # whitened by a variance of ~0: a PCA head's meshes then crumple, NCS 0.46 at three renders)
    rank = int((s > s[0] * 1e3 * torch.finfo(dtype).eps).sum()) if len(s) else 0
    if rank < n_components:
        log.info(
            "PCA: %d components requested, the data's rank is %d: using it", n_components, rank
        )
    n_components = max(1, min(n_components, rank))
    s, vt = s[:n_components], vt[:n_components]
    # a deterministic sign: the largest-magnitude loading of each axis is positive
    signs = torch.sign(vt.gather(1, vt.abs().argmax(1, keepdim=True))).squeeze(1)
    signs[signs == 0] = 1
    vt = vt * signs[:, None]
    variance = s.double().square() / (count - 1)
    total_var = total_ss / (count - 1)
    pca = PCA(dim, n_components)
    pca.mean.copy_(mean64.float())
    pca.components.copy_(vt.float())
    pca.explained_variance.copy_(variance.float())
    pca.explained_variance_ratio.copy_((variance / max(total_var, 1e-300)).float())
    return pca
