"""Session fixtures: the CMU fixtures in ../shared and tiny datasets made by the real generator."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
CONF = REPO / "conf"


def shared_dir() -> Path:
    return Path(os.environ.get("GARMENTNET_SHARED", REPO.parent / "shared")).resolve()


@pytest.fixture(scope="session", autouse=True)
def onnx_cache(tmp_path_factory) -> Path:
    """A fresh ONNX export cache per session (inherited by predict.py subprocesses), so no test
    passes on an export some earlier run left in ~/.cache."""
    path = tmp_path_factory.mktemp("onnx_cache")
    os.environ["GARMENTNET_ONNX_CACHE"] = str(path)
    return path


@pytest.fixture(scope="session")
def shared_fixtures() -> Path:
    path = shared_dir() / "fixtures"
    if not path.is_dir():
        pytest.fail(f"{path}: shared fixtures missing (set GARMENTNET_SHARED)")
    return path


@pytest.fixture(scope="session")
def cmu_dir(shared_fixtures) -> Path:
    return shared_fixtures / "cmu"


def compose_generate(overrides: list[str]):
    """The generator's config, composed exactly as ``generate.py`` would."""
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose("generate", overrides=overrides)


def _tiny(tmp_path_factory, garment: str) -> Path:
    env = os.environ.get(f"GARMENTNET_TEST_{garment.upper()}_DATASET") or (
        os.environ.get("GARMENTNET_TEST_DATASET") if garment == "tshirt" else None
    )
    if env:
        return Path(env)
    from garmentnet.tasks.generate import generate

    out = tmp_path_factory.mktemp(f"tiny_{garment}") / "dataset"
    cfg = compose_generate([f"garment={garment}", "size=tiny", f"out_dir={out}", "progress=false"])
    return generate(cfg)


@pytest.fixture(scope="session")
def tiny_dataset(tmp_path_factory) -> Path:
    """A generated T-shirt dataset: 2 bodies x 1 motion x 8 frames, 6436-vertex shirt, 2 views."""
    return _tiny(tmp_path_factory, "tshirt")


@pytest.fixture(scope="session")
def tiny_dress_dataset(tmp_path_factory) -> Path:
    """A generated dress dataset: the tiny preset on the female reference body."""
    return _tiny(tmp_path_factory, "dress")


def fit_one_batch(module, dm, callbacks) -> None:
    """One training batch and one validation batch on the CPU, quietly (checkpoint fixtures)."""
    import lightning as L

    trainer = L.Trainer(
        accelerator="cpu", max_epochs=1, limit_train_batches=1, limit_val_batches=1,
        logger=False, enable_progress_bar=False, enable_model_summary=False,
        callbacks=callbacks, num_sanity_val_steps=0,
    )  # fmt: skip
    trainer.fit(module, datamodule=dm)


@pytest.fixture(scope="session")
def python() -> str:
    return sys.executable


@pytest.fixture(scope="module")
def scene_dir(tmp_path_factory):
    """The segmentation tests' scene (tests/segment/segment_scene.py renders it): PLY files of
    the anny rest body, a garment-like mesh on it and trousers."""
    import anny
    import numpy as np
    import trimesh

    from garmentnet.geometry.proximity import body_vertex_normals

    model = anny.Anny(rig="cmu_mb")
    bv = model(phenotype_kwargs={"gender": 0.0, "age": 0.7})["vertices"][0].detach().numpy()
    bv = bv.astype(np.float64)
    bf = model.get_triangular_faces().numpy().astype(np.int64)
    x, z = np.abs(bv[:, 0]), bv[:, 2]
    # torso from the hips to the neck, plus the upper arms (short sleeves)
    keep = (z > 0.0) & (z < 0.56) & ((x < 0.19) | (z > 0.36))
    shirt = trimesh.Trimesh(bv + 0.008 * body_vertex_normals(bv, bf), bf[keep[bf].all(1)])
    shirt = max(shirt.split(only_watertight=False), key=lambda c: len(c.faces))
    out = tmp_path_factory.mktemp("segment_scene")
    trimesh.Trimesh(bv, bf, process=False).export(out / "body.ply")
    shirt.export(out / "garment.ply")
    # trousers: the hips and legs, offset like the shirt (the hands hang beside them, outside)
    legs = (z < 0.03) & (z > -0.86) & (x < 0.2)
    pants = trimesh.Trimesh(bv + 0.008 * body_vertex_normals(bv, bf), bf[legs[bf].all(1)])
    pants = max(pants.split(only_watertight=False), key=lambda c: len(c.faces))
    pants.export(out / "trousers.ply")
    return out
