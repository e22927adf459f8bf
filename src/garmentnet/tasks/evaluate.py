"""evaluate(cfg): checkpoints -> per-sample vertex MSE (mm²) and NCS -> results.csv / results.md.

For each checkpoint matched by ``ckpt_glob`` (one path or a glob; ``**`` recurses): load it
(``weights_only=True``), open its dataset (``data.root`` or the checkpoint's own
``data.root``), refuse a template that differs, rebuild the checkpoint's split and evaluate the
requested split (the test split by default). Outputs, each written under a temporary name and
renamed: ``results.csv`` (exactly :data:`garmentnet.eval.tables.COLUMNS`), ``results.md``
(Tables 1 and 2), ``results.json`` (rows plus checkpoint paths), and per checkpoint a heat map
of the mean per-vertex squared error on the template (``per_vertex_error_<NN>_<experiment>.png``).
The parameter counts of each checkpoint's model, and of the same model with either head, are
printed (the size check of the flatten head: ≈ 660 MB full space, ≈ 42 MB PCA).
"""

from __future__ import annotations

import glob as globlib
import json
import logging
import time
from pathlib import Path

import numpy as np
import torch
from omegaconf import DictConfig

from garmentnet.atomic import atomic_path, atomic_write_text

log = logging.getLogger(__name__)

__all__ = ["evaluate", "evaluate_checkpoint", "expand_checkpoints", "head_sizes", "time_batch1"]


def expand_checkpoints(pattern: str) -> list[Path]:
    """One path or a glob -> sorted checkpoint paths; a :class:`CheckpointError` if none."""
    from garmentnet.checkpoint import CheckpointError

    pattern = str(Path(str(pattern)).expanduser())
    if not globlib.has_magic(pattern):
        path = Path(pattern)
        if not path.is_file():
            raise CheckpointError(f"{path}: no such checkpoint file")
        return [path]
    paths = sorted(Path(p) for p in globlib.glob(pattern, recursive=True) if Path(p).is_file())
    if not paths:
        raise CheckpointError(f"{pattern}: no checkpoint matches")
    return paths


def head_sizes(module) -> dict[str, tuple[int, float]]:
    """Parameter count and fp32 MB of the module's network with each head (built on ``meta``)."""
    from garmentnet.build import build
    from garmentnet.models import HEADS, count_parameters, size_mb

    out = {}
    for head in HEADS:
        cfg = dict(module.hparams.model)
        cfg.pop("compile", None)  # a GarmentModule option, not a model argument
        cfg["head"] = head
        with torch.device("meta"):
            net = build(cfg, out_dim=module.out_dim)
        out[head] = (count_parameters(net), size_mb(net))
    return out


@torch.inference_mode()
def time_batch1(module, images: torch.Tensor, runs: int, *, threads: int = 1,
                runtime: str = "auto") -> tuple[float, str]:  # fmt: skip
    """Median batch-1 ms of image -> offsets in the runtime ``predict.py`` uses (``auto``: ONNX
    Runtime on a CPU except for the flatten head), at ``threads`` intra-op threads.

    A fixed thread count makes the figure reproducible on a shared machine: torch's default of
    every core oversubscribes as soon as another process runs (the flatten head measured
    365-378 ms there against 35 ms alone). Returns (ms, the runtime that ran)."""
    from garmentnet.infer.predictor import Predictor

    before = torch.get_num_threads()
    torch.set_num_threads(int(threads))
    try:
        device = next(module.parameters()).device
        predictor = Predictor(module, device=device, runtime=runtime, threads=int(threads))
        x = images[:1]
        for _ in range(3):
            predictor.offsets(x)
        times = []
        for _ in range(max(1, runs)):
            t = time.perf_counter()
            predictor.offsets(x)
            if x.is_cuda:
                torch.cuda.synchronize()
            times.append(time.perf_counter() - t)
    finally:
        torch.set_num_threads(before)
    return float(np.median(times) * 1000.0), predictor.runtime


def _mean(values: list, digits: int = 3):
    """Rounded mean of a list of per-sample tensors; ``""`` for none (a skipped baseline)."""
    return round(float(torch.cat(values).double().mean()), digits) if values else ""


