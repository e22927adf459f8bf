"""Train/test splits and the torch ``Dataset`` of (images, garment vertices, anchor) samples.

A sample is a dict::

    images    (S, 3, 64, 64) float32 in [0, 1]   the fed views (S = 1: front; 2: front+back);
                                                 ``silhouette`` input is the mask repeated ×3
    vertices  (n, 3) float32 metres              the ground-truth garment
    anchor    (n, 3) float32 metres              what offsets are measured from (gfg: the
                                                 template; gfb: body_vertices[body_closest];
                                                 gfb_fixed: body_vertices[closest₀];
                                                 gfb_blend: W · body_vertices)
    index     int                                 the sample's index in the dataset

Splits (:func:`make_split`): ``random`` draws a seeded ``test_fraction`` of the samples (the
paper: 90/10); ``sequence`` puts whole sequences (the ``sequence`` array, the generator's split
unit) on one side, so no sequence is in both train and test.

Samples are served from memory (arrays loaded once, in blocks, at setup) or read lazily from
the dataset's chunked arrays per item; ``in_memory="auto"`` picks memory below a size limit.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np
import torch
from torch.utils.data import Dataset as TorchDataset

from .format import Dataset, DatasetError
from .representation import (
    BODY_REPRESENTATIONS,
    REPRESENTATIONS,
    anchors,
    blend_weights,
    fixed_closest,
)

__all__ = [
    "INPUTS",
    "SPLITS",
    "VIEW_SETS",
    "GarmentDataset",
    "iter_blocks",
    "make_split",
    "sample_nbytes",
    "view_indices",
]

SPLITS = ("random", "sequence")
INPUTS = ("rgb", "silhouette")
VIEW_SETS = {"front": ("front",), "front+back": ("front", "back"), "back": ("back",)}


def make_split(
    sequence: np.ndarray,
    kind: str = "random",
    *,
    test_fraction: float = 0.1,
    seed: int = 0,
    group: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Sorted ``(train, test)`` sample indices. At least one sample (sequence) on each side.

    ``group`` (N,) keeps samples together in a random split: the renders of one simulated frame
    (``render.draws`` > 1) share a group, so no frame is seen in training and tested on. With one
    sample per group the split is the plain per-sample one.
    """
    sequence = np.asarray(sequence)
    n = len(sequence)
    if kind not in SPLITS:
        raise ValueError(f"split must be one of {SPLITS}, got {kind!r}")
    if not 0.0 < test_fraction < 1.0:
        raise ValueError(f"test_fraction must be in (0, 1), got {test_fraction}")
    if n < 2:
        raise DatasetError(f"split: {n} sample(s); need at least 2 for a train and a test side")
    rng = np.random.default_rng(seed)
    if kind == "random":
        n_test = min(max(1, int(round(n * test_fraction))), n - 1)
        if group is None or len(np.unique(group)) == n:
            perm = rng.permutation(n)
            return np.sort(perm[n_test:]), np.sort(perm[:n_test])
        _, first, inverse = np.unique(group, return_index=True, return_inverse=True)
        order = np.argsort(first)  # groups in order of first appearance
        rank = np.empty_like(order)
        rank[order] = np.arange(len(order))
        picked = rng.permutation(len(order))
        sizes = np.bincount(rank[inverse], minlength=len(order))[picked]
        take = max(1, min(int(np.searchsorted(np.cumsum(sizes), n_test) + 1), len(order) - 1))
        mask = np.isin(rank[inverse], picked[:take])
        return np.nonzero(~mask)[0], np.nonzero(mask)[0]
    seqs = np.unique(sequence)
    if len(seqs) < 2:
        raise DatasetError(
            f"sequence split: the dataset has {len(seqs)} sequence(s); need at least 2"
        )
    order = rng.permutation(seqs)
    counts = {s: int((sequence == s).sum()) for s in seqs}
    test, taken = [], 0
    for s in order[:-1]:  # keep at least one sequence for training
        if taken >= n * test_fraction and test:
            break
        test.append(s)
        taken += counts[s]
    mask = np.isin(sequence, test)
    return np.nonzero(~mask)[0], np.nonzero(mask)[0]


def view_indices(manifest_views: Sequence[str], views: str) -> list[int]:
    if views not in VIEW_SETS:
        raise ValueError(f"views must be one of {tuple(VIEW_SETS)}, got {views!r}")
    idx = []
    for name in VIEW_SETS[views]:
        if name not in manifest_views:
            raise DatasetError(
                f"dataset has views {list(manifest_views)}; {views!r} needs {name!r}"
            )
        idx.append(list(manifest_views).index(name))
    return idx


def sample_nbytes(ds: Dataset, num_views: int, representation: str) -> int:
    """Bytes one sample takes in memory (images or masks + vertices + gfb anchors)."""
    n = len(ds.template["vertices"])
    return num_views * 64 * 64 * 3 + n * 12 * (2 if representation in BODY_REPRESENTATIONS else 1)


