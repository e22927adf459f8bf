"""The prose and tables of ``docs/results.md`` (see :mod:`garmentnet.eval.report`).

Every number on the page is read from the evaluate CSVs (``docs/results/<split>.csv``) or is a
difference of two of them (``docs/results/comparisons.csv``); the sentences that interpret the
numbers are chosen by the numbers, so the page stays true when the data or the training change.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

from garmentnet.eval import report_run, report_sections
from garmentnet.eval.report_reasons import REASONS
from garmentnet.eval.report_tables import results_table as _table
from garmentnet.eval.tables import PAPER_ROWS, TABLES

__all__ = ["page"]

SPLIT_TITLES = {
    "random": "random split (the paper's: 90 % / 10 % of the frames)",
    "sequence": "sequence-level split (no sequence in both train and test)",
}


def _comparison_line(res: dict) -> str:
    c = res["comparison"]
    unit = " mm²" if c.metric == "mse" else ""
    digits = 0 if c.metric == "mse" else 3
    heads = "" if res["a"].get("head") == res["b"].get("head") else (
        f" ({res['a'].get('head')} vs {res['b'].get('head')} head)")  # fmt: skip
    line = (
        f"  - {c.garment}: `{c.expected_better}` {res['a_mean']:.{digits}f}{unit} vs `{c.other}` "
        f"{res['b_mean']:.{digits}f}{unit}{heads} ({c.metric.upper()}; difference "
        f"{res['difference']:+.{digits}f}, {abs(res['z']):.1f} standard errors{_over(res)})"
        f"{_paper(res, unit, digits)} → **{res['verdict']}**"
    )
    if c.metric == "ncs":
        line += f"; MSE {res['a_mse']:.0f} vs {res['b_mse']:.0f} mm² ({res['a_mse'] / res['b_mse'] - 1:+.0%})"
    return line + _to_resolve(res)


def _to_resolve(res: dict) -> str:
    """What would decide an undecided comparison: test sequences, seeds, or both."""
    if res["verdict"] != "undecided":
        return ""
    n, s, scale = (
        res.get("sequences_to_resolve"),
        res.get("seeds_to_resolve"),
        res.get("scale_to_resolve"),
    )
    here = f"{res['clusters']} sequences and {res.get('seeds', 1)} seeds here"
    options = []
    if n:
        options.append(f"about {n} test sequences")
    if s:
        options.append(f"about {s} seeds per row")
    if options:
        return f"; at this difference and spread {' or '.join(options)} would decide it ({here})"
    if scale and math.isfinite(scale):
        return (f"; at this difference and spread about {math.ceil(res['clusters'] * scale)} test "
                f"sequences and {math.ceil(res.get('seeds', 1) * scale)} seeds together would decide it ({here})")  # fmt: skip
    return ""


def _paper(res: dict, unit: str, digits: int) -> str:
    """The paper's own numbers for the two rows, and its gain where ours rules it out."""
    if res.get("paper") is None:
        return ""
    pa, pb = res["paper"]
    text = f"; paper {pa:.{digits}f} vs {pb:.{digits}f}{unit}"
    if res.get("paper_ruled_out"):
        gain = res["paper_gain"]
        what = f"{(pb - pa) / pb:.0%} lower, here {gain:.0f} mm²" if unit else f"+{gain:.3f}"
        text += f": its gain ({what}) lies beyond two standard errors of ours"
    return text


def parse_epochs(text: str) -> dict[str, int]:
    """The training budget: ``"tshirt=8,dress=16,batch=32"`` -> ``{"tshirt": 8, "dress": 16,
    "batch": 32}`` (epochs per garment, the batch size; 64 when not given)."""
    out = {}
    for part in filter(None, (p.strip() for p in text.split(","))):
        garment, _, n = part.partition("=")
        out[garment.strip()] = int(n)
    return out


