"""Pooling a configuration's seeds: the mean, the spread, the variance a comparison adds."""

from __future__ import annotations

import math

import pytest

from garmentnet.eval.seeds import config_key, pool_rows, pool_samples


def run(experiment, seed, mse, ncs=0.9, head="lowrank"):
    return {"experiment": experiment, "garment": "tshirt", "head": head, "seed": seed,
            "mse_mean": mse, "mse_std": 10.0, "ncs_mean": ncs, "ncs_std": 0.01,
            "baseline_mse": 2000.0}  # fmt: skip


def test_a_compact_experiment_is_its_base_with_the_lowrank_head():
    assert config_key(run("t1_gfg_full_compact", 1, 0)) == ("tshirt", "t1_gfg_full", "lowrank")
    assert config_key(run("t1_gfg_full", 1, 0, head="flatten")) == (
        "tshirt",
        "t1_gfg_full",
        "flatten",
    )


def test_seeds_pool_into_mean_spread_and_variance_of_the_mean():
    rows = [run("t1_gfg_full", s, m) for s, m in ((1, 900.0), (2, 1000.0), (3, 1100.0))]
    rows.append(run("t1_gfg_full_compact", 4, 1000.0))  # the same configuration
    rows.append(run("t1_gfg_full", 1, 1500.0, head="flatten"))  # another
    pooled = {(r["experiment"], r["head"]): r for r in pool_rows(rows)}
    assert set(pooled) == {("t1_gfg_full", "lowrank"), ("t1_gfg_full", "flatten")}
    seeded = pooled[("t1_gfg_full", "lowrank")]
    assert seeded["seeds"] == 4 and seeded["mse_mean"] == pytest.approx(1000.0)
    sd = math.sqrt((100.0**2 * 2) / 3)
    assert seeded["mse_seed_sd"] == pytest.approx(sd)
    assert seeded["mse_seed_var"] == pytest.approx(sd**2 / 4)
    assert seeded["learned"] == pytest.approx(0.5)
    one = pooled[("t1_gfg_full", "flatten")]
    assert one["seeds"] == 1 and math.isnan(one["mse_seed_sd"]) and one["mse_seed_var_pooled"]
    # one seed borrows the relative variance of the seeded rows: (sd / 1000)² × 1500²
    assert one["mse_seed_var"] == pytest.approx((sd / 1000.0) ** 2 * 1500.0**2)


def test_without_any_seeded_row_nothing_is_borrowed():
    (one,) = pool_rows([run("t1_gfg_full", 1, 1000.0)])
    assert one["mse_seed_var"] == 0.0 and not one["mse_seed_var_pooled"]


def test_per_sample_values_average_over_seeds():
    samples = [
        {
            "experiment": "t1_gfg_full",
            "garment": "tshirt",
            "head": "lowrank",
            "seed": s,
            "index": i,
            "sequence": 0,
            "mse_mm2": m + i,
            "ncs": 0.9,
        }  # fmt: skip
        for s, m in ((1, 100.0), (2, 300.0))
        for i in (0, 1)
    ]
    out = {s["index"]: s for s in pool_samples(samples)}
    assert out[0]["mse_mm2"] == pytest.approx(200.0) and out[1]["mse_mm2"] == pytest.approx(201.0)
    assert out[0]["seeds"] == 2
