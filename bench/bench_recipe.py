"""Training recipe: validation curves of the paper's main row under the recipes considered.

Trains ``t1_gfg_full`` (SqueezeNet, flatten head, GfG-MSE, full space, frontal view) on one
dataset (default: the reproduction T-shirt set, random split) under each variant of
:data:`VARIANTS`, one after the other with the same seed, and records the validation MSE / NCS
after every epoch against optimizer steps and seconds, plus the input-blind MSE of the same
validation split (its first epoch's plateau is not a reliable stand-in). The choice in
``conf/scheduler/onecycle.yaml`` and ``scripts/reproduce.sh`` is read from this JSON.

    python bench/bench_recipe.py [--data datasets/tshirt-repro] [--epochs 20] [--only NAME ...]

Writes bench/results/recipe.json and docs/figures/training_recipe.png. Runs (checkpoints, CSV
logs) go to logs/bench/recipe/<variant>/; a variant whose metrics are there is not rerun.
"""

from __future__ import annotations

import argparse
import csv
import json
import subprocess
import sys
import time
from pathlib import Path

from benchlib import machine_info

from garmentnet.atomic import atomic_path, atomic_write_text

REPO = Path(__file__).resolve().parents[1]
# name -> train.py overrides; every variant trains the same number of epochs
VARIANTS = {
    "constant_b64": ["scheduler=constant", "data.batch_size=64", "data.augment=false"],
    "onecycle_b64": ["scheduler=onecycle", "data.batch_size=64", "data.augment=false"],
    "onecycle_b32": ["scheduler=onecycle", "data.batch_size=32", "data.augment=false"],
    # the augmentation runs on on-device batches: this one separates their speed from it
    "onecycle_b32_on_device": [
        "scheduler=onecycle",
        "data.batch_size=32",
        "data.augment=false",
        "data.on_device=true",
    ],  # fmt: skip
    "onecycle_b32_augment": ["scheduler=onecycle", "data.batch_size=32", "data.augment=true"],
    "onecycle_b64_augment": ["scheduler=onecycle", "data.batch_size=64", "data.augment=true"],
}


def run_variant(name: str, overrides: list[str], data: str, epochs: int, out: Path) -> dict:
    run = out / name
    metrics = run / "csv" / "version_0" / "metrics.csv"
    if not metrics.is_file():
        args = [sys.executable, str(REPO / "train.py"), "experiment=t1_gfg_full",
                f"data.root={data}", f"trainer.max_epochs={epochs}", "logger=csv",
                "logger.csv.name=csv", "+logger.csv.version=0", "callbacks=best_weights",
                "media_every_n_epochs=0", "trainer.enable_progress_bar=false",
                f"hydra.run.dir={run}", *overrides]  # fmt: skip
        start = time.perf_counter()
        subprocess.run(args, cwd=REPO, check=True, capture_output=True, text=True)
        (run / "seconds.txt").write_text(f"{time.perf_counter() - start:.1f}\n")
    rows = [r for r in csv.DictReader(open(metrics)) if r.get("val/mse_mm2")]
    seconds = float((run / "seconds.txt").read_text()) if (run / "seconds.txt").is_file() else None
    curve = [
        {"epoch": int(r["epoch"]), "step": int(r["step"]) + 1,
         "val_mse_mm2": round(float(r["val/mse_mm2"]), 1), "val_ncs": round(float(r["val/ncs"]), 4)}
        for r in rows
    ]  # fmt: skip
    best = min(curve, key=lambda c: c["val_mse_mm2"])
    return {"overrides": overrides, "seconds": seconds, "curve": curve, "best": best,
            "last": curve[-1]}  # fmt: skip


def blind_val_mse(data: str, overrides: tuple[str, ...] = ()) -> float:
    """The input-blind MSE on t1_gfg_full's validation split (training mean garment);
    ``overrides``: train.py overrides that choose the split (e.g. ``data.split=sequence``)."""
    import numpy as np
    from hydra import compose, initialize_config_dir
    from hydra.utils import instantiate

    from garmentnet.metrics import vertex_mse_mm2

    with initialize_config_dir(str(REPO / "conf"), version_base=None):
        cfg = compose(
            "train", overrides=["experiment=t1_gfg_full", f"data.root={data}", *overrides]
        )
    dm = instantiate(cfg.data)
    dm.setup("fit")
    import torch

    mean = torch.from_numpy(np.concatenate(list(dm.datasets["train"].offsets_blocks())).mean(0))
    val = [dm.datasets["val"][i] for i in range(len(dm.datasets["val"]))]
    gt = torch.stack([v["vertices"] for v in val])
    anchor = torch.stack([v["anchor"] for v in val])
    return float(vertex_mse_mm2(mean + anchor, gt).mean())


def figure(result: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for name, v in result["variants"].items():
        steps = [c["step"] for c in v["curve"]]
        axes[0].plot(steps, [c["val_mse_mm2"] for c in v["curve"]], label=name)
        axes[1].plot(steps, [c["val_ncs"] for c in v["curve"]], label=name)
    axes[0].axhline(result["blind_val_mse_mm2"], color="k", ls="--", lw=1, label="input-blind")
    axes[0].set(xlabel="optimizer steps", ylabel="validation MSE (mm²)")
    axes[1].set(xlabel="optimizer steps", ylabel="validation NCS")
    axes[0].legend(fontsize=7)
    fig.suptitle(f"t1_gfg_full on {Path(result['data']).name}: validation curves per recipe",
                 fontsize=10)  # fmt: skip
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=100)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--data", default="datasets/tshirt-repro")
    p.add_argument("--epochs", type=int, default=20)
    p.add_argument("--only", nargs="*", default=list(VARIANTS))
    p.add_argument("--out", default="logs/bench/recipe")
    a = p.parse_args()
    out = REPO / a.out
    import os

    result = {"machine": machine_info(os.getloadavg()), "data": a.data, "epochs": a.epochs,
              "blind_val_mse_mm2": round(blind_val_mse(a.data), 1), "variants": {}}  # fmt: skip
    for name in a.only:
        print(f"training {name} ...", flush=True)
        result["variants"][name] = run_variant(name, VARIANTS[name], a.data, a.epochs, out)
        v = result["variants"][name]
        print(f"  best val MSE {v['best']['val_mse_mm2']} at step {v['best']['step']}, "
              f"{v['seconds']} s", flush=True)  # fmt: skip
    for v in result["variants"].values():
        v["best_over_blind"] = round(v["best"]["val_mse_mm2"] / result["blind_val_mse_mm2"], 3)
    path = REPO / "bench" / "results" / "recipe.json"
    atomic_write_text(path, json.dumps(result, indent=2) + "\n")
    figure(result, REPO / "docs" / "figures" / "training_recipe.png")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