def _budget(row: dict, epochs: dict[str, int]) -> str:
    """``"569 training frames, 72 optimizer steps (8 epochs of 9 batches)"``."""
    n, draws = int(row["n_train"]), int(row.get("draws", 1) or 1)
    data = f"{n} training frames" if draws == 1 else (
        f"{n} training images ({n // draws} frames × {draws} renders)")  # fmt: skip
    e = epochs.get(row["garment"])
    if not e:
        return data
    batches = math.ceil(n / epochs.get("batch", 64))
    return f"{data}, {e * batches} optimizer steps ({e} epochs of {batches} batches)"


def _over(res: dict) -> str:
    where = f" over {res['clusters']} test sequences" if res.get("clusters") else ""
    seeds = f" and {res['a'].get('seeds', 1)} / {res['b'].get('seeds', 1)} seeds" if where else ""
    return where + seeds


def _conclusions(check: dict, epochs: dict[str, int]) -> list[str]:
    out = []
    for key, item in check["by_key"].items():
        out.append(f"- **{item['conclusion'].claim}: {item['verdict']}.**")
        if item["results"]:
            out += [_comparison_line(r) for r in item["results"]]
            budget = _budget(item["results"][0]["a"], epochs)
            out.append(f"  - *Why:* {REASONS[key](item, budget)}")
    return out


def _rel(path: Path | None, docs: Path) -> str | None:
    return None if path is None else os.path.relpath(path, docs)


def _setup(rnd: list[dict], run: dict | None, n_epochs: dict[str, int]) -> list[str]:
    n = {g: next((r for r in rnd if r["garment"] == g), None) for g in PAPER_ROWS}
    steps = {TABLES[g]: _budget(r, n_epochs) for g, r in n.items() if r is not None and n_epochs}
    out = ["## How this page was made", "", *report_run.setting_section(run, steps)]
    for g, r in n.items():
        if r is not None:
            out.append(
                f"- **{TABLES[g]}**: {r['n_train']} training and {r['n_test']} test samples on the random split."
            )
    return out + [
        f"- **Recipe**: Adam (peak lr 10⁻³) on a one-cycle schedule per optimizer step "
        f"(`conf/scheduler/onecycle.yaml`), batch {n_epochs.get('batch', 32)}, the colour and "
        "affine augmentation (`data.augment`), best.ckpt by validation MSE (5 % of the training "
        "frames held out). Every run of a row has the same split (`data.seed=42`); `seed` sets "
        "the initialization and the data order.",
        "- **Heads**: the paper's SqueezeNet with its flatten head in full space "
        f"({_first(rnd, 'params'):,} parameters, {_first(rnd, 'size_mb'):.0f} MB) trains at about "
        "a seventh of the compact low-rank head's speed on a CPU (`bench/results/train.json`), "
        "so with `HEAD=compact` the ablation rows use the compact head (a 256-d code decoded by "
        "a basis initialised from the training meshes' PCA, 25 MB) and `t1_gfg_full` is trained "
        "once more with the flatten head as the paper-faithful row; the PCA rows keep the "
        "paper's PCA head. The head column says which each row uses.",
        "- **MSE** is the mean squared vertex distance in mm²; **NCS** the mean cosine similarity "
        "of face normals. A cell is the mean over seeds ± the seeds' standard deviation (one "
        "seed: no spread). **Blind baseline MSE** is the error of the input-blind prediction, "
        "the training mean of the row's target: the mean garment for GfG, the mean offset added "
        "to the test frame's own body for GfB (which is given the body, so its baseline is far "
        "lower). **k-NN** predicts the mean target of the k training images nearest in raw "
        "pixels (k chosen on validation). MSE / blind compares across representations; raw "
        "MSEs of GfG and GfB do not.",
        "- **The paper's numbers** (its Tables 1 and 2 as printed, mean MSE in mm² / mean NCS) "
        "stand beside ours. They come from ~100k T-shirt and ~15k dress frames of ARCSim cloth "
        "after up to 100 epochs on a GPU, so the values do not compare; the conclusions compare "
        "orderings, which is what transfers across datasets.",
        "",
    ]


