"""The results tables of ``docs/results.md``: each paper row with its baselines, flagged when a
row does not beat them (:mod:`garmentnet.eval.report_text` writes the page around them).

Rows arrive pooled over their seeds (:mod:`garmentnet.eval.seeds`): a cell reads
``mean ± seed sd`` over the seeds' test means, with the seed count beside the head.
"""

from __future__ import annotations

from garmentnet.eval.tables import PAPER_NUMBERS, PAPER_ROWS, below_baselines

__all__ = ["HEAD_NAMES", "over_seeds", "pm", "results_table"]

HEAD_NAMES = {"flatten": "flatten (paper)", "lowrank": "compact", "": "—"}


def pm(mean: float, std: float, digits: int) -> str:
    return f"{mean:.{digits}f} ± {std:.{digits}f}"


def _num(x: float, digits: int) -> str:
    return "—" if x != x else f"{x:.{digits}f}"  # NaN: a column older CSVs lack


def over_seeds(r: dict, metric: str, digits: int) -> str:
    """``"1234 ± 56"``: the mean over seeds ± their standard deviation (one seed: the mean)."""
    mean, sd = r[f"{metric}_mean"], r.get(f"{metric}_seed_sd", float("nan"))
    return f"{mean:.{digits}f}" if sd != sd else pm(mean, sd, digits)


def results_table(rows: list[dict], garment: str) -> list[str]:
    out = [
        "| paper row | paper's MSE / NCS | experiment | head (seeds) | MSE (mm²) | NCS | "
        "blind MSE / NCS | k-NN MSE / NCS (k) | MSE / blind | beats both baselines |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    mine = [r for r in rows if r["garment"] == garment]

    def theirs(label: str) -> str:
        numbers = PAPER_NUMBERS[garment].get(label)
        return "—" if numbers is None else f"{numbers[0][0]:.0f} / {numbers[1][0]:.3f}"

    def line(paper: str, r: dict, label: str = "") -> str:
        fails = below_baselines(r)
        k = f" ({int(r['knn_k'])})" if r["knn_k"] == r["knn_k"] else ""
        head = HEAD_NAMES.get(str(r.get("head") or ""), str(r.get("head")))
        return (
            f"| {paper} | {theirs(label)} | `{r['experiment']}` | {head} ({r.get('seeds', 1)}) | "
            f"{over_seeds(r, 'mse', 0)} | {over_seeds(r, 'ncs', 3)} | {r['baseline_mse']:.0f} / "
            f"{_num(r['baseline_ncs'], 3)} | {_num(r['knn_mse'], 0)} / {_num(r['knn_ncs'], 3)}{k} | "
            f"{r['mse_mean'] / r['baseline_mse']:.2f} | "
            f"{'**no: not ' + ', '.join(fails) + '**' if fails else 'yes'} |"
        )

    def order(r: dict) -> tuple:
        return (r.get("head") != "flatten", str(r.get("head")))  # the paper's head first

    used = set()
    for label in PAPER_ROWS[garment]:  # the paper's rows in its order, every head trained
        hits = sorted((r for r in mine if r["label"] == label), key=order)
        used.update(id(r) for r in hits)
        out += [line(label, r, label) for r in hits] or [
            f"| {label} | {theirs(label)} | — | — | — | — | — | — | — | — |"
        ]
    for r in sorted((r for r in mine if id(r) not in used), key=lambda r: r["label"]):
        out.append(line(f"*{r['label']} (not in the paper)*", r))  # every further run
    return out
