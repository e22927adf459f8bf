"""The compact head's learning rate on the reproduction's larger T-shirt set: does it learn?

The first `make reproduce` on the 5,000-frame set (2026-12-24) found `t1_gfg_full` with the
compact head at the one-cycle peak lr 10⁻³ stuck at its input-blind validation MSE from the
second epoch on: every image gave the same garment (the trunk's features no longer varied with
the input: dead ReLUs, SqueezeNet has no normalization), while the channel-concat row, whose
experiment sets 3·10⁻⁴, kept learning. This trains the main row (compact head, GfG-MSE, random
split) under each variant of :data:`VARIANTS` and two seeds, two runs side by side at one thread
each, and records each run's validation curve, its best validation MSE over the blind one, and
whether it collapsed (best ≥ 0.97 × blind: the net predicts the mean).

    python bench/bench_repro_lr.py [--data datasets/tshirt-repro] [--epochs 10] [--long 30]

Writes bench/results/repro_lr.json (and the block in docs/performance.md); runs go to
logs/bench/repro_lr/<variant>_s<seed>/ and a finished one is not rerun.
"""

from __future__ import annotations

import argparse
import os
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from bench_recipe import blind_val_mse, run_variant
from benchlib import machine_info

REPO = Path(__file__).resolve().parents[1]
COMPACT = ["model=squeezenet_compact", "data.batch_size=32", "scheduler=onecycle"]
VARIANTS = {
    "lr 1e-3 (the default)": [*COMPACT, "optimizer.lr=1e-3"],
    "lr 3e-4": [*COMPACT, "optimizer.lr=3e-4"],
    "lr 1e-3, gradient clip 1": [*COMPACT, "optimizer.lr=1e-3", "+trainer.gradient_clip_val=1.0"],
}
SEEDS = (1, 2)
# --long: the clipped variant for LONG epochs on both splits (seed 1): how many steps the main
# row needs, the budget question of the reproduction
LONG = "lr 1e-3, gradient clip 1"
SPLITS = {"random": ["data.split=random", "data.test_fraction=0.1"],
          "sequence": ["data.split=sequence", "data.test_fraction=0.2"]}  # fmt: skip
COLLAPSED = 0.97  # best val MSE over blind at or above this: the prediction is the mean


def doc_block(result: dict) -> str:
    """The docs' table of this JSON."""
    blind = result["blind_val_mse_mm2"]
    lines = [
        f"Measured by `bench/bench_repro_lr.py` ({result['machine']['cpu']}, "
        f"{result['machine']['logical_cpus']} logical CPUs, {result['date']}): `t1_gfg_full` "
        f"with the compact head on `{result['data']}` (random split), {result['epochs']} epochs "
        f"of {result['steps_per_epoch']} optimizer steps, input-blind validation MSE "
        f"{blind:.0f} mm².",
        "",
        "| variant | seed | best val MSE (mm²) | / blind | val NCS there | collapsed |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for name, runs in result["variants"].items():
        for seed, v in runs.items():
            lines.append(
                f"| {name} | {seed} | {v['best']['val_mse_mm2']:.0f} | {v['best_over_blind']:.2f} "
                f"| {v['best']['val_ncs']:.3f} | {'**yes**' if v['collapsed'] else 'no'} |"
            )
    long = result.get("long") or {}
    if long:
        lines += ["", f"{LONG}, seed 1, {long['epochs']} epochs, validation MSE / blind after "
                  "every fifth epoch:", "",
                  "| split | blind val MSE (mm²) | " + " | ".join(
                      f"epoch {e}" for e in long["marks"]) + " | best |",
                  "| --- | --- | " + " | ".join("---" for _ in long["marks"]) + " | --- |"]  # fmt: skip
        for split, v in long["splits"].items():
            curve = {c["epoch"] + 1: c["val_mse_mm2"] for c in v["curve"]}
            cells = [f"{curve[e] / v['blind']:.2f}" if e in curve else "—" for e in long["marks"]]
            lines.append(f"| {split} | {v['blind']:.0f} | " + " | ".join(cells)
                         + f" | {v['best']['val_mse_mm2'] / v['blind']:.2f} |")  # fmt: skip
    return "\n".join(lines)


def long_runs(data: str, epochs: int, out: Path) -> dict:
    """The clipped variant for ``epochs`` on both splits, side by side, with each split's blind."""

    def train(split):
        overrides = [*VARIANTS[LONG], "seed=1", "data.seed=42", *SPLITS[split]]
        return split, run_variant(f"long_{split}_e{epochs}", overrides, data, epochs, out)

    with ThreadPoolExecutor(2) as pool:
        runs = dict(pool.map(train, SPLITS))
    for split, v in runs.items():
        v["blind"] = round(blind_val_mse(str(REPO / data), ("data.seed=42", *SPLITS[split])), 1)
    return {"epochs": epochs, "marks": list(range(5, epochs + 1, 5)), "splits": runs}


def main() -> None:
    from datetime import date

    from garmentnet.doc_blocks import publish

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--data", default="datasets/tshirt-repro")
    p.add_argument("--epochs", type=int, default=10)
    p.add_argument("--out", default="logs/bench/repro_lr")
    p.add_argument("--long", type=int, default=0, help="epochs of the long runs (0: none)")
    a = p.parse_args()
    os.environ.update(OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")  # two runs of one thread
    out = REPO / a.out
    jobs = [(name, seed) for name in VARIANTS for seed in SEEDS]

    def train(job):
        name, seed = job
        tag = "".join(c if c.isalnum() else "_" for c in name) + f"_s{seed}"
        # the split fixed as in make reproduce (data.seed=42): the seed sets the init and order
        overrides = [*VARIANTS[name], f"seed={seed}", "data.seed=42"]
        return job, run_variant(tag, overrides, a.data, a.epochs, out)

    with ThreadPoolExecutor(2) as pool:
        runs = list(pool.map(train, jobs))
    blind = blind_val_mse(str(REPO / a.data))  # train.py runs in REPO; this process may not
    result = {"benchmark": "repro_lr", "machine": machine_info(os.getloadavg()),
              "date": date.today().isoformat(), "data": a.data, "epochs": a.epochs,
              "blind_val_mse_mm2": round(blind, 1), "variants": {}}  # fmt: skip
    for (name, seed), v in runs:
        v["best_over_blind"] = round(v["best"]["val_mse_mm2"] / blind, 3)
        v["collapsed"] = v["best_over_blind"] >= COLLAPSED
        result["variants"].setdefault(name, {})[str(seed)] = v
    first = runs[0][1]["curve"]
    result["steps_per_epoch"] = first[0]["step"] if first else 0
    if a.long:
        result["long"] = long_runs(a.data, a.long, out)
    publish(result, REPO / "bench" / "results" / "repro_lr.json", doc_block(result),
            doc=REPO / "docs" / "performance.md", name="bench_repro_lr",
            writer="bench/bench_repro_lr.py")  # fmt: skip


if __name__ == "__main__":
    sys.exit(main())