def iter_blocks(indices: np.ndarray, size: int = 256) -> Iterator[np.ndarray]:
    for start in range(0, len(indices), size):
        yield indices[start : start + size]


class GarmentDataset(TorchDataset):
    """The samples ``indices`` of an opened dataset, in one representation / input / view set."""

    def __init__(
        self,
        ds: Dataset,
        indices: np.ndarray,
        *,
        representation: str = "gfg",
        input: str = "rgb",  # noqa: A002 (the config axis is called "input")
        views: str = "front",
        in_memory: bool = True,
        block_size: int = 256,
    ) -> None:
        if representation not in REPRESENTATIONS:
            raise ValueError(
                f"representation must be one of {REPRESENTATIONS}, got {representation!r}"
            )
        if input not in INPUTS:
            raise ValueError(f"input must be one of {INPUTS}, got {input!r}")
        self.ds = ds
        self.indices = np.asarray(indices, dtype=np.int64)
        self.representation = representation
        self.input = input
        self.views = views
        self.view_idx = view_indices(ds.manifest["views"], views)
        self.template_vertices = np.asarray(ds.template["vertices"], dtype=np.float32)
        self.fixed_closest = fixed_closest(ds.template) if representation == "gfb_fixed" else None
        self.blend = (
            blend_weights(ds.template["vertices"], ds.template["body_vertices"])
            if representation == "gfb_blend"
            else None
        )
        self.in_memory = bool(in_memory)
        self._images = self._vertices = self._anchors = None
        if self.in_memory:
            imgs, verts, anch = [], [], []
            for block in iter_blocks(self.indices, block_size):
                i, v, a = self._read(block)
                imgs.append(i)
                verts.append(v)
                if a is not None:
                    anch.append(a)
            self._images = np.concatenate(imgs)
            self._vertices = np.concatenate(verts)
            self._anchors = np.concatenate(anch) if anch else None

    @property
    def num_views(self) -> int:
        return len(self.view_idx)

    def fed_images(self, block: np.ndarray) -> np.ndarray:
        """The fed views of samples ``block`` (dataset indices) as stored, uint8:
        ``(b, S, 64, 64, 3)`` RGB or ``(b, S, 64, 64)`` masks (the k-NN baseline's input)."""
        if self._images is not None and np.array_equal(block, self.indices):
            return self._images
        arrays = self.ds.arrays
        if self.input == "rgb":
            return arrays["images"].take(block)[:, self.view_idx]
        return arrays["masks"].take(block)[:, self.view_idx]

    def _read(self, block: np.ndarray):
        """Read samples ``block`` (dataset indices): images/masks of the fed views (uint8),
        vertices and (gfb) anchors."""
        arrays = self.ds.arrays
        img = self.fed_images(block)
        verts = arrays["garment"].take(block).astype(np.float32)
        anch = None
        if self.representation in BODY_REPRESENTATIONS:
            closest = None
            if self.representation == "gfb_fixed":
                closest = self.fixed_closest
            elif self.representation == "gfb":
                closest = arrays["body_closest"].take(block)
            anch = anchors(
                self.representation,
                body_vertices=arrays["body_vertices"].take(block),
                body_closest=closest,
                blend=self.blend,
            ).astype(np.float32)
        return img, verts, anch

    def offsets_blocks(self, block_size: int = 256) -> Iterator[np.ndarray]:
        """Offsets ``(b, n, 3)`` of every sample, block by block (for fitting statistics)."""
        if self.in_memory:
            for start in range(0, len(self), block_size):
                sl = slice(start, start + block_size)
                anchor = self.template_vertices if self._anchors is None else self._anchors[sl]
                yield self._vertices[sl] - anchor
            return
        for block in iter_blocks(self.indices, block_size):
            _, verts, anch = self._read(block)
            yield verts - (self.template_vertices if anch is None else anch)

    def __len__(self) -> int:
        return len(self.indices)

    def _to_tensor(self, img: np.ndarray) -> torch.Tensor:
        x = torch.from_numpy(np.ascontiguousarray(img)).float().div_(255.0)
        if self.input == "rgb":
            return x.permute(0, 3, 1, 2).contiguous()  # (S, 3, 64, 64)
        return x[:, None].expand(-1, 3, -1, -1).contiguous()  # silhouette as 3 channels

    def __getitem__(self, i: int) -> dict:
        if self.in_memory:
            img, verts = self._images[i], self._vertices[i]
            anch = self.template_vertices if self._anchors is None else self._anchors[i]
        else:
            img, verts, anch = self._read(self.indices[i : i + 1])
            img, verts = img[0], verts[0]
            anch = self.template_vertices if anch is None else anch[0]
        return {
            "images": self._to_tensor(img),
            "vertices": torch.from_numpy(np.ascontiguousarray(verts, dtype=np.float32)),
            "anchor": torch.from_numpy(np.ascontiguousarray(anch, dtype=np.float32)),
            "index": int(self.indices[i]),
        }
