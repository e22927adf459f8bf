"""The paper's conclusions as comparisons between result rows, each with a verdict.

A comparison says which of two experiments the paper expects to be better on a metric
(lower MSE, higher NCS). Every row of one split is evaluated on the same test samples, so the
comparison is paired: the per-sample differences ``d_i = a_i − b_i`` (``per_sample.csv``), with a
standard error clustered by sequence (frames of one sequence are 1/30 s apart and far from
independent; the CR1 estimator ``S/(S−1) · Σ_s (Σ_{i∈s} (d_i − d̄))² / n²`` over S sequences).
Without per-sample values it falls back to the unpaired ``sqrt(std_a²/n_a + std_b²/n_b)``.

Rows trained with several seeds arrive pooled (:mod:`garmentnet.eval.seeds`): per-sample values
averaged over seeds, and each row's ``mse_seed_var`` / ``ncs_seed_var``, the variance of its
seed mean. The standard error of a comparison is ``sqrt(SE_sequences² + var_a + var_b)``: the
test-sequence clustering and the seed-to-seed training noise of both rows.

- ``holds``: the expected one is better by more than two standard errors;
- ``does not hold``: it is worse by more than two standard errors, or the paper's own effect is
  ruled out: the difference is within two standard errors of zero, and the paper's gain
  (from its Tables 1 and 2: relative for MSE, since the datasets' scales differ; absolute for
  NCS) lies more than two standard errors beyond it (``paper_ruled_out``): decided, and smaller
  than the paper's by at least that margin;
- ``undecided``: otherwise (the interval holds both zero and the paper's gain, or the paper
  has no such gain to test). ``sequences_to_resolve`` then says how many test sequences would
  give a verdict at the seeds trained, ``seeds_to_resolve`` how many seeds per row at the test
  sequences there are, if the difference and both spreads stayed as measured (the clustered
  part of the variance falls as one over the sequence count, the seed part as one over the seed
  count); where neither alone would do, both grow by one factor (``scale_to_resolve``). A power
  estimate: it tells a test set or a seed count that is too small from an effect that is not
  there.

A conclusion's verdict is ``holds`` / ``does not hold`` / ``undecided`` when all its
comparisons agree, ``mixed`` when some hold and some do not, else ``holds in part`` or
``does not hold in part`` (the rest undecided). A comparison names its rows by experiment;
where an experiment was trained with several heads, the pair with the most seeds is compared
(the fewer of the two counts first; a shared head breaks ties), so a conclusion rests on the
seeded rows; a comparison may also name the heads, as the compact-head one does.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass

from garmentnet.eval.tables import PAPER_NUMBERS, row_label

__all__ = [
    "CONCLUSIONS",
    "Comparison",
    "Conclusion",
    "check_all",
    "compare",
    "sequences_to_resolve",
]


@dataclass(frozen=True)
class Comparison:
    garment: str
    expected_better: str  # experiment name
    other: str
    metric: str  # "mse" (lower is better) or "ncs" (higher is better)
    heads: tuple[str, str] | None = None  # (expected_better's, other's) head; None: shared


@dataclass(frozen=True)
class Conclusion:
    key: str
    claim: str
    comparisons: tuple[Comparison, ...]


def _c(garment, better, other, metric="mse", heads=None):
    return Comparison(garment, better, other, metric, heads)


CONCLUSIONS = (
    Conclusion(
        "full_vs_pca",
        "Full space beats PCA (lower MSE)",
        (_c("tshirt", "t1_gfg_full", "t1_gfg_pca"),),
    ),
    Conclusion(
        "rgb_vs_silhouette",
        "Shaded RGB input beats silhouettes (lower MSE)",
        (
            _c("tshirt", "t1_gfg_full", "t1_gfg_full_silhouette"),
            _c("dress", "t2_gfg_full", "t2_gfg_full_silhouette"),
        ),
    ),
    Conclusion(
        "normals_ncs",
        "The normal terms raise NCS (at a small MSE cost, reported beside)",
        (
            _c("tshirt", "t1_gfg_full_normals", "t1_gfg_full", "ncs"),
            _c("tshirt", "t1_gfg_full_normalsexp", "t1_gfg_full", "ncs"),
            _c("tshirt", "t1_gfb_full_normals", "t1_gfb_full", "ncs"),
            _c("dress", "t2_gfg_full_normals", "t2_gfg_full", "ncs"),
        ),
    ),
    Conclusion(
        "two_views",
        "Late-fused two views beat one view (lower MSE, same loss)",
        (
            _c("tshirt", "t1_gfg_full_normals_2view_max", "t1_gfg_full_normals"),
            _c("dress", "t2_gfg_full_normals_2view_concat", "t2_gfg_full_normals"),
        ),
    ),
    Conclusion(
        "channel_concat",
        "Channel-concatenated early fusion does worse than one view (higher MSE)",
        (_c("tshirt", "t1_gfg_full", "t1_gfg_full_channelconcat"),),
    ),
    Conclusion(
        "gfb_vs_gfg",
        "GfB has lower MSE than GfG",
        (
            _c("tshirt", "t1_gfb_full", "t1_gfg_full"),
            _c("tshirt", "t1_gfb_full_normals", "t1_gfg_full_normals"),
        ),
    ),
    Conclusion(
        "compact_head",
        "Beyond the paper: the compact low-rank head beats the flatten head (lower MSE) at ~1/25 of its size",
        (
            _c("tshirt", "t1_gfg_full", "t1_gfg_full", heads=("lowrank", "flatten")),
            # a compact experiment that did not pool into t1_gfg_full (another head overridden)
            _c("tshirt", "t1_gfg_full_compact", "t1_gfg_full"),
        ),
    ),
)


SAMPLE_KEY = {"mse": "mse_mm2", "ncs": "ncs"}


def paired_standard_error(a: list[dict], b: list[dict], metric: str) -> tuple[float, int] | None:
    """Sequence-clustered standard error of the mean paired difference, and the sequence count;
    None when fewer than two sequences are shared."""
    key = SAMPLE_KEY[metric]
    other = {int(s["index"]): float(s[key]) for s in b}
    pairs = [(int(s["sequence"]), float(s[key]) - other[int(s["index"])]) for s in a
             if int(s["index"]) in other]  # fmt: skip
    n = len(pairs)
    if n < 2:
        return None
    mean = sum(d for _, d in pairs) / n
    resid = defaultdict(float)
    for seq, d in pairs:
        resid[seq] += d - mean
    k = len(resid)
    if k < 2:
        return None
    return math.sqrt(k / (k - 1) * sum(r * r for r in resid.values()) / n**2), k


def paper_means(a: dict, b: dict, metric: str) -> tuple[float, float] | None:
    """The paper's mean ``metric`` for rows ``a`` and ``b`` (its Tables 1 and 2), or None when
    it has no number for either. The paper's rows are its flatten head's; the gain between two
    of them is what the same comparison is expected to show with another head too."""

    def paper(row):
        hit = PAPER_NUMBERS.get(str(row.get("garment")), {}).get(row_label(row))
        return None if hit is None else hit[0 if metric == "mse" else 1][0]

    pa, pb = paper(a), paper(b)
    return None if pa is None or pb is None else (pa, pb)


def paper_gain(paper: tuple[float, float] | None, b_mean: float, metric: str) -> float | None:
    """The paper's gain of its ``a`` over its ``b`` in our units (for MSE its relative reduction
    times our ``b``; for NCS the difference); None without paper numbers or gain."""
    if paper is None:
        return None
    pa, pb = paper
    gain = (pb - pa) / pb * b_mean if metric == "mse" else pa - pb
    return gain if gain > 0 else None


def sequences_to_resolve(
    gain: float, se: float, clusters: int, expected: float | None
) -> int | None:
    """Test sequences at which an undecided paired comparison would get a verdict, if its
    ``gain`` and per-sequence spread stayed as measured and the standard error were all
    clustering: the rule above gives one once it is under ``max(|gain|, expected − gain) / 2``.
    None without clusters or when nothing short of an exact tie would do."""
    return to_resolve(gain, se**2, 0.0, clusters, 1, expected)["sequences"]


def _threshold(gain: float, expected: float | None) -> float:
    return max(abs(gain), (expected - gain) if expected is not None else 0.0) / 2


def to_resolve(
    gain: float, var_sequences: float, var_seeds: float, clusters: int, seeds: int,
    expected: float | None,
) -> dict:  # fmt: skip
    """What would decide an undecided comparison (see the module docstring): ``sequences`` at
    these seeds, ``seeds`` per row at these sequences, else ``scale``: both times that factor.
    Each None where it cannot do it alone (or nothing short of a tie would)."""
    t2 = _threshold(gain, expected) ** 2
    out = {"sequences": None, "seeds": None, "scale": None}
    if t2 <= 0 or clusters < 2 or var_sequences + var_seeds <= 0:
        return out
    if var_seeds < t2 and var_sequences > 0:
        out["sequences"] = math.ceil(clusters * var_sequences / (t2 - var_seeds))
    if var_sequences < t2 and var_seeds > 0:
        out["seeds"] = math.ceil(seeds * var_seeds / (t2 - var_sequences))
    out["scale"] = (var_sequences + var_seeds) / t2
    return out


def compare(a: dict, b: dict, metric: str, samples: tuple[list, list] | None = None) -> dict:
    """``a`` expected better than ``b`` on ``metric``: the numbers and the verdict.
    ``samples``: both rows' per-sample dicts (index, sequence, mse_mm2, ncs) for the paired test;
    ``a`` / ``b`` may carry ``{metric}_seed_var`` (the variance of their seed mean)."""
    ma, mb = a[f"{metric}_mean"], b[f"{metric}_mean"]
    paired = paired_standard_error(*samples, metric) if samples else None
    if paired is not None:
        se_sequences, clusters = paired
        method = f"paired, clustered by sequence ({clusters} sequences)"
    else:
        clusters = 0
        se_sequences = math.sqrt(
            a[f"{metric}_std"] ** 2 / max(a["n_test"], 1)
            + b[f"{metric}_std"] ** 2 / max(b["n_test"], 1)
        )
        method = "unpaired"
    var_seeds = float(a.get(f"{metric}_seed_var", 0.0)) + float(b.get(f"{metric}_seed_var", 0.0))
    seeds = min(int(a.get("seeds", 1)), int(b.get("seeds", 1)))
    if var_seeds > 0:
        method += (
            f", with the seed-to-seed variance ({a.get('seeds', 1)} and {b.get('seeds', 1)} seeds)"
        )
    se = math.sqrt(se_sequences**2 + var_seeds)
    gain = (mb - ma) if metric == "mse" else (ma - mb)  # > 0: the expected one is better
    paper = paper_means(a, b, metric)
    expected = paper_gain(paper, mb, metric)
    ruled_out = expected is not None and -2 * se <= gain <= 2 * se and gain + 2 * se < expected
    if gain > 2 * se:
        verdict = "holds"
    elif gain < -2 * se or ruled_out:
        verdict = "does not hold"
    else:
        verdict = "undecided"
    needed = {"sequences": None, "seeds": None, "scale": None}
    if verdict == "undecided" and paired is not None:
        needed = to_resolve(gain, se_sequences**2, var_seeds, clusters, seeds, expected)
    return {
        "paper": paper,
        "paper_gain": expected,
        "paper_ruled_out": ruled_out,
        "a_mean": ma,
        "b_mean": mb,
        "difference": ma - mb,
        "ratio": ma / mb if mb else float("nan"),
        "standard_error": se,
        "se_sequences": se_sequences,
        "se_seeds": math.sqrt(var_seeds),
        "se_method": method,
        "clusters": clusters,
        "seeds": seeds,
        "z": gain / se if se > 0 else float("inf") * (1 if gain > 0 else -1 if gain < 0 else 0),
        "verdict": verdict,
        "sequences_to_resolve": needed["sequences"],
        "seeds_to_resolve": needed["seeds"],
        "scale_to_resolve": needed["scale"],
        "a_mse": a["mse_mean"],
        "b_mse": b["mse_mean"],
    }


def _combine(verdicts: list[str]) -> str:
    if not verdicts:
        return "not run"
    if all(v == "holds" for v in verdicts):
        return "holds"
    if all(v == "does not hold" for v in verdicts):
        return "does not hold"
    if "holds" in verdicts and "does not hold" in verdicts:
        return "mixed"
    if "holds" in verdicts:
        return "holds in part"  # the others undecided
    if "does not hold" in verdicts:
        return "does not hold in part"
    return "undecided"


def _resolve(index: dict, c: Comparison) -> tuple[dict | None, dict | None]:
    """The two rows of comparison ``c``: the named heads, else the pair of heads whose rows have
    the most seeds (the fewer of the two counts first), a shared head breaking ties."""
    ra, rb = index.get((c.garment, c.expected_better), {}), index.get((c.garment, c.other), {})
    if c.heads is not None:  # the other head named, else any other (a test's pooled head)
        others = [r for h, r in sorted(rb.items()) if h != c.heads[0]]
        return ra.get(c.heads[0]), rb.get(c.heads[1], others[0] if others else None)
    if not ra or not rb:
        return None, None

    def rank(pair):
        (ha, a), (hb, b) = pair
        sa, sb = int(a.get("seeds", 1)), int(b.get("seeds", 1))
        return (min(sa, sb), ha == hb, sa + sb, ha, hb)

    (_, a), (_, b) = max(((x, y) for x in sorted(ra.items()) for y in sorted(rb.items())), key=rank)
    return a, b


def check_all(rows: list[dict], samples: list[dict] | None = None) -> dict:
    """Every conclusion on one split's rows (pooled over seeds: :mod:`garmentnet.eval.seeds`)
    and their per-sample values, if given -> ``{"by_key": {key: {...}}, "rows": [flat dicts]}``."""
    index = defaultdict(dict)
    for r in rows:
        index[(r["garment"], r["experiment"])][str(r.get("head") or "")] = r
    per = defaultdict(list)
    for s in samples or []:
        per[(s["garment"], s["experiment"], str(s.get("head") or ""))].append(s)
    split = rows[0].get("split", "") if rows else ""
    by_key, flat = {}, []
    for conclusion in CONCLUSIONS:
        results = []
        for c in conclusion.comparisons:
            a, b = _resolve(index, c)
            if a is None or b is None:
                continue
            pair = tuple(per[(r["garment"], r["experiment"], str(r.get("head") or ""))]
                         for r in (a, b))  # fmt: skip
            res = {"comparison": c, "a": a, "b": b,
                   **compare(a, b, c.metric, pair if all(pair) else None)}  # fmt: skip
            results.append(res)
            flat.append(
                {
                    "split": split,
                    "conclusion": conclusion.key,
                    "garment": c.garment,
                    "expected_better": c.expected_better,
                    "other": c.other,
                    "a_head": a.get("head", ""),
                    "b_head": b.get("head", ""),
                    "a_seeds": a.get("seeds", 1),
                    "b_seeds": b.get("seeds", 1),
                    "metric": c.metric,
                    **{k: res[k] for k in ("a_mean", "b_mean", "difference", "ratio")},
                    **{k: res[k] for k in ("standard_error", "se_sequences", "se_seeds")},
                    "se_method": res["se_method"],
                    "z": res["z"],
                    "verdict": res["verdict"],
                    "paper_gain": res["paper_gain"],
                    "paper_ruled_out": res["paper_ruled_out"],
                    "sequences_to_resolve": res["sequences_to_resolve"],
                    "seeds_to_resolve": res["seeds_to_resolve"],
                    "scale_to_resolve": res["scale_to_resolve"],
                    "a_mse": res["a_mse"],
                    "b_mse": res["b_mse"],
                }
            )
        by_key[conclusion.key] = {
            "conclusion": conclusion,
            "results": results,
            "verdict": _combine([r["verdict"] for r in results]),
        }
    return {"by_key": by_key, "rows": flat}
