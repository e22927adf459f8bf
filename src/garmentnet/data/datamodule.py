"""``GarmentDataModule``: a dataset directory -> train / val / test loaders and target statistics.

Splits: the test split is :func:`~garmentnet.data.dataset.make_split` (``random`` 90/10 as in
the paper, or ``sequence``). The paper has no validation split; ``val="holdout"`` (default)
holds a seeded ``val_fraction`` of the *training* samples out for model selection (best.ckpt),
so the test split stays unseen until ``evaluate.py``; ``val="test"`` validates on the test
split itself (what a paper table without a val split effectively does; optimistic).

On-device data (``on_device=True``): each split is held as tensors on the training device
(:class:`~garmentnet.data.device_batches.DeviceBatches`: uint8 images, fp16 training offsets,
fp32 evaluation offsets) and batches are drawn by index there — no workers, no collate, no
host -> device copies; ``augment`` (off by default) runs mask-aware kornia augmentation on the
device for the training split. On a CPU it is the fastest in-memory path. The DataLoader path
stays for data that does not fit.

Target statistics (:meth:`GarmentDataModule.fit_targets`) — the offset normalization and, for
``space="pca"``, the PCA basis — are fitted on the training samples only, streaming in blocks.
"""

from __future__ import annotations

import logging
from pathlib import Path

import lightning as L
import numpy as np
from torch.utils.data import DataLoader

from .dataset import GarmentDataset, make_split, sample_nbytes, view_indices
from .format import Dataset, DatasetError, faces_hash, open_dataset
from .pca import PCA, fit_pca
from .representation import Normalizer

log = logging.getLogger(__name__)

__all__ = ["GarmentDataModule", "split_indices"]

VALS = ("holdout", "test")


def split_indices(
    ds: Dataset,
    *,
    split: str = "random",
    test_fraction: float = 0.1,
    val: str = "holdout",
    val_fraction: float = 0.1,
    seed: int = 0,
) -> dict[str, np.ndarray]:
    """``{"train", "val", "test"}`` -> sorted dataset indices; deterministic given the arguments
    (evaluation rebuilds the test split from the checkpoint's config with this)."""
    if val not in VALS:
        raise ValueError(f"val must be one of {VALS}, got {val!r}")
    sequence = np.asarray(ds.arrays["sequence"])
    frame = np.asarray(ds.arrays["frame"]).astype(np.int64)
    group = sequence.astype(np.int64) * 1_000_000 + frame  # one simulated frame's renders
    train, test = make_split(sequence, split, test_fraction=test_fraction, seed=seed, group=group)
    if val == "test" or len(train) < 2:
        return {"train": train, "val": test, "test": test}
    rng = np.random.default_rng([seed, 1])
    n_val = min(max(1, int(round(len(train) * val_fraction))), len(train) - 1)
    perm = rng.permutation(len(train))
    return {
        "train": np.sort(train[perm[n_val:]]),
        "val": np.sort(train[perm[:n_val]]),
        "test": test,
    }


