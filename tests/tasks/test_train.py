"""train(cfg): every experiment trains a few steps; resume from last.ckpt; DDP on two CPU processes."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir

REPO = Path(__file__).resolve().parents[2]
CONF = REPO / "conf"
EXPERIMENTS = sorted(p.stem for p in (CONF / "experiment").glob("*.yaml"))
FAST = [
    "model.head=pooled", "data.batch_size=4", "data.eval_batch_size=4", "trainer.max_epochs=1",
    "trainer.limit_train_batches=2", "trainer.limit_val_batches=1", "trainer.num_sanity_val_steps=0",
    "trainer.enable_progress_bar=false", "trainer.enable_model_summary=false",
    "media_every_n_epochs=0", "trainer.log_every_n_steps=1",
]  # fmt: skip


def train_cfg(tmp_path: Path, root: Path, overrides: list[str], *, logger: bool = False):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(
            "train",
            overrides=[f"paths.root_dir={tmp_path}", f"paths.output_dir={tmp_path / 'run'}", f"data.root={root}",
                       *FAST, *([] if logger else ["~logger"]), *overrides],
        )  # fmt: skip


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_every_experiment_trains(name, tmp_path, tiny_dataset, tiny_dress_dataset):
    from garmentnet.tasks.train import train

    root = tiny_dress_dataset if name.startswith("t2") else tiny_dataset
    summary = train(
        train_cfg(
            tmp_path,
            root,
            [f"experiment={name}", "callbacks.model_checkpoint.save_weights_only=true"],
        )
    )
    assert summary["experiment"] == name
    assert Path(summary["best_ckpt"]).is_file() and Path(summary["last_ckpt"]).is_file()
    assert summary["global_step"] == 2
    assert torch.isfinite(torch.tensor(summary["metrics"]["val/mse_mm2"]))
    ckpt = torch.load(summary["best_ckpt"], weights_only=True)
    assert ckpt["hyper_parameters"]["config"]["experiment_name"] == name


def test_flatten_head_pca(tmp_path, tiny_dataset):
    """The paper's flatten head, in the PCA space (small output: fast)."""
    from garmentnet.tasks.train import train

    summary = train(
        train_cfg(
            tmp_path,
            tiny_dataset,
            ["experiment=t1_gfg_pca", "model.head=flatten", "media_every_n_epochs=1"],
            logger=True,
        )
    )
    ckpt = torch.load(summary["best_ckpt"], weights_only=True)
    assert ckpt["hyper_parameters"]["model"]["head"] == "flatten"
    n_comp = ckpt["hyper_parameters"]["n_components"]
    assert (
        summary["params"] > 512 * 16 * n_comp
    )  # the dense layer on the flattened 512x4x4 conv output
    events = list((tmp_path / "run" / "tensorboard").glob("events.out.tfevents.*"))
    assert events, "TensorBoard events written"
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    acc = EventAccumulator(str(events[0].parent))
    acc.Reload()
    tags = acc.Tags()
    assert {"val/inputs", "val/mesh_pred_vs_gt"} <= set(tags["images"])
    assert (
        "train/loss" in tags["scalars"]
        and "val/mse_mm2" in tags["scalars"]
        and "val/ncs" in tags["scalars"]
    )
    assert any(t.startswith("val/mesh_pred") for t in tags["tensors"])


@pytest.mark.slow
def test_flatten_head_full_space(tmp_path, tiny_dataset):
    """The paper's full-space model (~159 M parameters): one step trains."""
    from garmentnet.tasks.train import train

    summary = train(train_cfg(tmp_path, tiny_dataset, [
        "experiment=t1_gfg_full", "model.head=flatten", "trainer.limit_train_batches=1",
        "data.batch_size=2", "callbacks.model_checkpoint.save_weights_only=true", "callbacks.model_checkpoint.save_last=false",
    ]))  # fmt: skip
    assert summary["params"] > 150e6 and summary["global_step"] == 1
    assert Path(summary["best_ckpt"]).is_file()


def test_resume_from_last(tmp_path, tiny_dataset):
    from garmentnet.tasks.train import train

    first = train(train_cfg(tmp_path, tiny_dataset, []))
    assert first["resumed_from"] is None and first["global_step"] == 2
    second = train(train_cfg(tmp_path, tiny_dataset, ["trainer.max_epochs=2"]))
    assert second["resumed_from"] == str(tmp_path / "run" / "checkpoints" / "last.ckpt")
    assert second["global_step"] == 4 and second["epochs"] == 2
    fresh = train(train_cfg(tmp_path, tiny_dataset, ["trainer.max_epochs=3", "resume=false"]))
    assert fresh["resumed_from"] is None and fresh["global_step"] == 6


def test_a_finished_run_is_skipped_only_with_the_same_config(tmp_path, tiny_dataset):
    from garmentnet.tasks.train import train

    first = train(train_cfg(tmp_path, tiny_dataset, []))
    best = Path(first["best_ckpt"])
    stamp = best.stat().st_mtime_ns
    again = train(train_cfg(tmp_path, tiny_dataset, ["skip_finished=true"]))
    assert again == first and best.stat().st_mtime_ns == stamp  # same summary, nothing rewritten
    longer = train(
        train_cfg(tmp_path, tiny_dataset, ["skip_finished=true", "trainer.max_epochs=2"])
    )
    assert longer["config_sha"] != first["config_sha"] and longer["epochs"] == 2
    best.unlink()  # a summary whose checkpoint is gone is not a finished run
    redone = train(
        train_cfg(
            tmp_path, tiny_dataset, ["skip_finished=true", "trainer.max_epochs=2", "resume=false"]
        )
    )
    assert redone["resumed_from"] is None and Path(redone["best_ckpt"]).is_file()


@pytest.mark.slow
def test_ddp_sim_two_cpu_processes(tmp_path, tiny_dataset):
    env = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
    run = tmp_path / "ddp"
    args = [sys.executable, str(REPO / "train.py"), "trainer=ddp_sim", f"data.root={tiny_dataset}",
            f"hydra.run.dir={run}", f"paths.root_dir={tmp_path}", *FAST, "~logger"]  # fmt: skip
    proc = subprocess.run(args, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "GLOBAL_RANK: 1" in proc.stdout + proc.stderr  # two processes took part
    ckpts = sorted(p.name for p in (run / "checkpoints").glob("*.ckpt"))
    assert ckpts == ["best.ckpt", "last.ckpt"]  # one checkpoint (+ last), written by rank 0 only
    from garmentnet.checkpoint import load

    assert load(run / "checkpoints" / "best.ckpt").hparams.num_vertices > 0


def test_each_lightning_line_is_printed_once(tmp_path, tiny_dataset):
    run = tmp_path / "run"
    args = [sys.executable, str(REPO / "train.py"), f"data.root={tiny_dataset}",
            f"hydra.run.dir={run}", f"paths.root_dir={tmp_path}", *FAST, "~logger"]  # fmt: skip
    env = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
    proc = subprocess.run(args, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = proc.stdout + proc.stderr
    assert out.count("GPU available") == 1, out  # Lightning's handler and Hydra's printed it twice
    assert "Tip:" not in out
    assert (run / "train.log").read_text().count("GPU available") == 1


def test_a_fusion_model_fed_one_view_is_refused(tmp_path, tiny_dataset):
    from garmentnet.errors import UserError
    from garmentnet.tasks.train import train

    with pytest.raises(UserError, match="add views=front\\+back"):
        train(train_cfg(tmp_path, tiny_dataset, ["model=twoview", "loss=normals"]))
