"""Result rows -> ``results.csv`` and ``results.md`` laid out like DeepGarment's Tables 1 and 2.

One row per evaluated checkpoint, with exactly :data:`COLUMNS`. :func:`row_label` names a row the
way the paper does ("GfG-MSE+normals viewMaxPool two views"); :func:`markdown` puts the rows of
the T-shirt into Table 1 and those of the dress into Table 2 in the paper's order (a paper row
without a result shows "—"), followed by any further rows (baselines, other heads).
MSE is in mm², NCS is the mean cosine similarity of face normals; both mean ± std over the
evaluated split.
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Iterable, Mapping
from pathlib import Path

from garmentnet.atomic import atomic_write_text

__all__ = [
    "COLUMNS",
    "below_baselines",
    "PAPER_NUMBERS",
    "PAPER_ROWS",
    "PER_SAMPLE_COLUMNS",
    "TABLES",
    "loss_name",
    "markdown",
    "model_name",
    "row_label",
    "write_csv",
    "write_markdown",
]

COLUMNS = (
    "experiment", "garment", "representation", "space", "model", "head", "views", "input",
    "loss", "split", "seed", "mse_mean", "mse_std", "ncs_mean", "ncs_std", "baseline_mse", "baseline_ncs",
    "knn_mse", "knn_ncs", "knn_k", "learned", "n_train", "draws",
    "n_test", "params", "size_mb", "ms_per_image", "timing_threads", "timing_runtime",
)  # fmt: skip
# ms_per_image: median batch-1 image -> offsets latency at timing_threads intra-op threads, in
# timing_runtime (what predict.py runs: onnxruntime on a CPU, torch for the flatten head).
# baseline_mse / baseline_ncs: the test MSE (mm²) and NCS of the input-blind prediction, the
# training mean of the model's target: the mean garment for GfG, the mean offset on the test
# frame's own body for GfB. knn_*: the mean target of the knn_k training samples nearest in raw
# pixels (k chosen on validation; garmentnet.eval.baselines). learned = 1 - mse / baseline_mse.
# A model must beat both baselines on both metrics to have read anything from its image.
# seed: the training seed (initialization and data order; the split's own seed is data.seed, the
# same for every run of a reproduction, so all seeds of a row see the same test samples).
# n_train / n_test count images; draws: renders per simulated frame (render.draws), so a split
# holds n_train / draws distinct meshes.

# per_sample.csv: one line per evaluated test sample and checkpoint (the paired comparisons of
# garmentnet.eval.conclusions use them: every row of a split sees the same samples).
PER_SAMPLE_COLUMNS = (
    "experiment", "garment", "split", "head", "seed", "index", "sequence", "mse_mm2", "ncs",
)  # fmt: skip

TABLES = {"tshirt": "Table 1 (T-shirt)", "dress": "Table 2 (Dress)"}

# The paper's Tables 1 and 2 as printed (Daněřek et al. 2017, Tables 1 and 2):
# row -> ((MSE mean, std) mm², (NCS mean, std)) over its own test set (~100k T-shirt and ~15k dress
# frames of ARCSim cloth, a 90/10 random split). Another dataset: orderings transfer, values not.
PAPER_NUMBERS = {
    "tshirt": {
        "GfG-PCA frontal": ((507.140, 781.390), (0.903, 0.049)),
        "GfG-MSE full frontal": ((342.164, 522.742), (0.906, 0.040)),
        "GfG-MSE full frontal silhouettes": ((496.308, 765.161), (0.901, 0.047)),
        "GfG-MSE+normals full frontal": ((331.327, 557.942), (0.916, 0.044)),
        "GfG-MSE+normalsExp full frontal": ((345.163, 607.051), (0.921, 0.046)),
        "GfG-MSE+normals viewMaxPool two views": ((323.168, 472.058), (0.917, 0.041)),
        "GfB-MSE full frontal": ((81.037, 205.640), (0.908, 0.048)),
        "GfB-MSE+normals full frontal": ((95.299, 194.844), (0.900, 0.052)),
    },
    "dress": {
        "GfG-MSE full frontal": ((294.487, 303.214), (0.937, 0.043)),
        "GfG-MSE full frontal silhouettes": ((376.824, 387.903), (0.925, 0.052)),
        "GfG-MSE+normals full frontal": ((297.833, 318.009), (0.946, 0.040)),
        "GfG-MSE+normals viewConcat two views": ((185.926, 222.316), (0.965, 0.026)),
    },
}
PAPER_ROWS = {garment: list(rows) for garment, rows in PAPER_NUMBERS.items()}


def model_name(model_cfg: Mapping) -> str:
    """``squeezenet`` | ``late_fusion_max`` | ``late_fusion_concat`` | ``channel_concat``."""
    target = str(model_cfg.get("_target_", "")).rsplit(".", 1)[-1]
    if target == "LateFusionRegressor":
        return f"late_fusion_{model_cfg.get('pooling', 'max')}"
    if target == "ChannelConcatRegressor":
        return "channel_concat"
    if target == "SqueezeNetRegressor":
        return "squeezenet"
    return target or "unknown"


def loss_name(loss_cfg: Mapping) -> str:
    """``mse`` | ``mse+normals`` | ``mse+normals_exp`` | ``pca`` (+ further terms by name)."""
    parts = []
    for name, term in (loss_cfg.get("terms") or {}).items():
        target = str((term.get("module") or {}).get("_target_", "")).rsplit(".", 1)[-1]
        if target == "VertexMSE":
            parts.append("mse")
        elif target == "WeightedPCAL1":
            parts.append("pca")
        elif target == "NormalTerm":
            exponent = int((term.get("module") or {}).get("exponent", 1))
            parts.append("normals" if exponent == 1 else "normals_exp")
        else:
            parts.append(str(name))
    return "+".join(parts) or "unknown"


def row_label(row: Mapping) -> str:
    """The paper's name for a row, e.g. ``GfG-MSE+normals viewMaxPool two views``."""
    # gfb is the paper's GfB (each frame's closest body vertex); this project's anchors, a
    # fixed blend of body vertices and one fixed anchor per vertex, are labelled apart so they
    # never take the paper's slot
    rep = {
        "gfg": "GfG",
        "gfb": "GfB",
        "gfb_blend": "GfB(blend)",
        "gfb_fixed": "GfB(one anchor)",
    }.get(str(row.get("representation")), str(row.get("representation")))
    loss = str(row.get("loss", ""))
    terms = loss.split("+")
    head = "PCA" if row.get("space") == "pca" or "pca" in terms else "MSE"
    if "normals" in terms:
        head += "+normals"
    if "normals_exp" in terms:
        head += "+normalsExp"
    two = str(row.get("views")) == "front+back"
    if two:
        fusion = {
            "late_fusion_max": "viewMaxPool",
            "late_fusion_concat": "viewConcat",
            "channel_concat": "channelConcat",
        }.get(str(row.get("model")), str(row.get("model")))
        where = f"{fusion} two views"
    else:
        where = "frontal" if row.get("space") == "pca" else "full frontal"
        if str(row.get("views")) == "back":
            where = where.replace("frontal", "back view")
    if row.get("input") == "silhouette":
        where += " silhouettes"
    return f"{rep}-{head} {where}"


