"""Throughput and latency of the SqueezeNet regressors on this machine's CPU.

Training: batch 64, Adam, synthetic tensors of the real shapes (images (64, 1, 3, 64, 64),
T-shirt vertices (64, 6436, 3) or 1000 PCA coefficients) — a benchmark, not a dataset.
Inference: batch 1, ``torch.inference_mode``. Medians (and best) over timed steps after
warm-up; the targets are judged on the medians.

    python bench/bench_models.py            # writes bench/results/models.json
    python bench/bench_models.py --quick    # fewer steps, for a smoke run

Targets (issue): pooled head training >= 150 samples/s, batch-1 inference <= 10 ms; the
paper-faithful flatten head is reported beside them. Timings on a shared machine depend on
its load, which is recorded with them.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import statistics
import sys
import time
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from benchlib import machine_info

from garmentnet.losses import vertex_mse, weighted_pca_l1  # noqa: E402
from garmentnet.models import SqueezeNetRegressor, count_parameters, size_mb  # noqa: E402

N_VERTICES = 6436  # the T-shirt (newton unisex_shirt), the paper's resolution
N_PCA = 1000
BATCH = 64
TARGETS = {"train_samples_per_s_min": 150.0, "infer_ms_max": 10.0}

CASES = [  # (name, head, out_dim, fused Adam)
    ("squeezenet-pooled-full", "pooled", 3 * N_VERTICES, False),
    ("squeezenet-flatten-full", "flatten", 3 * N_VERTICES, False),
    # The default (foreach) Adam step over 159 M parameters costs as much as forward+backward;
    # the fused CPU kernel shows how much of the flatten head's cost is the optimizer.
    ("squeezenet-flatten-full-fusedadam", "flatten", 3 * N_VERTICES, True),
    ("squeezenet-flatten-pca", "flatten", N_PCA, False),
]


def time_train(
    model: torch.nn.Module, out_dim: int, warmup: int, steps: int, *, fused: bool = False
) -> list[float]:
    model.train()
    opt = torch.optim.Adam(model.parameters(), lr=1e-4, fused=fused or None)
    x = torch.rand(BATCH, 1, 3, 64, 64)
    y = torch.randn(BATCH, out_dim) * 0.1
    w = torch.softmax(torch.randn(out_dim), 0)  # stands in for PCA variance ratios

    def loss_fn(pred: torch.Tensor) -> torch.Tensor:
        if out_dim == 3 * N_VERTICES:
            return vertex_mse(pred.view(BATCH, -1, 3), y.view(BATCH, -1, 3))
        return weighted_pca_l1(pred, y, w)

    times = []
    for i in range(warmup + steps):
        t0 = time.perf_counter()
        opt.zero_grad(set_to_none=True)
        loss_fn(model(x)).backward()
        opt.step()
        if i >= warmup:
            times.append(time.perf_counter() - t0)
    return times


def time_infer(model: torch.nn.Module, warmup: int, steps: int) -> list[float]:
    model.eval()
    x = torch.rand(1, 1, 3, 64, 64)
    times = []
    with torch.inference_mode():
        for i in range(warmup + steps):
            t0 = time.perf_counter()
            model(x)
            if i >= warmup:
                times.append(time.perf_counter() - t0)
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="few steps (smoke run)")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--only", default="", help="run the cases whose name contains this")
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results/models.json")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)

    load_before = os.getloadavg()
    results = []
    for name, head, out_dim, fused in CASES:
        if args.only not in name:
            continue
        model = SqueezeNetRegressor(out_dim, head=head)
        big = head == "flatten" and out_dim > N_PCA
        train_steps = (2 if args.quick else 4) if big else (3 if args.quick else 12)
        train = time_train(model, out_dim, warmup=2, steps=train_steps, fused=fused)
        infer = time_infer(model, warmup=5, steps=10 if args.quick else 30)
        row = {
            "name": name,
            "head": head,
            "out_dim": out_dim,
            "parameters": count_parameters(model),
            "size_mb": round(size_mb(model), 1),
            "optimizer": "Adam(fused)" if fused else "Adam",
            "train_batch": BATCH,
            "train_steps_timed": len(train),
            "train_samples_per_s": round(BATCH / statistics.median(train), 1),
            "train_samples_per_s_best": round(BATCH / min(train), 1),
            "infer_batch": 1,
            "infer_ms_median": round(1e3 * statistics.median(infer), 2),
            "infer_ms_min": round(1e3 * min(infer), 2),
            "loadavg_1min_after": round(os.getloadavg()[0], 2),
        }
        if head == "pooled":
            row["meets_targets"] = (
                row["train_samples_per_s"] >= TARGETS["train_samples_per_s_min"]
                and row["infer_ms_median"] <= TARGETS["infer_ms_max"]
            )
        results.append(row)
        print(json.dumps(row), flush=True)
        del model

    report = {
        "benchmark": "bench/bench_models.py",
        "date_utc": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
        "machine": machine_info(load_before),
        "torch": torch.__version__,
        "torch_threads": torch.get_num_threads(),
        "quick": args.quick,
        "size_unit": "MB = 1e6 bytes, fp32",
        "targets": TARGETS,
        "results": results,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=2) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