def _glance(checks: dict) -> list[str]:
    """Every conclusion's verdict per split, and how many the random split decides."""
    splits = list(checks)
    out = [
        "| conclusion | " + " | ".join(f"{s} split" for s in splits) + " |",
        "| --- | " + " | ".join("---" for _ in splits) + " |",
    ]
    first = checks[splits[0]]["by_key"]
    for key, item in first.items():
        cells = [checks[s]["by_key"].get(key, {}).get("verdict", "not run") for s in splits]
        out.append(f"| {item['conclusion'].claim} | " + " | ".join(cells) + " |")
    if "random" in checks:
        verdicts = [v["verdict"] for v in checks["random"]["by_key"].values()]
        decided = sum(v in ("holds", "does not hold") for v in verdicts)
        out += ["", f"The random split decides {decided} of the {len(verdicts)} conclusions "
                "(*holds* or *does not hold* for every comparison of it)."]  # fmt: skip
    return out


def _split_results(
    split: str, rows: list[dict], check: dict, n_epochs: dict[str, int]
) -> list[str]:
    out = [f"## Results: {SPLIT_TITLES.get(split, split)}", ""]
    for g in PAPER_ROWS:
        if any(r["garment"] == g for r in rows):
            out += [f"### {TABLES[g]}", "", *_table(rows, g), ""]
        else:  # a page of part of the tables (an interrupted or partial reproduction): say so
            out += [
                f"### {TABLES[g]}",
                "",
                f"Not trained for this page: no {g} rows were evaluated.",
                "",
            ]
    return out + [
        f"### The paper's conclusions on the {split} split",
        "",
        "Verdict rule: *holds* when the expected row is better by more than two standard errors "
        "of the difference; *does not hold* when worse by more than two, or when the difference "
        "is within two standard errors of zero and the paper's own gain (relative for MSE, "
        "absolute for NCS) lies beyond two standard errors of it (the effect is smaller here "
        "than the paper measured, by at least that margin); else *undecided*, with the test "
        "sequences or seeds that would decide it at the measured difference and spread. "
        "The difference is paired (every row sees the same test samples, "
        f"`results/{split}_per_sample.csv`) and its standard error is clustered by sequence, "
        "since frames 1/30 s apart are not independent samples; rows trained with several seeds "
        "are compared as their seed means (per-sample values averaged over seeds), and the "
        "standard error adds each row's seed-to-seed variance of that mean (a row with one seed "
        "borrows the relative variance of the rows with several).",
        "",
        *_conclusions(check, n_epochs),
        "",
    ]


CAPTIONS = {
    "per_vertex_tshirt": "Per-vertex test error on the T-shirt template, best and worst row (random split).",
    "per_vertex_dress": "Per-vertex test error on the dress template, best and worst row (random split).",
    "samples_tshirt": "T-shirt test samples: input views, ground truth, best and worst row's prediction.",
    "samples_dress": "Dress test samples: input views, ground truth, best and worst row's prediction.",
}


def _last_epoch(curves: dict) -> list[str]:
    """Per main-row curve: the best validation MSE, and what the last epoch still gained."""
    out = ["| run | epochs | best val MSE (mm²) | at step | last epoch's change |",
           "| --- | --- | --- | --- | --- |"]  # fmt: skip
    for name, c in curves.items():
        mse = c.get("val/mse_mm2") or []
        if len(mse) < 2:
            continue
        step, best = min(mse, key=lambda p: p[1])
        change = mse[-1][1] / mse[-2][1] - 1
        out.append(f"| `{name}` | {len(mse)} | {best:.0f} | {step:.0f} | {change:+.1%} |")
    if len(out) == 2:
        return []
    falling = [n for n, c in curves.items() if len(c.get("val/mse_mm2") or []) > 1
               and c["val/mse_mm2"][-1][1] < 0.98 * c["val/mse_mm2"][-2][1]]  # fmt: skip
    verdict = (f"Still falling by more than 2 % over the last epoch: {', '.join(f'`{n}`' for n in falling)}: "
               "more steps would lower these rows' error; the budget is set by the machine, not "
               "by the curves." if falling else
               "No main row's validation MSE fell by more than 2 % over its last epoch: the runs "
               "are near the end of what this recipe gets from this data.")  # fmt: skip
    return ["", *out, "", verdict]