class GarmentDataModule(L.LightningDataModule):
    """Loaders over a garmentnet dataset directory (format v1).

    Args:
        root: the dataset directory.
        garment: expected garment name (``None``: whatever the dataset holds); a mismatch is a
            :class:`DatasetError`.
        representation: ``gfg`` or ``gfb``; input: ``rgb`` or ``silhouette``; views: ``front``
            or ``front+back``.
        split, test_fraction, val, val_fraction, seed: see the module docstring.
        in_memory: ``True``, ``False`` (read lazily per item) or ``"auto"`` (memory when the
            samples take less than ``memory_limit_gb``).
        on_device: hold the splits on the training device and draw batches there.
        augment: ``False`` | ``True`` | dict of :class:`~garmentnet.data.augment.DeviceAugment`
            kwargs (training split); it runs on on-device batches, so it implies ``on_device``.
        mirror: also train on left-right mirrored samples (:class:`~garmentnet.data.augment.
            MirrorFlip`, each training sample with probability 0.5): flipped images labelled with
            the mirrored garment. Implies ``on_device``.
        target_dtype: dtype of the training split's on-device offsets (``float16``).
        device: device for ``on_device`` (``None``: the trainer's root device, else CPU).
    """

    def __init__(
        self,
        root: str,
        *,
        garment: str | None = None,
        representation: str = "gfg",
        input: str = "rgb",  # noqa: A002
        views: str = "front",
        split: str = "random",
        test_fraction: float = 0.1,
        val: str = "holdout",
        val_fraction: float = 0.1,
        seed: int = 0,
        batch_size: int = 64,
        eval_batch_size: int | None = None,
        num_workers: int = 0,
        pin_memory: bool = False,
        in_memory: bool | str = "auto",
        memory_limit_gb: float = 4.0,
        on_device: bool = False,
        augment: bool | dict = False,
        mirror: bool = False,
        target_dtype: str = "float16",
        device: str | None = None,
    ) -> None:
        super().__init__()
        self.root = Path(str(root)).expanduser()
        self.garment = garment
        self.representation = representation
        self.input = input
        self.views = views
        self.split = split
        self.test_fraction = float(test_fraction)
        self.val = val
        self.val_fraction = float(val_fraction)
        self.seed = int(seed)
        self.batch_size = int(batch_size)
        self.eval_batch_size = int(eval_batch_size or batch_size)
        self.num_workers = int(num_workers)
        self.pin_memory = bool(pin_memory)
        self.in_memory = in_memory
        self.memory_limit_gb = float(memory_limit_gb)
        # the augmentation runs on batches drawn on the device (kornia on tensors), so it brings
        # the on-device batches with it: without them `augment` would silently do nothing
        self.on_device = bool(on_device) or bool(augment) or bool(mirror)
        self.augment = augment
        self.mirror = bool(mirror)
        self.target_dtype = str(target_dtype)
        self.device = device
        self.device_batches: dict = {}
        self.ds: Dataset | None = None
        self.indices: dict[str, np.ndarray] = {}
        self.datasets: dict[str, GarmentDataset] = {}

    # -- dataset facts ---------------------------------------------------------------------------
    def open(self) -> Dataset:
        """Open (once) and check the dataset; raises :class:`DatasetError` naming the problem."""
        if self.ds is None:
            ds = open_dataset(self.root)
            actual = ds.manifest.get("garment")
            if self.garment is not None and actual != self.garment:
                raise DatasetError(
                    f"{self.root}: holds garment {actual!r}, this config expects {self.garment!r}"
                )
            view_indices(ds.manifest["views"], self.views)
            self.ds = ds
            self.indices = split_indices(
                ds,
                split=self.split,
                test_fraction=self.test_fraction,
                val=self.val,
                val_fraction=self.val_fraction,
                seed=self.seed,
            )
        return self.ds

    @property
    def template(self) -> dict[str, np.ndarray]:
        return self.open().template

    @property
    def num_vertices(self) -> int:
        return len(self.template["vertices"])

    @property
    def num_views(self) -> int:
        return len(view_indices(self.open().manifest["views"], self.views))

    def info(self) -> dict:
        ds = self.open()
        return {
            "root": str(self.root),
            "garment": ds.manifest.get("garment"),
            "num_samples": len(ds),
            "num_vertices": self.num_vertices,
            "num_faces": len(ds.template["faces"]),
            "faces_hash": faces_hash(ds.template["faces"]),
            **{f"n_{k}": len(v) for k, v in self.indices.items()},
        }

    def _use_memory(self) -> bool:
        if isinstance(self.in_memory, bool):
            return self.in_memory
        if str(self.in_memory).lower() in ("true", "false"):
            return str(self.in_memory).lower() == "true"
        used = np.unique(np.concatenate(list(self.indices.values())))
        nbytes = len(used) * sample_nbytes(self.open(), self.num_views, self.representation)
        return nbytes < self.memory_limit_gb * 1e9

    def _make(self, name: str) -> GarmentDataset:
        if name not in self.datasets:
            self.datasets[name] = GarmentDataset(
                self.open(),
                self.indices[name],
                representation=self.representation,
                input=self.input,
                views=self.views,
                in_memory=self._use_memory(),
            )
        return self.datasets[name]

    # -- Lightning hooks -------------------------------------------------------------------------
    def setup(self, stage: str | None = None) -> None:
        self.open()
        names = {"fit": ("train", "val"), "validate": ("val",), "test": ("test",)}.get(
            stage or "", ("train", "val", "test")
        )
        for name in names:
            self._make(name)

    def _loader(self, name: str, *, shuffle: bool, batch_size: int) -> DataLoader:
        return DataLoader(
            self._make(name),
            batch_size=batch_size,
            shuffle=shuffle,
            num_workers=self.num_workers,
            pin_memory=self.pin_memory,
            persistent_workers=self.num_workers > 0,
            drop_last=False,
        )

    def _device(self):
        import torch

        if self.device is not None:
            return torch.device(self.device)
        trainer = getattr(self, "trainer", None)
        if trainer is not None:
            return trainer.strategy.root_device
        return torch.device("cpu")

    def _mirror(self):
        """The training split's :class:`MirrorFlip` (``None`` without ``mirror``)."""
        if not self.mirror:
            return None
        from garmentnet.geometry.mirror import mirror_map

        from .augment import MirrorFlip

        t = self.open().template
        p, err = mirror_map(t["vertices"], t["faces"])
        log.info("mirrored samples: the template is symmetric to %.1f mm (mean)", 1e3 * err.mean())
        return MirrorFlip(p)

    def _device_batches(self, name: str, *, shuffle: bool, batch_size: int):
        from .augment import make_augment
        from .device_batches import DeviceBatches

        device = self._device()
        key = (name, str(device))
        if key not in self.device_batches:
            train = name == "train"
            self.device_batches[key] = DeviceBatches(
                self._make(name),
                batch_size=batch_size,
                shuffle=shuffle,
                device=device,
                target_dtype=self.target_dtype if train else "float32",
                augment=make_augment(self.augment, input=self.input) if train else None,
                mirror=self._mirror() if train else None,
                seed=self.seed,
            )
            log.info("%s split on %s: %.1f MB", name, device, self.device_batches[key].nbytes / 1e6)
        return self.device_batches[key]

    def train_dataloader(self):
        if self.on_device:
            return self._device_batches("train", shuffle=True, batch_size=self.batch_size)
        return self._loader("train", shuffle=True, batch_size=self.batch_size)

    def val_dataloader(self):
        if self.on_device:
            return self._device_batches("val", shuffle=False, batch_size=self.eval_batch_size)
        return self._loader("val", shuffle=False, batch_size=self.eval_batch_size)

    def test_dataloader(self):
        if self.on_device:
            return self._device_batches("test", shuffle=False, batch_size=self.eval_batch_size)
        return self._loader("test", shuffle=False, batch_size=self.eval_batch_size)

    # -- statistics of the training split --------------------------------------------------------
    def fit_targets(
        self,
        *,
        std_mode: str = "axis",
        space: str = "full",
        n_components: int = 1000,
        oversample: int = 10,
        power_iters: int = 2,
    ) -> tuple[Normalizer, PCA | None]:
        """Fit the offset normalization and (``space="pca"``) the PCA basis of the *normalized*
        offsets on the training split only. ``n_components`` is capped at the rank of the training
        targets (``fit_pca``: at most the distinct training meshes − 1)."""
        train = self._make("train")
        norm = Normalizer(self.num_vertices, std_mode).fit(train.offsets_blocks())
        if space == "full":
            return norm, None
        if space != "pca":
            raise ValueError(f"space must be 'full' or 'pca', got {space!r}")
        import torch

        def normalized_blocks():
            for block in train.offsets_blocks():
                yield norm.normalize(torch.from_numpy(np.ascontiguousarray(block)))

        pca = fit_pca(
            normalized_blocks,
            n_components,
            oversample=oversample,
            power_iters=power_iters,
            seed=self.seed,
        )
        return norm, pca