def knn_reference(ds, splits: dict, h) -> tuple | None:
    """The k-NN baseline's training side for a checkpoint's split and inputs: (training image
    vectors, training offsets, k chosen on the validation split, {k: validation MSE}); ``None``
    when the training split would take more than 2 GB in memory (the columns stay empty)."""
    from garmentnet.data.dataset import GarmentDataset, sample_nbytes
    from garmentnet.eval.baselines import choose_k, flat_images

    if len(splits["train"]) * sample_nbytes(ds, int(h.num_views), h.representation) > 2e9:
        log.warning("k-NN baseline skipped: the training split does not fit in 2 GB")
        return None
    kw = dict(representation=h.representation, input=h.input, views=h.views, in_memory=True)
    parts = {}
    for name in ("train", "val"):
        d = GarmentDataset(ds, splits[name], **kw)
        parts[name] = (
            flat_images(d.fed_images(d.indices)),
            np.concatenate(list(d.offsets_blocks())),
        )
    k, scores = choose_k(*parts["train"], *parts["val"])
    return (*parts["train"], k, scores)


def data_root(cfg: DictConfig) -> str | None:
    """``data.root`` (the name train.py uses), or the deprecated ``data_root``."""
    root = (cfg.get("data") or {}).get("root")
    old = cfg.get("data_root")
    if old is not None:
        log.warning("data_root= is deprecated: use data.root=%s (the name train.py uses)", old)
        root = root or old
    return str(root) if root else None


def _checkpoint_splits(path: Path, module, cfg: DictConfig):
    """The checkpoint's dataset (``data.root`` or its own ``data.root``; its template checked)
    and its train/val/test split, rebuilt from its config."""
    from garmentnet.checkpoint import CheckpointError, check_template
    from garmentnet.data.datamodule import split_indices
    from garmentnet.data.format import open_dataset

    conf = module.hparams.config or {}
    data = conf.get("data", {})
    root = data_root(cfg) or data.get("root")
    if not root:
        raise CheckpointError(f"{path}: records no dataset root; pass data.root=DIR")
    ds = open_dataset(root)
    check_template(module, ds.template, where=root)
    splits = split_indices(
        ds,
        split=data.get("split", "random"),
        test_fraction=float(data.get("test_fraction", 0.1)),
        val=data.get("val", "holdout"),
        val_fraction=float(data.get("val_fraction", 0.1)),
        seed=int(data.get("seed", conf.get("seed", 0))),
    )
    return ds, splits


@torch.inference_mode()
def _score_split(module, loader, knn_all: torch.Tensor | None, n_keep: int):
    """Per-sample MSE and NCS of the model and of its baselines over ``loader``; the summed
    per-vertex squared error (n,) mm²; the first ``n_keep`` predictions; the first batch."""
    from garmentnet.metrics import ncs, vertex_mse_mm2

    device = next(module.parameters()).device
    faces = module.template_faces
    n = int(module.hparams.num_vertices)
    mse, cos, sq_sum = [], [], torch.zeros(n, dtype=torch.float64)
    # the input-blind baseline: the training mean of the model's target (normalized offsets 0)
    blind_offsets = module.normalizer.denormalize(torch.zeros(1, 3 * n, device=device))
    base = {"blind_mse": [], "blind_ncs": [], "knn_mse": [], "knn_ncs": []}
    seen, first, kept = 0, None, {"pred": [], "gt": []}
    for batch in loader:
        images = batch["images"].to(device)
        anchor = batch["anchor"].to(device)
        gt = batch["vertices"].to(device)
        if first is None:
            first = (images, anchor)
        pred = module.predict_vertices(images, anchor)
        mse.append(vertex_mse_mm2(pred, gt).cpu())
        cos.append(ncs(pred, gt, faces).cpu())
        blind = (blind_offsets + anchor).expand_as(gt)
        base["blind_mse"].append(vertex_mse_mm2(blind, gt).cpu())
        base["blind_ncs"].append(ncs(blind, gt, faces).cpu())
        if knn_all is not None:
            near = knn_all[seen : seen + len(gt)].to(device=device, dtype=gt.dtype) + anchor
            base["knn_mse"].append(vertex_mse_mm2(near, gt).cpu())
            base["knn_ncs"].append(ncs(near, gt, faces).cpu())
        seen += len(gt)
        sq_sum += ((pred - gt).square().sum(-1) * 1e6).sum(0).double().cpu()
        if sum(len(p) for p in kept["pred"]) < n_keep:
            kept["pred"].append(pred.cpu().numpy())
            kept["gt"].append(gt.cpu().numpy())
    return mse, cos, sq_sum, base, kept, first


def _std(t: torch.Tensor) -> float:
    return float(t.std(unbiased=False)) if len(t) > 1 else 0.0


