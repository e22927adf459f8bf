"""GarmentDataModule: splits, loaders, statistics from the training split only, clear errors."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
import torch

from garmentnet.data.datamodule import GarmentDataModule
from garmentnet.data.format import DatasetError


def test_loaders_and_splits(tiny_dataset):
    dm = GarmentDataModule(tiny_dataset, batch_size=3, views="front+back", representation="gfb")
    dm.setup("fit")
    info = dm.info()
    assert info["n_train"] + info["n_val"] + info["n_test"] == info["num_samples"]
    tr, va, te = (set(dm.indices[k]) for k in ("train", "val", "test"))
    assert not (tr & va) and not (tr & te) and not (va & te)
    batch = next(iter(dm.train_dataloader()))
    assert batch["images"].shape == (3, 2, 3, 64, 64)
    assert batch["vertices"].shape == batch["anchor"].shape == (3, info["num_vertices"], 3)
    assert len(dm.val_dataloader().dataset) == info["n_val"]
    dm.setup("test")
    assert len(dm.test_dataloader().dataset) == info["n_test"]


def test_val_is_test_when_asked(tiny_dataset):
    dm = GarmentDataModule(tiny_dataset, val="test", split="sequence")
    dm.setup()
    np.testing.assert_array_equal(dm.indices["val"], dm.indices["test"])


def test_statistics_use_the_training_split_only(tiny_dataset):
    dm = GarmentDataModule(tiny_dataset, val="test")
    dm.setup("fit")
    norm, pca = dm.fit_targets(space="full")
    assert pca is None
    train = dm.datasets["train"]
    off = np.concatenate(list(train.offsets_blocks())).reshape(len(train), -1)
    torch.testing.assert_close(
        norm.mean, torch.from_numpy(off.mean(0)).float(), atol=1e-6, rtol=1e-5
    )


def test_missing_directory(tmp_path):
    with pytest.raises(DatasetError, match="does not exist"):
        GarmentDataModule(tmp_path / "nope").setup("fit")


def test_other_format_version(tiny_dataset, tmp_path):
    root = tmp_path / "v2"
    shutil.copytree(tiny_dataset, root)
    manifest = json.loads((root / "manifest.json").read_text())
    manifest["format_version"] = 2
    (root / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(DatasetError, match="format version"):
        GarmentDataModule(root).setup("fit")


def test_garment_mismatch(tiny_dataset):
    with pytest.raises(DatasetError, match="expects 'dress'"):
        GarmentDataModule(tiny_dataset, garment="dress").setup("fit")
