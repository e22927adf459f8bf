"""``docs/results.md`` from ``evaluate.py``'s outputs: Tables 1 and 2 on a random and a
sequence-level split, the paper's conclusions checked one by one, and figures.

    python -m garmentnet.eval.report --eval-dir logs/reproduce/repro/eval --docs docs

Reads ``<eval-dir>/<split>/results.csv`` (numbers) and ``results.json`` (where each row's
``details_*.npz`` is) for each split, and writes, each under a temporary name then renamed:

- ``<docs>/results/<split>.csv`` and ``<split>_per_sample.csv``: the evaluate CSVs the page
  quotes, copied unchanged;
- ``<docs>/results/comparisons.csv``: every difference the conclusions quote;
- ``<docs>/results/figures/``: per-vertex error of the best and worst row per garment, and test
  samples (input views, ground truth, predictions) side by side;
- ``<docs>/results.md``.

The verdict rules live in :mod:`garmentnet.eval.conclusions`; the page's prose in
:mod:`garmentnet.eval.report_text`.
"""

from __future__ import annotations

import argparse
import csv
import functools
import json
import sys
from pathlib import Path

import numpy as np

from garmentnet.atomic import atomic_write_text, copy_atomic
from garmentnet.eval.conclusions import check_all
from garmentnet.eval.figures import draw_mesh, save_figure
from garmentnet.eval.report_run import read_run
from garmentnet.eval.seeds import pool_rows, pool_samples
from garmentnet.eval.tables import below_baselines, row_label

SPLITS = ("random", "sequence")
GARMENTS = {"tshirt": "T-shirt", "dress": "dress"}

__all__ = ["SPLITS", "build_report", "load_split", "main"]


def load_split(eval_dir: Path, split: str) -> list[dict]:
    """Rows of ``<eval_dir>/<split>/results.csv`` (numbers as floats), each with its details path."""
    csv_path = eval_dir / split / "results.csv"
    if not csv_path.is_file():
        raise FileNotFoundError(f"{csv_path}: no such file (run evaluate.py for the {split} split)")
    return load_rows(csv_path, eval_dir / split / "results.json")


def load_rows(csv_path: Path, json_path: Path | None = None) -> list[dict]:
    """Rows of an evaluate ``results.csv`` (numbers as floats), with the ``details_*.npz`` path
    that ``json_path`` (its ``results.json``) gives each, if any."""
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    details = []  # results.json lists the checkpoints in results.csv's order
    if json_path is not None and json_path.is_file():
        details = [r.get("details") for r in json.loads(json_path.read_text())]
    for i, r in enumerate(rows):
        numeric = ("mse_mean", "mse_std", "ncs_mean", "ncs_std", "baseline_mse", "baseline_ncs",
                   "knn_mse", "knn_ncs", "knn_k", "size_mb")  # fmt: skip
        for key in numeric:
            r[key] = float(r[key]) if r.get(key) not in (None, "") else float("nan")
        for key in ("n_train", "n_test", "params"):
            r[key] = int(float(r[key])) if r.get(key) not in (None, "") else 0
        r["draws"] = int(float(r["draws"])) if r.get("draws") not in (None, "") else 1
        r["label"] = row_label(r)  # the paper's name; the head is a column of its own
        r["details"] = details[i] if i < len(details) else None
    return rows


def load_per_sample(path: Path) -> list[dict]:
    """An evaluate ``per_sample.csv`` (empty when absent: the comparisons go unpaired)."""
    if not path.is_file():
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _details(row: dict) -> dict | None:
    """The row's ``details_*.npz`` (per-vertex error, kept samples), or None; read once."""
    path = row.get("details")
    return _read_details(str(path)) if path and Path(path).is_file() else None


@functools.lru_cache(maxsize=64)
def _read_details(path: str) -> dict:
    # both figures and the filters before them ask for the same few files
    with np.load(path) as z:
        return {k: z[k] for k in z.files}


def _shown(rows: list[dict], garment: str) -> list[dict]:
    """The rows a figure picks its best and worst from: those that beat both baselines (a row
    below them, e.g. the paper's GfB anchor that leaks the frame's body, is not a "best"),
    or every row when none does."""
    mine = [r for r in rows if r["garment"] == garment and _details(r) is not None]
    return [r for r in mine if not below_baselines(r)] or mine


def _relative_error(r: dict) -> float:
    """Test MSE over the row's input-blind MSE: what ranks rows of different representations
    (a GfB row's raw MSE is measured around the frame's own body, so it is lower by design)."""
    blind = float(r.get("baseline_mse") or "nan")
    return float(r["mse_mean"]) / blind if blind > 0 else float(r["mse_mean"])


