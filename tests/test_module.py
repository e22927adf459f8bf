"""GarmentModule: targets, losses, decoding, self-contained weights_only checkpoints."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from conftest import fit_one_batch
from garmentnet.checkpoint import CheckpointError, check_template, load, read
from garmentnet.data.datamodule import GarmentDataModule
from garmentnet.module import GarmentModule

LOSS_MSE = {
    "_target_": "garmentnet.losses.CompositeLoss",
    "terms": {"mse": {"module": {"_target_": "garmentnet.losses.VertexMSE"}, "weight": 1.0,
                      "inputs": {"pred": "pred_normalized", "target": "target_normalized"}}},
}  # fmt: skip
LOSS_NORMALS = {
    "_target_": "garmentnet.losses.CompositeLoss",
    "terms": {
        **LOSS_MSE["terms"],
        "normals": {
            "module": {
                "_target_": "garmentnet.losses.NormalTerm",
                "lam": 1.0,
                "k": 1.0,
                "exponent": 1,
            }
        },
    },
}
LOSS_PCA = {
    "_target_": "garmentnet.losses.CompositeLoss",
    "terms": {"pca": {"module": {"_target_": "garmentnet.losses.WeightedPCAL1"},
                      "inputs": {"pred": "pred_coeffs", "target": "target_coeffs", "weights": "pca_weights"}}},
}  # fmt: skip


def make(dm: GarmentDataModule, *, space="full", loss=None, views="front", model=None):
    norm, pca = dm.fit_targets(space=space, n_components=1000)
    info = dm.info()
    module = GarmentModule(
        model=model or {"_target_": "garmentnet.models.SqueezeNetRegressor", "head": "pooled", "dropout": 0.0},
        loss=loss or LOSS_MSE,
        optimizer={"_target_": "torch.optim.Adam", "lr": 1e-3},
        num_vertices=info["num_vertices"], num_faces=info["num_faces"], faces_hash=info["faces_hash"],
        garment=info["garment"], representation=dm.representation, space=space,
        n_components=pca.n_components if pca is not None else 0, views=views,
        num_views=2 if views == "front+back" else 1, media_every_n_epochs=0,
        config={"data": {"root": str(dm.root)}, "experiment_name": "unit"},
    )  # fmt: skip
    return module.set_targets(dm.template, norm, pca)


@pytest.fixture(scope="module")
def dm(tiny_dataset):
    dm = GarmentDataModule(tiny_dataset, batch_size=4, val="test")
    dm.setup("fit")
    return dm


def test_fields_and_loss_decrease(dm):
    torch.manual_seed(0)
    module = make(dm, loss=LOSS_NORMALS)
    batch = next(iter(dm.train_dataloader()))
    fields = module._fields(batch)
    n = dm.num_vertices
    assert fields["pred_vertices"].shape == fields["target_vertices"].shape == (4, n, 3)
    # the targets round-trip: normalized GT offsets -> vertices
    back = (
        module.normalizer.denormalize(fields["target_normalized"].reshape(4, -1)) + batch["anchor"]
    )
    torch.testing.assert_close(back, batch["vertices"], atol=1e-5, rtol=0)
    opt = torch.optim.Adam(module.parameters(), lr=1e-3)
    losses = []
    for _ in range(4):
        total, parts = module.loss_fn(module._fields(batch))
        assert set(parts) == {"mse", "normals"}
        opt.zero_grad()
        total.backward()
        opt.step()
        losses.append(float(total))
    assert np.isfinite(losses).all() and losses[-1] < losses[0]


def test_pca_space(dm):
    module = make(dm, space="pca", loss=LOSS_PCA)
    assert module.out_dim == module.pca.n_components == len(dm.indices["train"]) - 1  # centred rank
    batch = next(iter(dm.train_dataloader()))
    fields = module._fields(batch)
    assert fields["pred_coeffs"].shape == fields["target_coeffs"].shape == (4, module.out_dim)
    total, _ = module.loss_fn(fields)
    assert torch.isfinite(total)
    # the GT coefficients decode back to the GT vertices (the batch is from the training split)
    z = module.pca.decode(fields["target_coeffs"])
    v = module.normalizer.denormalize(z) + batch["anchor"]
    torch.testing.assert_close(v, batch["vertices"], atol=1e-4, rtol=0)


def test_gfb_needs_the_anchor(tiny_dataset):
    dmb = GarmentDataModule(tiny_dataset, batch_size=2, representation="gfb", val="test")
    dmb.setup("fit")
    module = make(dmb).eval()
    batch = next(iter(dmb.val_dataloader()))
    with pytest.raises(ValueError, match="anchor"):
        module.predict_vertices(batch["images"])
    assert (
        module.predict_vertices(batch["images"], batch["anchor"]).shape == batch["vertices"].shape
    )


@pytest.fixture(scope="module")
def saved(dm, tmp_path_factory):
    from lightning.pytorch.callbacks import ModelCheckpoint

    out = tmp_path_factory.mktemp("ckpt")
    module = make(dm)
    cb = ModelCheckpoint(dirpath=out, filename="best", monitor="val/mse_mm2", save_last=True)
    fit_one_batch(module, dm, [cb])
    return out / "best.ckpt", module


def test_checkpoint_is_weights_only_and_self_contained(saved, dm):
    path, module = saved
    raw = torch.load(path, weights_only=True)  # no OmegaConf / arbitrary objects inside
    rec = raw["garmentnet"]
    assert rec["num_vertices"] == dm.num_vertices and rec["faces_hash"] == dm.info()["faces_hash"]
    for key in ("template_vertices", "template_faces", "normalizer.mean", "normalizer.std"):
        assert key in raw["state_dict"]
    assert raw["hyper_parameters"]["config"]["experiment_name"] == "unit"
    loaded = load(path)
    assert not loaded.training
    batch = next(iter(dm.val_dataloader()))
    module.eval()
    with torch.no_grad():
        torch.testing.assert_close(
            loaded.predict_vertices(batch["images"]), module.predict_vertices(batch["images"])
        )
    check_template(loaded, dm.template)  # same topology: fine


def test_bad_checkpoints(saved, tmp_path, dm):
    path, _ = saved
    truncated = tmp_path / "truncated.ckpt"
    truncated.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    with pytest.raises(CheckpointError, match="truncated") as err:
        load(truncated)
    assert "\n" not in str(err.value)
    text = tmp_path / "notes.ckpt"
    text.write_text("hello")
    with pytest.raises(CheckpointError, match="not a readable checkpoint"):
        read(text)
    other = tmp_path / "other.ckpt"
    torch.save({"state_dict": {}}, other)
    with pytest.raises(CheckpointError, match="not a garmentnet checkpoint"):
        read(other)
    with pytest.raises(CheckpointError, match="no such"):
        read(tmp_path / "missing.ckpt")
    template = dict(dm.template)
    template["faces"] = template["faces"][:, [0, 2, 1]]  # same counts, other topology id
    with pytest.raises(CheckpointError, match="trained on template"):
        check_template(load(path), template, where="elsewhere")