def _fmt(mean, std, digits: int) -> str:
    try:
        return f"{float(mean):.{digits}f} ± {float(std):.{digits}f}"
    except (TypeError, ValueError):
        return "—"


def _num(x, spec: str) -> str:
    try:
        return format(float(x), spec)
    except (TypeError, ValueError):
        return "—"


def _value(r: Mapping, key: str) -> float:
    """A row's number (CSV strings and floats alike); NaN when the row lacks it."""
    try:
        return float(r[key])
    except (KeyError, TypeError, ValueError):
        return float("nan")


def below_baselines(r: Mapping) -> list[str]:
    """The baselines (``blind``, ``k-NN``) a row fails to beat on MSE or NCS (flagged in the
    tables); a baseline an older CSV lacks is not judged."""
    mse, ncs = _value(r, "mse_mean"), _value(r, "ncs_mean")
    fails = []
    for name, m, c in (("blind", "baseline_mse", "baseline_ncs"), ("k-NN", "knn_mse", "knn_ncs")):
        if mse >= _value(r, m) or ncs <= _value(r, c):  # NaN compares False: not judged
            fails.append(name)
    return fails


def _baselines(r: Mapping) -> str:
    """``5078 / 3894 mm², 0.885 / 0.901`` and a bold flag when the row does not beat one."""
    values = [_value(r, k) for k in ("baseline_mse", "knn_mse", "baseline_ncs", "knn_ncs")]
    if any(v != v for v in values):
        return "—"
    text = f"{values[0]:.0f} / {values[1]:.0f} mm², {values[2]:.3f} / {values[3]:.3f}"
    return f"{text} **below a baseline**" if below_baselines(r) else text


