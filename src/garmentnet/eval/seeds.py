"""Runs of one configuration trained with several seeds, pooled into one row.

A configuration is ``(garment, experiment, head)``: an experiment named ``X_compact`` is ``X``
with the low-rank head (``conf/experiment/t1_gfg_full_compact.yaml``), so it pools with ``X``
trained under ``model.head=lowrank`` (what ``scripts/reproduce.sh`` does with ``HEAD=compact``).
Every seed of a reproduction is trained on the same split (``data.seed`` is fixed; ``seed`` sets
the initialization and the data order), so the seeds see the same test samples.

The pooled row keeps the seeds' mean of each test metric (``mse_mean``, ``ncs_mean``), their
spread (``mse_seed_sd``: the standard deviation over seeds, NaN for one seed), the seed count
(``seeds``), and ``mse_seed_var``: the variance of the seed mean, ``sd² / seeds``. A row trained
with one seed has no spread of its own; it borrows the relative seed-to-seed variance pooled over
the rows that have several (``(sd / error)²`` averaged, the error being MSE or 1 − NCS), so that
a comparison's standard error still counts the training noise. The pooled per-sample values are
each test sample's mean over the seeds: the paired test of :mod:`garmentnet.eval.conclusions`
compares the seed-averaged models.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Iterable, Mapping

__all__ = ["config_key", "pool_rows", "pool_samples", "relative_seed_variance"]

COMPACT_SUFFIX = "_compact"
METRICS = ("mse", "ncs")


def config_key(row: Mapping) -> tuple[str, str, str]:
    """``(garment, experiment, head)``, ``X_compact`` with the low-rank head read as ``X``."""
    experiment, head = str(row["experiment"]), str(row.get("head") or "")
    if experiment.endswith(COMPACT_SUFFIX) and head == "lowrank":
        experiment = experiment[: -len(COMPACT_SUFFIX)]
    return str(row["garment"]), experiment, head


def _error(metric: str, value: float) -> float:
    return value if metric == "mse" else 1.0 - value


def _seed(row: Mapping) -> str:
    return str(row.get("seed", ""))


def relative_seed_variance(pooled: Iterable[Mapping], metric: str) -> float | None:
    """The mean ``(seed sd / error)²`` over rows with two or more seeds; None if there are none."""
    ratios = [
        (float(r[f"{metric}_seed_sd"]) / _error(metric, float(r[f"{metric}_mean"]))) ** 2
        for r in pooled
        if int(r["seeds"]) > 1 and _error(metric, float(r[f"{metric}_mean"])) > 0
    ]
    return sum(ratios) / len(ratios) if ratios else None


def pool_rows(rows: Iterable[Mapping]) -> list[dict]:
    """One row per configuration (see the module docstring), in first-seen order."""
    groups: dict[tuple, list[Mapping]] = defaultdict(list)
    for r in rows:
        groups[config_key(r)].append(r)
    pooled = []
    for (_, experiment, _), runs in groups.items():
        runs = sorted(runs, key=_seed)
        row = {**runs[0], "experiment": experiment, "seeds": len(runs)}
        row["seed"] = ",".join(_seed(r) for r in runs)
        for m in METRICS:
            values = [float(r[f"{m}_mean"]) for r in runs]
            mean = sum(values) / len(values)
            row[f"{m}_mean"] = mean
            # the spread over test samples, averaged over the seeds (the tables' ± per sample)
            row[f"{m}_std"] = sum(float(r[f"{m}_std"]) for r in runs) / len(runs)
            k = len(values)
            sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (k - 1)) if k > 1 else math.nan
            row[f"{m}_seed_sd"] = sd
        blind = float(row.get("baseline_mse") or "nan")
        row["learned"] = round(1.0 - row["mse_mean"] / blind, 4) if blind > 0 else ""
        pooled.append(row)
    for m in METRICS:
        borrowed = relative_seed_variance(pooled, m)
        for row in pooled:
            k = int(row["seeds"])
            if k > 1:
                row[f"{m}_seed_var"] = row[f"{m}_seed_sd"] ** 2 / k
                row[f"{m}_seed_var_pooled"] = False
            else:  # no spread of its own: the pooled relative variance (0 when none is known)
                error = _error(m, row[f"{m}_mean"])
                row[f"{m}_seed_var"] = (borrowed or 0.0) * error**2
                row[f"{m}_seed_var_pooled"] = borrowed is not None
    return pooled


def pool_samples(samples: Iterable[Mapping]) -> list[dict]:
    """Per-sample values (``PER_SAMPLE_COLUMNS``) averaged over the seeds of a configuration."""
    groups: dict[tuple, list[Mapping]] = defaultdict(list)
    for s in samples:
        groups[(*config_key(s), int(s["index"]))].append(s)
    out = []
    for (garment, experiment, head, index), runs in groups.items():
        out.append(
            {
                **runs[0],
                "garment": garment,
                "experiment": experiment,
                "head": head,
                "index": index,
                "seeds": len(runs),
                "mse_mm2": sum(float(s["mse_mm2"]) for s in runs) / len(runs),
                "ncs": sum(float(s["ncs"]) for s in runs) / len(runs),
            }
        )
    return out