def per_vertex_figure(rows: list[dict], garment: str, out: Path) -> Path | None:
    """Best and worst row (lowest / highest MSE over the blind MSE) of one garment, one colour scale."""
    mine = _shown(rows, garment)
    if not mine:
        return None
    best = min(mine, key=_relative_error)
    worst = max(mine, key=_relative_error)
    plt = _plt()
    picked = [(best, "best"), (worst, "worst")]
    errors = [_details(r)["per_vertex_mse"] for r, _ in picked]
    vmax = float(np.percentile(np.concatenate(errors), 99))
    fig, axes = plt.subplots(2, 2, figsize=(7.5, 8), dpi=100)
    for (row, which), err, ax_row in zip(picked, errors, axes, strict=True):
        d = _details(row)
        for ax, view in zip(ax_row, ("front", "back"), strict=True):
            coll = draw_mesh(
                ax, d["template_vertices"], d["faces"], values=err, view=view,
                cmap="inferno", vmin=0.0, vmax=max(vmax, 1e-9),
            )  # fmt: skip
            ax.set_title(
                f"{which}: {row['label']} ({view})\nMSE {row['mse_mean']:.0f} mm²", fontsize=8
            )
    fig.colorbar(coll, ax=axes.ravel().tolist(), fraction=0.03, label="mean squared error (mm²)")
    fig.suptitle(
        f"{GARMENTS.get(garment, garment)}: per-vertex test error on the template", fontsize=10
    )
    return save_figure(fig, out)


def samples_figure(rows: list[dict], garment: str, out: Path, n: int = 3) -> Path | None:
    """Test samples: front and back input, ground truth, the best and worst row's prediction."""
    mine = [r for r in _shown(rows, garment) if "sample_pred" in _details(r)]
    if not mine:
        return None
    best = min(mine, key=_relative_error)
    worst = max(mine, key=_relative_error)
    db, dw = _details(best), _details(worst)
    same = np.array_equal(db["sample_index"], dw["sample_index"])
    n = min(n, len(db["sample_pred"]))
    cols = 5 if same else 4
    plt = _plt()
    fig, axes = plt.subplots(n, cols, figsize=(2.2 * cols, 2.4 * n), dpi=100, squeeze=False)
    for i in range(n):
        images = db["sample_images"][i]  # (V, 64, 64, 3)
        for v in range(2):
            ax = axes[i, v]
            ax.imshow(images[min(v, len(images) - 1)], interpolation="nearest")
            ax.set_axis_off()
            ax.set_title(("front" if v == 0 else "back") + " input", fontsize=8)
        gt = db["sample_gt"][i]
        panels = [("ground truth", gt), (f"best: {best['experiment']}", db["sample_pred"][i])]
        if same:
            panels.append((f"worst: {worst['experiment']}", dw["sample_pred"][i]))
        for j, (title, verts) in enumerate(panels):
            ax = axes[i, 2 + j]
            draw_mesh(ax, verts, db["faces"])
            if j:
                mse = float(((verts - gt) ** 2).sum(-1).mean() * 1e6)
                title += f"\n{mse:.0f} mm²"
            ax.set_title(title, fontsize=7)
    fig.suptitle(f"{GARMENTS.get(garment, garment)}: test samples (random split)", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, out)


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def curves_figure(train_dir: Path | None, splits: dict, out: Path) -> dict:
    """The main rows' validation curves (:mod:`garmentnet.eval.learning_curves`) drawn to
    ``out``; returns them, ``{"split/experiment": {"val/mse_mm2": [[step, value], ...]}}``, for
    ``run.json`` (the page states how much the last epoch still gained)."""
    from garmentnet.eval.learning_curves import (
        MAIN_ROWS,
        curve_name,
        learning_curves_figure,
        read_curves,
    )

    if train_dir is None or not Path(train_dir).is_dir():
        return {}
    blind = {(s, curve_name(r["experiment"], str(r.get("head")))): r["baseline_mse"]
             for s, rows in splits.items() for r in rows}  # fmt: skip
    curves = read_curves(train_dir)
    fig = learning_curves_figure(curves, blind)
    if fig is not None:
        save_figure(fig, out)
    main = {name for names in MAIN_ROWS.values() for name in names}
    return {f"{s}/{e}": {t: [list(p) for p in v] for t, v in c.items()}
            for (s, e), c in sorted(curves.items()) if e in main}  # fmt: skip


def _read_json(path: Path | None) -> dict | None:
    return json.loads(Path(path).read_text()) if path and Path(path).is_file() else None


