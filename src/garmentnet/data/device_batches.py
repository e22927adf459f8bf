"""``DeviceBatches``: a whole split held as tensors on the accelerator, batches drawn by index.

``data.on_device=true`` replaces the DataLoader (workers, per-sample ``__getitem__``, collate,
host -> device copies) with a few tensors that live on the training device:

    images   (N, S, 3, 64, 64) uint8   (silhouette input: masks (N, S, 64, 64) uint8)
    masks    (N, S, 64, 64)    uint8   only when augmenting (mask-aware augmentation)
    offsets  (N, n, 3)         float16 by default (vertices − anchor; cm-scale values keep
                                       ~0.01 mm resolution, unlike fp16 vertices in metres)
    anchors  (N, n, 3)         float32 gfb only (gfg uses the template, shared)

An epoch is a permutation (seeded by ``seed`` and the epoch number, drawn on the CPU: N ints)
sliced into batches; a batch is ``index_select`` on the device, a uint8 -> float conversion,
and the optional on-device augmentation (:class:`~garmentnet.data.augment.DeviceAugment`).
Batches are the same dicts the DataLoader path yields (``images``, ``vertices``, ``anchor``,
``index``). Under DDP each rank takes every ``world_size``-th sample of the permutation.

On a CPU this is simply the fastest in-memory path. Memory: ≈ 12.3 kB of images per view and
38.6 kB of fp16 offsets per T-shirt sample, so 90 000 single-view samples take ≈ 4.6 GB.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import torch

from .dataset import GarmentDataset, iter_blocks

__all__ = ["DeviceBatches"]


def _dist_rank_world() -> tuple[int, int]:
    if torch.distributed.is_available() and torch.distributed.is_initialized():
        return torch.distributed.get_rank(), torch.distributed.get_world_size()
    return 0, 1


class DeviceBatches:
    """Iterable of batches over ``dataset``'s samples, all held on ``device``.

    Args:
        dataset: the split (a :class:`GarmentDataset`, in memory or lazy: read once in blocks).
        batch_size: samples per batch.
        shuffle: a fresh seeded permutation every epoch (else dataset order).
        drop_last: drop the last incomplete batch.
        device: where the tensors live (``"cuda"``, ``"cpu"``, a ``torch.device``).
        target_dtype: dtype the offsets are stored in (``float16`` for training; ``float32``
            for evaluation, so reported metrics are not quantized).
        augment: an ``(images (B,S,3,H,W) float, masks (B,S,H,W) bool) -> images`` callable run
            on the device (``None``: no augmentation).
        mirror: a :class:`~garmentnet.data.augment.MirrorFlip` (``None``: no mirrored samples).
        seed: seeds the epoch permutations.
    """

    def __init__(
        self,
        dataset: GarmentDataset,
        *,
        batch_size: int = 64,
        shuffle: bool = True,
        drop_last: bool = False,
        device: str | torch.device = "cpu",
        target_dtype: torch.dtype | str = torch.float16,
        augment=None,
        mirror=None,
        seed: int = 0,
        block_size: int = 1024,
    ) -> None:
        if batch_size < 1:
            raise ValueError(f"batch_size must be positive, got {batch_size}")
        if isinstance(target_dtype, str):
            target_dtype = getattr(torch, target_dtype)
        self.batch_size = int(batch_size)
        self.shuffle = bool(shuffle)
        self.drop_last = bool(drop_last)
        self.device = torch.device(device)
        self.target_dtype = target_dtype
        self.augment = augment
        self.mirror = mirror
        self.seed = int(seed)
        self.epoch = 0
        self.input = dataset.input
        self.num_samples = len(dataset)
        dev = self.device
        self.template = torch.as_tensor(dataset.template_vertices, dtype=torch.float32).to(dev)
        self.index = torch.as_tensor(dataset.indices, dtype=torch.int64).to(dev)
        images, masks, offsets, anchors = [], [], [], []
        need_masks = augment is not None and dataset.input == "rgb"
        for img, mask, verts, anch in self._blocks(dataset, block_size, need_masks):
            img = torch.from_numpy(np.ascontiguousarray(img))
            if dataset.input == "rgb":
                img = img.permute(0, 1, 4, 2, 3)  # (b, S, 3, 64, 64)
            images.append(img.contiguous().to(dev))
            if mask is not None:
                masks.append(torch.from_numpy(np.ascontiguousarray(mask)).to(dev))
            anchor = dataset.template_vertices if anch is None else anch
            off = torch.from_numpy(np.ascontiguousarray(verts - anchor, dtype=np.float32))
            offsets.append(off.to(dev, target_dtype))
            if anch is not None:
                anchors.append(torch.from_numpy(np.ascontiguousarray(anch)).to(dev))
        self.images = torch.cat(images)
        self.masks = torch.cat(masks) if masks else None
        self.offsets = torch.cat(offsets)
        self.anchors = torch.cat(anchors) if anchors else None

    @staticmethod
    def _blocks(ds: GarmentDataset, block_size: int, need_masks: bool):
        """(images, masks|None, vertices, anchors|None) blocks of the split, in order."""
        masks_arr = ds.ds.arrays["masks"] if need_masks else None
        if ds.in_memory:
            for start in range(0, len(ds), block_size):
                sl = slice(start, start + block_size)
                mask = None
                if masks_arr is not None:
                    mask = masks_arr.take(ds.indices[sl])[:, ds.view_idx]
                anch = None if ds._anchors is None else ds._anchors[sl]
                yield ds._images[sl], mask, ds._vertices[sl], anch
            return
        for block in iter_blocks(ds.indices, block_size):
            img, verts, anch = ds._read(block)
            mask = None if masks_arr is None else masks_arr.take(block)[:, ds.view_idx]
            yield img, mask, verts, anch

    # -- sizes -------------------------------------------------------------------------------
    def _local_count(self) -> int:
        _, world = _dist_rank_world()
        return -(-self.num_samples // world)  # every rank the same count (see order)

    def __len__(self) -> int:
        n = self._local_count()
        return n // self.batch_size if self.drop_last else -(-n // self.batch_size)

    @property
    def nbytes(self) -> int:
        tensors = [self.images, self.masks, self.offsets, self.anchors, self.index]
        return sum(t.numel() * t.element_size() for t in tensors if t is not None)

    # -- batches -----------------------------------------------------------------------------
    def order(self) -> torch.Tensor:
        """This epoch's (rank's) sample order, on the device."""
        if self.shuffle:
            gen = torch.Generator().manual_seed(self.seed * 100_003 + self.epoch)
            perm = torch.randperm(self.num_samples, generator=gen)
        else:
            perm = torch.arange(self.num_samples)
        rank, world = _dist_rank_world()
        # as torch's DistributedSampler (drop_last=False): wrap around to a multiple of the world
        # size, so every rank gets the same number of samples and none gets zero batches
        total = -(-self.num_samples // world) * world
        if total > self.num_samples:
            perm = torch.cat([perm, perm[: total - self.num_samples]])
        return perm[rank::world].to(self.device)

    def batch(self, idx: torch.Tensor) -> dict:
        """The batch of local positions ``idx`` (a device tensor of int64)."""
        img = self.images.index_select(0, idx)
        x = img.float().div_(255.0)
        if self.input == "rgb":
            masks = None
            if self.augment is not None:
                masks = self.masks.index_select(0, idx) > 0
        else:
            masks = img > 0
            x = x[:, :, None].expand(-1, -1, 3, -1, -1)
        if self.augment is not None:
            x = self.augment(x, masks)
        off = self.offsets.index_select(0, idx).float()
        if self.anchors is None:
            anchor = self.template.expand(len(idx), -1, -1)
        else:
            anchor = self.anchors.index_select(0, idx)
        vertices = off + anchor
        if self.mirror is not None:
            x, vertices, anchor = self.mirror(x, vertices, anchor)
        return {
            "images": x.contiguous(),
            "vertices": vertices,
            "anchor": anchor,
            "index": self.index.index_select(0, idx),
        }

    def __iter__(self) -> Iterator[dict]:
        order = self.order()
        self.epoch += 1  # the next pass draws a new permutation
        stop = len(order) - (len(order) % self.batch_size if self.drop_last else 0)
        for start in range(0, stop, self.batch_size):
            yield self.batch(order[start : start + self.batch_size])
