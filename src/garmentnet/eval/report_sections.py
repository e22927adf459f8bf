"""Sections of ``docs/results.md`` beyond the tables: the targets a model must reach, the
training recipe and its measured curves, and the stance sensitivity check.

Each function takes what :mod:`garmentnet.eval.report` read (evaluate rows, the JSON of
``bench/bench_recipe.py``, of ``bench/bench_data_recipe.py`` and of
:mod:`garmentnet.eval.sensitivity`) and returns Markdown lines
whose sentences follow the numbers.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

__all__ = [
    "TARGETS", "data_recipe_section", "docs_dir", "other_page_section", "rebuild_section",
    "recipe_section", "sensitivity_section", "split_section", "targets_section",
]  # fmt: skip

# split -> the largest test MSE / blind MSE at which the best single-view GfG full-space T-shirt
# row (either head) counts as having read its image; its NCS must also beat the blind and k-NN NCS
TARGETS = {"random": 0.30, "sequence": 0.45}


def docs_dir(draws: int = 1, size: str = "repro", head: str | None = None) -> str:
    """Where ``make reproduce`` writes the page: ``docs`` for the default setting (``SIZE=repro``,
    one render, the size's own head), else ``docs/results-<what differs>``, e.g.
    ``docs/results-3-renders`` (as ``scripts/reproduce.sh`` names it)."""
    default_head = "flatten" if size == "paper" else "compact"
    differs = [f"{size}-scale"] if size != "repro" else []
    differs += [f"{draws}-renders"] if draws > 1 else []
    differs += [f"{head}-head"] if head not in (None, default_head) else []
    return "docs" if not differs else "docs/results-" + "-".join(differs)


def rebuild_section(size: str, draws: int = 1, head: str | None = None) -> list[str]:
    """The page's title and the commands that rebuild it."""
    env = f"DRAWS={draws} " if draws > 1 else ""
    sfx = f"-d{draws}" if draws > 1 else ""
    run = f"logs/reproduce/{size}{sfx}"
    compact = (head or ("flatten" if size == "paper" else "compact")) == "compact"
    heads = (
        "model.head=lowrank   # HEAD=compact: the compact head; t1_gfg_full also with the "
        "paper's flatten head, the PCA rows with their own"
        if compact
        else "# HEAD=flatten: every row with the paper's flatten head"
    )
    return [
        "# DeepGarment's Tables 1 and 2, reproduced on generated data",
        "",
        "<!-- written by garmentnet.eval.report; do not edit by hand -->",
        "",
        f"Rebuild this page, its CSVs and figures from nothing: `{env}make reproduce` (or "
        f"`{env}SIZE={size} bash scripts/reproduce.sh`). That runs, in order:",
        "",
        "```",
        f"python generate.py garment=tshirt size={size} out_dir=datasets/tshirt-{size}{sfx} "
        "jobs=2 job=J ...   # J = 0, 1: two processes",
        f"python generate.py garment=dress size={size}_dress out_dir=datasets/dress-{size}{sfx} ...",
        "python train.py -m experiment='glob(t1_*)' seed=1,2,3 data.seed=42 data.split=SPLIT \\",
        f"    data.root=datasets/tshirt-{size}{sfx} trainer.max_epochs=EPOCHS callbacks=best_weights \\",
        f"    {heads}",
        f"python train.py -m experiment='glob(t2_*)' data.root=datasets/dress-{size}{sfx} ...",
        f"python evaluate.py ckpt_glob='{run}/train/SPLIT/**/best.ckpt' out_dir={run}/eval/SPLIT samples=4",
        f"python -m garmentnet.eval.report --eval-dir {run}/eval --run-dir {run} "
        f"--docs {docs_dir(draws, size, head)}",
        "```",
        "",
        "SPLIT is `random` and `sequence`; on the sequence split the rows train with the first "
        "seed and the main rows with all. The exact flags are in `scripts/reproduce.sh`. Every "
        "number below is in `results/random.csv` or `results/sequence.csv` (written by "
        "`evaluate.py`, one line a checkpoint, copied unchanged) or, for differences, "
        "`results/comparisons.csv`.",
        "",
    ]


def other_page_section(docs: Path, draws: int) -> list[str]:
    """From the canonical page, pointers to the pages of other settings
    (``docs/results-*/results.md``) that exist."""
    if docs.name.startswith("results-"):
        return []
    others = sorted(docs.glob("results-*/results.md"))
    if not others:
        return []
    links = ", ".join(f"[{os.path.relpath(o, docs)}]({os.path.relpath(o, docs)})" for o in others)
    return [f"The same layout for other settings of `scripts/reproduce.sh`: {links}.", ""]


def main_row(rows: list[dict]) -> dict | None:
    """The best single-view GfG full-space T-shirt row (lowest MSE / blind MSE), either head."""
    mine = [r for r in rows if r["garment"] == "tshirt" and r.get("representation") == "gfg"
            and r.get("space") == "full" and r.get("views") == "front"
            and r.get("input") == "rgb" and r.get("loss") == "mse"]  # fmt: skip
    return min(mine, key=lambda r: r["mse_mean"] / r["baseline_mse"], default=None)


def targets_section(splits: dict) -> list[str]:
    """The best single-view GfG full-space row against its baselines, per split: MSE at most
    :data:`TARGETS` × the blind MSE, NCS above the blind and the k-NN NCS."""
    out = [
        "| split | row | head (seeds) | MSE / blind MSE | target | NCS vs blind / k-NN NCS | met |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for split, limit in TARGETS.items():
        r = main_row(splits.get(split, []))
        if r is None:
            out.append(f"| {split} | — | — | — | ≤ {limit} | — | not run |")
            continue
        ratio = r["mse_mean"] / r["baseline_mse"]
        ncs_ok = r["ncs_mean"] > r["baseline_ncs"] and r["ncs_mean"] > r["knn_ncs"]
        met = ratio <= limit and ncs_ok
        out.append(
            f"| {split} | `{r['experiment']}` | {r.get('head')} ({r.get('seeds', 1)}) | "
            f"{ratio:.2f} | ≤ {limit} | {r['ncs_mean']:.3f} vs {r['baseline_ncs']:.3f} / "
            f"{r['knn_ncs']:.3f} | {'yes' if met else '**no**'} |"
        )
    return out


def recipe_section(recipe: dict | None, figure_rel: str | None) -> list[str]:
    """What the recipe changes from the paper's (and from this project's earlier default), and
    the curves it was chosen from."""
    out = [
        "The paper's architecture and losses are unchanged. What changes is how they are "
        "trained on a CPU budget of a few minutes per row: the paper's Adam at a fixed lr 10⁻³ "
        "(this project's default before) sat at the input-blind prediction for its first ~60 "
        "optimizer steps (the 159 M-parameter flatten layer fits the mean before the trunk "
        "learns anything), which is most of a CPU run. A one-cycle schedule per step "
        "(warm-up over the first 20 % from lr/25, then a cosine decay to lr/10⁴) leaves that "
        "plateau sooner and ends on a small lr, so the last epochs refine instead of jumping; "
        "best.ckpt is still chosen on validation MSE (early stopping's checkpoint, without "
        "cutting a one-cycle run short). With ~600 training frames the runs are limited by "
        "generalization, not by steps (training MSE falls far below validation MSE), so the "
        "label-preserving augmentation of `data.augment` (garment colour, ±4° / ±4 % / 0.95–1.05 "
        "affine) is on, and batch 32 buys more steps per CPU minute than 64.",
        "",
    ]
    if not recipe:
        return out + ["(No `bench/results/recipe.json`: run `python bench/bench_recipe.py`.)"]
    out += [
        f"Measured by `bench/bench_recipe.py` (`bench/results/recipe.json`): `t1_gfg_full` on "
        f"`{recipe['data']}`, random split, {recipe['epochs']} epochs per recipe, one after the "
        f"other on {recipe['machine']['cpu']} ({recipe['machine']['logical_cpus']} cores). "
        f"Input-blind validation MSE: {recipe['blind_val_mse_mm2']:.0f} mm².",
        "",
        "| recipe | overrides | best val MSE (mm²) | at step | / blind | val NCS there | "
        "last val MSE | seconds |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, v in recipe["variants"].items():
        b = v["best"]
        out.append(
            f"| {name} | `{' '.join(v['overrides'])}` | {b['val_mse_mm2']:.0f} | {b['step']} | "
            f"{v['best_over_blind']:.2f} | {b['val_ncs']:.3f} | {v['last']['val_mse_mm2']:.0f} | "
            f"{v['seconds'] or 0:.0f} |"
        )
    if figure_rel:
        out += ["", f"![Validation curves per recipe]({figure_rel})"]
    return out


def data_recipe_section(result: dict) -> list[str]:
    """The main rows trained on one and on three renders per simulated frame, with and without
    mirrored samples, for several step counts; GfB with one anchor and with the blend."""
    m = result["machine"]
    out = [
        "Measured by `bench/bench_data_recipe.py` (`bench/results/data_recipe.json`) on "
        f"{m['cpu']} ({m['logical_cpus']} cores), one run after the other: the same simulated cloth rendered once (`d1`) and three times per frame (`d3`, "
        "`synth.rerender --draws 3`), test MSE against each test split's own input-blind and "
        "k-NN baselines (the two datasets' test frames differ; the ratio compares).",
        "",
        "| variant | data | split | epochs | optimizer steps | test MSE (mm²) | / blind | "
        "NCS (blind) | k-NN MSE | train s |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, v in result["variants"].items():
        seconds = f"{v['train_seconds']:.0f}" if v.get("train_seconds") else "—"
        knn = f"{v['knn_mse']:.0f}" + ("" if v["beats_knn"] else " (not beaten)")
        out.append(
            f"| {name} | `{Path(v['data']).name}` | {v['split']} | {v['epochs']} | "
            f"{v['optimizer_steps']} | "
            f"{v['mse_mean']:.0f} ± {v['mse_std']:.0f} | {v['mse_over_blind']:.2f} | "
            f"{v['ncs_mean']:.3f} ({v['baseline_ncs']:.3f}) | {knn} | {seconds} |"
        )
    return out


def sensitivity_section(result: dict | None, figure_rel: str | None) -> list[str]:
    """One body, arms down and arms raised 45°: does the predicted sleeve angle change the way
    the true one does?"""
    if not result:
        return ["(Not run: `bash scripts/reproduce.sh sensitivity`.)"]
    rows = result["stances"]
    out = [
        "One body of the generator, standing still with its arms 80° below the horizontal "
        "(`arms_down`) and raised 45° from there (`arms_raised`), rendered as the training "
        "data is and fed to the random split's `t1_gfg_full`. The sleeve angle (below the "
        "shoulder line, `garmentnet.eval.sleeves`) of the ground truth and of the prediction, "
        "mean over the frames of each stance:",
        "",
        "| stance | frames | true sleeve angle | predicted |",
        "| --- | --- | --- | --- |",
    ]
    for stance, r in rows.items():
        out.append(f"| {stance} | {r['frames']} | {r['true_deg']:.1f}° | {r['pred_deg']:.1f}° |")
    verdict = "follows" if result["follows"] else "**does not follow**"
    out += [
        "",
        f"True change {result['true_change_deg']:+.1f}°, predicted {result['pred_change_deg']:+.1f}° "
        f"(ratio {result['ratio']}): the model {verdict} the arms (rule: the same sign and at "
        "least half the true change; an input-blind model changes by 0°).",
    ]
    if figure_rel:
        out += ["", f"![Arms down and raised: images, true and predicted meshes]({figure_rel})"]
    return out


def split_section(splits: dict, checks: dict) -> list[str]:
    """The random split against the sequence-level split, row by row and per garment."""
    # a row is (garment, experiment, head): t1_gfg_full is trained with two heads
    rnd = {(r["garment"], r["experiment"], r.get("head")): r for r in splits["random"]}
    seq = {(r["garment"], r["experiment"], r.get("head")): r for r in splits["sequence"]}
    keys = [k for k in rnd if k in seq]
    out = [
        "| garment | experiment | MSE random (mm²) | MSE sequence (mm²) | sequence / random | "
        "MSE / baseline, random | MSE / baseline, sequence |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    ratios = []
    for k in keys:
        a, b = rnd[k], seq[k]
        ratios.append(b["mse_mean"] / a["mse_mean"])
        out.append(
            f"| {k[0]} | `{k[1]}` | {a['mse_mean']:.0f} | {b['mse_mean']:.0f} | "
            f"{b['mse_mean'] / a['mse_mean']:.2f} | {a['mse_mean'] / a['baseline_mse']:.2f} | "
            f"{b['mse_mean'] / b['baseline_mse']:.2f} |"
        )
    if not ratios:
        return out
    out.append("")
    for garment in dict.fromkeys(k[0] for k in keys):
        mine = [k for k in keys if k[0] == garment]
        gap = _median([seq[k]["mse_mean"] / rnd[k]["mse_mean"] for k in mine])
        br = _median([rnd[k]["mse_mean"] / rnd[k]["baseline_mse"] for k in mine])
        bs = _median([seq[k]["mse_mean"] / seq[k]["baseline_mse"] for k in mine])
        at_baseline = sum(seq[k]["mse_mean"] >= seq[k]["baseline_mse"] for k in mine)
        out.append(
            f"- **{garment}**: median sequence / random MSE {gap:.2f}×; median MSE / blind "
            f"baseline {br:.2f} on the random split, {bs:.2f} on the sequence split; "
            f"{at_baseline} of {len(mine)} rows at or above the blind baseline on held-out sequences."
        )
    out += [
        "",
        "What the random split hides: its test frames are neighbours (1/30 s apart) of training "
        "frames of the same sequence, body and motion, so a model can score by recalling the "
        "nearest training frame instead of reading the garment from the image. Where the "
        "sequence-split ratio rises to about 1 the random-split score was that recall: the "
        "model does not beat the blind baseline on sequences it has not seen. Held-out sequences "
        "here still share their body and their motion with training sequences (each is a new "
        "body × motion pair or a new chunk of a motion), so even this split tests new "
        "combinations, not new bodies or motions.",
    ]
    rv, sv = checks["random"]["by_key"], checks["sequence"]["by_key"]
    flips = [
        f"{rv[k]['conclusion'].claim.split(' (')[0]} ({rv[k]['verdict']} → {sv[k]['verdict']})"
        for k in rv
        if k in sv and rv[k]["verdict"] != sv[k]["verdict"]
    ]
    if flips:
        out += ["", "Verdicts that change between the splits: " + "; ".join(flips) + "."]
    return out


def _median(values: list[float]) -> float:
    values = sorted(values)
    return values[len(values) // 2] if values else math.nan