def build_report(
    eval_dir: Path,
    docs: Path,
    *,
    size: str = "repro",
    epochs: str = "",
    train_dir: Path | None = None,
    sensitivity: Path | None = None,
    recipe: Path | None = None,
    data_recipe: Path | None = None,
    run_dir: Path | None = None,
) -> Path:
    """Copy what the page quotes into ``<docs>/results/``, draw the figures, write the page.

    ``train_dir``: the sweeps' run directories (learning curves); ``sensitivity``: the
    ``sensitivity.json`` of :mod:`garmentnet.eval.sensitivity` (its figure beside it);
    ``recipe``: ``bench/results/recipe.json`` (the recipe's measured curves); ``data_recipe``:
    ``bench/results/data_recipe.json`` (renders per frame, mirroring, steps, GfB anchors);
    ``run_dir``: the run's ``settings.json`` and ``stages.tsv`` (:mod:`garmentnet.eval.report_run`).
    """
    runs = {s: load_split(eval_dir, s) for s in SPLITS if (eval_dir / s / "results.csv").is_file()}
    if "random" not in runs:
        raise FileNotFoundError(f"{eval_dir}/random/results.csv: no such file (run evaluate.py)")
    splits = {s: pool_rows(rows) for s, rows in runs.items()}  # one row per configuration
    out = docs / "results"
    figures = out / "figures"
    out.mkdir(parents=True, exist_ok=True)
    for split in splits:
        copies = {"results.csv": f"{split}.csv", "per_sample.csv": f"{split}_per_sample.csv"}
        for name, target in copies.items():
            if (eval_dir / split / name).is_file():
                copy_atomic(eval_dir / split / name, out / target)
    for stale in FIGURES:  # a figure this run does not draw must not stay from an earlier one
        (figures / f"{stale}.png").unlink(missing_ok=True)
    for garment in GARMENTS:
        per_vertex_figure(splits["random"], garment, figures / f"per_vertex_{garment}.png")
        samples_figure(splits["random"], garment, figures / f"samples_{garment}.png")
    curves = curves_figure(train_dir, splits, figures / "learning_curves.png")
    stances = _read_json(sensitivity)
    if stances is not None and Path(sensitivity).with_suffix(".png").is_file():
        copy_atomic(Path(sensitivity).with_suffix(".png"), figures / "sensitivity.png")
    meta = {"size": size, "epochs": epochs, "run": read_run(run_dir), "sensitivity": stances,
            "recipe": _read_json(recipe), "data_recipe": _read_json(data_recipe),
            "curves": curves}  # fmt: skip
    atomic_write_text(out / "run.json", json.dumps(meta, indent=1) + "\n")
    page, checks = render_page(docs)
    write_csv_rows(out / "comparisons.csv", [c for s in checks for c in checks[s]["rows"]])
    return atomic_write_text(docs / "results.md", page)


FIGURES = ("per_vertex_tshirt", "per_vertex_dress", "samples_tshirt", "samples_dress",
           "learning_curves", "sensitivity")  # fmt: skip


def render_page(docs: Path) -> tuple[str, dict]:
    """The page's text and the conclusions' checks from ``<docs>/results/`` alone: the copied
    CSVs, ``run.json`` and the figures there. ``tests/eval/test_results_page.py`` rebuilds the
    committed page with it, so a number edited by hand on the page fails a test."""
    from garmentnet.eval import report_text

    out = docs / "results"
    meta = json.loads((out / "run.json").read_text())
    splits, samples = {}, {}
    for s in SPLITS:
        if (out / f"{s}.csv").is_file():
            splits[s] = pool_rows(load_rows(out / f"{s}.csv"))
            samples[s] = pool_samples(load_per_sample(out / f"{s}_per_sample.csv"))
    checks = {s: check_all(rows, samples[s]) for s, rows in splits.items()}
    figs = {
        k: out / "figures" / f"{k}.png" for k in FIGURES if (out / "figures" / f"{k}.png").is_file()
    }
    text = report_text.page(splits, checks, figs, docs=docs, size=meta["size"],
                            epochs=meta["epochs"], sensitivity=meta["sensitivity"],
                            recipe=meta["recipe"], data_recipe=meta["data_recipe"],
                            run=meta["run"], curves=meta.get("curves") or {})  # fmt: skip
    return text, checks


def write_csv_rows(path: Path, rows: list[dict]) -> Path:
    import io

    buf = io.StringIO()
    fields = list(rows[0]) if rows else ["split", "conclusion"]
    writer = csv.DictWriter(buf, fieldnames=fields, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return atomic_write_text(path, buf.getvalue())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--eval-dir", type=Path, required=True, help="evaluate.py out_dir per split"
    )
    parser.add_argument("--docs", type=Path, default=Path("docs"))
    parser.add_argument("--size", default="repro", help="the generator size preset (repro | paper)")
    parser.add_argument("--epochs", default="", help="training epochs, as the page states them")
    parser.add_argument("--train-dir", type=Path, help="the sweeps' runs (learning curves)")
    parser.add_argument("--sensitivity", type=Path, help="eval.sensitivity's sensitivity.json")
    parser.add_argument("--recipe", type=Path, help="bench/results/recipe.json (bench_recipe.py)")
    parser.add_argument("--data-recipe", type=Path, help="bench/results/data_recipe.json")
    parser.add_argument("--run-dir", type=Path, help="the run's settings.json and stages.tsv")
    args = parser.parse_args(argv)
    try:
        path = build_report(args.eval_dir, args.docs, size=args.size, epochs=args.epochs,
                            train_dir=args.train_dir, sensitivity=args.sensitivity,
                            recipe=args.recipe, data_recipe=args.data_recipe,
                            run_dir=args.run_dir)  # fmt: skip
    except (FileNotFoundError, KeyError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