def _result_row(path, module, splits, idx, mse_t, ncs_t, base, knn, timing, cfg) -> dict:
    """One results.csv row (``eval/tables.COLUMNS``) from the scores of one checkpoint."""
    from garmentnet.eval.tables import loss_name, model_name
    from garmentnet.models import count_parameters, size_mb

    h = module.hparams
    conf = h.config or {}
    data = conf.get("data", {})
    ms, runtime = timing
    return {
        "experiment": conf.get("experiment_name") or Path(path).parent.parent.name,
        "garment": h.garment,
        "representation": h.representation,
        "space": h.space,
        "model": model_name(h.model),
        "head": h.model.get("head", ""),
        "views": h.views,
        "input": h.input,
        "loss": loss_name(h.loss),
        "split": data.get("split", "random"),
        "seed": conf.get("seed", ""),
        "mse_mean": float(mse_t.mean()),
        "mse_std": _std(mse_t),
        "ncs_mean": float(ncs_t.mean()),
        "ncs_std": _std(ncs_t),
        "baseline_mse": _mean(base["blind_mse"]),
        "baseline_ncs": _mean(base["blind_ncs"], 4),
        "knn_mse": _mean(base["knn_mse"]),
        "knn_ncs": _mean(base["knn_ncs"], 4),
        "knn_k": "" if knn is None else int(knn[2]),
        "learned": round(1.0 - float(mse_t.mean()) / _mean(base["blind_mse"]), 4),
        "n_train": len(splits["train"]),
        "n_test": len(idx),
        "params": count_parameters(module.net),
        "size_mb": round(size_mb(module.net), 3),
        "ms_per_image": round(ms, 3),
        "timing_threads": int(cfg.get("timing_threads", 1)),
        "timing_runtime": runtime,
    }


def evaluate_checkpoint(path: Path, cfg: DictConfig) -> tuple[dict, np.ndarray, dict]:
    """One result row, the mean per-vertex squared error (n,) in mm², and the template."""
    from torch.utils.data import DataLoader

    from garmentnet.checkpoint import load
    from garmentnet.data.dataset import GarmentDataset, sample_nbytes

    device = torch.device(cfg.get("device", "cpu"))
    module = load(path, map_location="cpu").to(device)
    h = module.hparams
    ds, splits = _checkpoint_splits(path, module, cfg)
    which = str(cfg.get("split", "test"))
    if which not in splits:
        from garmentnet.errors import UserError

        raise UserError(f"split={which}: must be one of {sorted(splits)}")
    idx = splits[which]
    if cfg.get("limit"):
        idx = idx[: int(cfg.limit)]
    in_memory = len(idx) * sample_nbytes(ds, int(h.num_views), h.representation) < 2e9
    dataset = GarmentDataset(
        ds, idx, representation=h.representation, input=h.input, views=h.views, in_memory=in_memory
    )
    loader = DataLoader(dataset, batch_size=int(cfg.get("batch_size", 32)), shuffle=False)
    from garmentnet.eval.baselines import flat_images, knn_offsets

    knn = knn_reference(ds, splits, h)
    knn_all = None
    if knn is not None:
        knn_all = torch.from_numpy(
            knn_offsets(knn[0], knn[1], flat_images(dataset.fed_images(idx)), knn[2])
        )
    n_keep = int(cfg.get("samples", 0) or 0)
    mse, cos, sq_sum, base, kept, first = _score_split(module, loader, knn_all, n_keep)
    mse_t, ncs_t = torch.cat(mse).double(), torch.cat(cos).double()
    ms, runtime = time_batch1(
        module, first[0], int(cfg.get("timing_runs", 20)),
        threads=int(cfg.get("timing_threads", 1)), runtime=str(cfg.get("runtime", "auto")),
    )  # fmt: skip
    row = _result_row(path, module, splits, idx, mse_t, ncs_t, base, knn, (ms, runtime), cfg)
    row["draws"] = ds.draws  # n_train counts images: n_train / draws simulated frames
    template = {"vertices": ds.template["vertices"], "faces": ds.template["faces"]}
    info = {"module": module, **template}
    sequence = np.asarray(ds.arrays["sequence"].take(idx)).reshape(-1)
    info["per_sample"] = [
        {"experiment": row["experiment"], "garment": row["garment"], "split": row["split"],
         "head": row["head"], "seed": row["seed"], "index": int(i), "sequence": int(q), "mse_mm2": float(m), "ncs": float(c)}
        for i, q, m, c in zip(idx, sequence, mse_t.tolist(), ncs_t.tolist(), strict=True)
    ]  # fmt: skip
    if n_keep:
        take = idx[:n_keep]
        info["samples"] = {
            "index": take,
            "images": ds.arrays["images"].take(take),  # (k, V, 64, 64, 3) uint8, every view
            "pred": np.concatenate(kept["pred"])[:n_keep],
            "gt": np.concatenate(kept["gt"])[:n_keep],
            "faces": np.asarray(ds.template["faces"]),
        }
    return row, (sq_sum / max(len(idx), 1)).numpy(), info