def _training_and_figures(
    figs: dict, docs: Path, sensitivity, recipe, data_recipe, curves: dict | None = None
) -> list[str]:
    # bench_recipe.py's figure lives in docs/figures; a page in a subfolder of docs shares it
    found = [d / "figures" / "training_recipe.png" for d in (docs, docs.parent)]
    recipe_rel = next((_rel(f, docs) for f in found if f.is_file()), None)
    out = ["## Training recipe", "", *report_sections.recipe_section(recipe, recipe_rel), ""]
    if data_recipe:
        out += ["### What the data buys", "", *report_sections.data_recipe_section(data_recipe), ""]
    if figs.get("learning_curves"):
        out += ["### Learning curves of the main rows", "",
                f"![Validation MSE and NCS against optimizer steps]({_rel(figs['learning_curves'], docs)})",
                "", "*Validation MSE (log scale) and NCS after every epoch of this page's runs; thin "
                "lines: each row's blind test MSE.*", *_last_epoch(curves or {}), ""]  # fmt: skip
    out += ["## Does the model follow the arms?", "",
            *report_sections.sensitivity_section(sensitivity, _rel(figs.get("sensitivity"), docs)), ""]  # fmt: skip
    out += ["## Figures", ""]
    for key, caption in CAPTIONS.items():
        rel = _rel(figs.get(key), docs)
        if rel:
            out += [f"![{caption}]({rel})", "", f"*{caption}*", ""]
    return out


def page(
    splits: dict,
    checks: dict,
    figs: dict,
    *,
    docs: Path,
    size: str = "repro",
    epochs: str = "",
    sensitivity: dict | None = None,
    recipe: dict | None = None,
    data_recipe: dict | None = None,
    run: dict | None = None,
    curves: dict | None = None,
) -> str:
    """The page; ``epochs`` like ``"tshirt=8,dress=16"`` (what the script trained);
    ``sensitivity`` / ``recipe`` / ``data_recipe``: the JSON of the stance check, of
    ``bench_recipe.py`` and of ``bench_data_recipe.py``; ``run``: :func:`report_run.read_run`."""
    n_epochs = parse_epochs(epochs)
    draws = max((int(r.get("draws", 1) or 1) for rows in splits.values() for r in rows), default=1)
    head = (run or {}).get("settings", {}).get("head") or None
    out = [*report_sections.rebuild_section(size, draws, head),
           *report_sections.other_page_section(docs, draws),
           *_setup(splits["random"], run, n_epochs)]  # fmt: skip
    out += [
        "## Does the main row read its image?",
        "",
        *report_sections.targets_section(splits),
        "",
        "## The paper's conclusions at a glance",
        "",
        *_glance(checks),
        "",
    ]
    for split, rows in splits.items():
        out += _split_results(split, rows, checks[split], n_epochs)
    if "sequence" in splits:
        out += [
            "## Random vs sequence-level split",
            "",
            *report_sections.split_section(splits, checks),
            "",
        ]
    out += _training_and_figures(figs, docs, sensitivity, recipe, data_recipe, curves)
    return "\n".join(out).rstrip() + "\n"


def _first(rows: list[dict], key: str):
    flat = [r for r in rows if r.get("head") == "flatten" and r.get("space") == "full"]
    return (flat or rows)[0][key]
