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