def save_details(path: Path, per_vertex: np.ndarray, info: dict) -> Path:
    """The per-vertex error (n,) mm², the template and the kept test samples (images, GT and
    predicted vertices) of one checkpoint, for figures drawn later (``garmentnet.eval.report``)."""

    arrays = {
        "per_vertex_mse": per_vertex.astype(np.float32),
        "template_vertices": np.asarray(info["vertices"], np.float32),
        "faces": np.asarray(info["faces"], np.int32),
    }
    for key, value in (info.get("samples") or {}).items():
        if key != "faces":
            arrays[f"sample_{key}"] = np.asarray(value)
    with atomic_path(path) as tmp:
        np.savez_compressed(tmp, **arrays)
    return path


def evaluate(cfg: DictConfig) -> dict:
    from omegaconf import OmegaConf

    from garmentnet.eval.figures import per_vertex_error_figure, save_figure
    from garmentnet.eval.tables import (
        PER_SAMPLE_COLUMNS,
        markdown,
        row_label,
        write_csv,
    )

    if OmegaConf.is_missing(cfg, "ckpt_glob") or not cfg.ckpt_glob:
        from garmentnet.errors import UserError

        raise UserError(
            "ckpt_glob: missing; pass ckpt_glob=CHECKPOINT or ckpt_glob='logs/**/best.ckpt'"
        )
    paths = expand_checkpoints(cfg.ckpt_glob)
    out_dir = Path(cfg.get("out_dir") or cfg.paths.output_dir).expanduser()
    out_dir.mkdir(parents=True, exist_ok=True)
    rows, extras, per_sample = [], [], []
    for i, path in enumerate(paths):
        started = time.perf_counter()
        row, per_vertex, info = evaluate_checkpoint(path, cfg)
        sizes = head_sizes(info["module"])
        sizes_txt = ", ".join(f"{k} head {n:,} ({mb:.1f} MB)" for k, (n, mb) in sizes.items())
        print(
            f"{path}: {row['experiment']} [{row_label(row)}] {row['model']}/{row['head']}: "
            f"{row['params']:,} parameters ({row['size_mb']:.1f} MB); this model with {sizes_txt}; "
            f"MSE {row['mse_mean']:.2f} ± {row['mse_std']:.2f} mm², NCS {row['ncs_mean']:.4f} ± {row['ncs_std']:.4f} "
            f"on {row['n_test']} samples, {row['ms_per_image']:.2f} ms/image",
            flush=True,
        )
        figure = None
        name = "".join(c if c.isalnum() or c in "-_" else "_" for c in str(row["experiment"]))
        details = save_details(out_dir / f"details_{i:02d}_{name}.npz", per_vertex, info)
        if cfg.get("figures", True):
            figure = out_dir / f"per_vertex_error_{i:02d}_{name}.png"
            fig = per_vertex_error_figure(
                info["vertices"], info["faces"], per_vertex,
                title=f"{row['experiment']}: {row_label(row)} — mean per-vertex squared error (mm²)",
            )  # fmt: skip
            save_figure(fig, figure)
        rows.append(row)
        per_sample += info["per_sample"]
        extras.append(
            {
                **row,
                "label": row_label(row),
                "checkpoint": str(path),
                "figure": str(figure) if figure else None,
                "details": str(details),
                "head_sizes": {k: {"params": n, "size_mb": mb} for k, (n, mb) in sizes.items()},
                "seconds": time.perf_counter() - started,
            }
        )
    csv_path = write_csv(rows, out_dir / "results.csv")
    write_csv(per_sample, out_dir / "per_sample.csv", columns=PER_SAMPLE_COLUMNS)
    md_path = atomic_write_text(out_dir / "results.md", markdown(rows))
    json_path = atomic_write_text(
        out_dir / "results.json", json.dumps(extras, indent=2, default=str)
    )
    print(f"results: {csv_path} {md_path}", flush=True)
    return {
        "rows": rows,
        "csv": str(csv_path),
        "md": str(md_path),
        "json": str(json_path),
        "out_dir": str(out_dir),
    }