def _timing(r: Mapping) -> str:
    """``2.93 (1 thread, onnxruntime)``; rows from before the columns existed show the ms alone."""
    ms = _num(r.get("ms_per_image"), ".2f")
    threads, runtime = r.get("timing_threads"), r.get("timing_runtime")
    if threads in (None, "") or runtime in (None, ""):
        return ms
    unit = "thread" if str(threads) == "1" else "threads"
    return f"{ms} ({threads} {unit}, {runtime})"


def markdown(rows: Iterable[Mapping], *, title: str = "garmentnet results") -> str:
    """Tables 1 and 2 (paper row order) plus any other rows, as markdown."""
    rows = list(rows)
    out = [
        f"# {title}",
        "",
        "Vertex MSE in mm² and NCS (cosine similarity of face normals), mean ± std over the test split.",
        "ms/image: median batch-1 latency at the stated intra-op threads, in the runtime"
        " predict.py uses (ONNX Runtime on a CPU, torch for the flatten head).",
        "",
    ]
    header = (
        "| | experiment | head | MSE (mm²) | NCS | blind / k-NN MSE, NCS | n_test | params "
        "| size (MB) | ms/image |"
    )
    rule = "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"

    def line(label: str, r: Mapping | None) -> str:
        if r is None:
            return f"| {label} | — | — | — | — | — | — | — | — | — |"
        return (
            f"| {label} | {r.get('experiment', '')} | {r.get('head', '')} | {_fmt(r['mse_mean'], r['mse_std'], 1)} | "
            f"{_fmt(r['ncs_mean'], r['ncs_std'], 4)} | {_baselines(r)} | {r.get('n_test', '')} | "
            f"{_num(r.get('params'), ',.0f')} | "
            f"{_num(r.get('size_mb'), '.1f')} | {_timing(r)} |"
        )

    used: set[int] = set()
    garments = list(PAPER_ROWS) + sorted({str(r.get("garment")) for r in rows} - set(PAPER_ROWS))
    for garment in garments:
        mine = [(i, r) for i, r in enumerate(rows) if str(r.get("garment")) == garment]
        if not mine and garment not in PAPER_ROWS:
            continue
        out += [f"## {TABLES.get(garment, f'Other garment: {garment}')}", "", header, rule]
        for label in PAPER_ROWS.get(garment, []):
            hits = [(i, r) for i, r in mine if row_label(r) == label and i not in used]
            # the paper's models use the flatten head: prefer it for the paper row
            hits.sort(key=lambda ir: (ir[1].get("head") != "flatten", ir[0]))
            if hits:
                used.add(hits[0][0])
                out.append(line(label, hits[0][1]))
            else:
                out.append(line(label, None))
        extra = [(i, r) for i, r in mine if i not in used]
        if extra:
            if PAPER_ROWS.get(garment):
                out.append("| *not in the paper / further runs* | | | | | | | | |")
            for i, r in extra:
                used.add(i)
                out.append(line(row_label(r), r))
        out.append("")
    return "\n".join(out).rstrip() + "\n"


def write_csv(
    rows: Iterable[Mapping], path: str | os.PathLike, *, columns: tuple[str, ...] = COLUMNS
) -> Path:
    """``rows`` with exactly ``columns`` (missing keys empty), written atomically."""
    buf = io.StringIO()
    writer = csv.DictWriter(
        buf, fieldnames=list(columns), extrasaction="ignore", lineterminator="\n"
    )
    writer.writeheader()
    for r in rows:
        writer.writerow({k: r.get(k, "") for k in columns})
    return atomic_write_text(path, buf.getvalue())


def write_markdown(rows: Iterable[Mapping], path: str | os.PathLike, **kwargs) -> Path:
    return atomic_write_text(path, markdown(rows, **kwargs))
