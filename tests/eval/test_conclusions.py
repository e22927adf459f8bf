"""The verdict rule of the paper's conclusions on rows with known means and spreads."""

from __future__ import annotations

import math

import numpy as np
import pytest

from garmentnet.eval.conclusions import (
    CONCLUSIONS,
    check_all,
    compare,
    paired_standard_error,
    sequences_to_resolve,
)


def row(experiment, mse, ncs=0.8, std=100.0, n=100, garment="tshirt"):
    return {"experiment": experiment, "garment": garment, "mse_mean": mse, "mse_std": std,
            "ncs_mean": ncs, "ncs_std": 0.01, "n_test": n}  # fmt: skip


@pytest.mark.parametrize(
    ("mse_a", "mse_b", "verdict"),
    [
        (1000.0, 1100.0, "holds"),
        (1100.0, 1000.0, "does not hold"),
        (1000.0, 1020.0, "undecided"),
    ],
)
def test_compare_mse_two_standard_errors(mse_a, mse_b, verdict):
    # se = sqrt(100²/100 + 100²/100) = 14.14: 100 apart is 7 se, 20 apart is 1.4 se
    res = compare(row("a", mse_a), row("b", mse_b), "mse")
    assert res["standard_error"] == pytest.approx(math.sqrt(200.0))
    assert res["verdict"] == verdict
    assert res["difference"] == pytest.approx(mse_a - mse_b)


def test_compare_ncs_higher_is_better():
    assert compare(row("a", 1, ncs=0.9), row("b", 1, ncs=0.8), "ncs")["verdict"] == "holds"
    assert compare(row("a", 1, ncs=0.8), row("b", 1, ncs=0.9), "ncs")["verdict"] == "does not hold"


def test_check_all_combines_and_skips_missing_rows():
    rows = [
        row("t1_gfg_full", 1000.0),
        row("t1_gfg_pca", 1500.0),
        row("t1_gfg_full_silhouette", 1200.0),
        row("t2_gfg_full", 1500.0, garment="dress"),
        row("t2_gfg_full_silhouette", 1000.0, garment="dress"),
    ]
    out = check_all(rows)["by_key"]
    assert out["full_vs_pca"]["verdict"] == "holds"
    assert out["rgb_vs_silhouette"]["verdict"] == "mixed"  # holds on the T-shirt, not on the dress
    assert out["two_views"]["verdict"] == "not run"
    assert set(out) == {c.key for c in CONCLUSIONS}


def test_paired_standard_error_is_clustered_by_sequence():
    # differences a - b: sequence 1 -> [1, 1], sequence 2 -> [3, 3]; mean 2, cluster residual
    # sums -2 and +2: CR1 = sqrt(2/1 * (4 + 4) / 4²) = 1
    a = [{"index": i, "sequence": s, "mse_mm2": 10.0 + d, "ncs": 0.5}
         for i, (s, d) in enumerate([(1, 1), (1, 1), (2, 3), (2, 3)])]  # fmt: skip
    b = [
        {"index": i, "sequence": s, "mse_mm2": 10.0, "ncs": 0.5} for i, s in enumerate([1, 1, 2, 2])
    ]
    se, clusters = paired_standard_error(a, b, "mse")
    assert clusters == 2 and se == pytest.approx(1.0)
    # one shared sequence: no clustered estimate
    assert paired_standard_error(a[:2], b[:2], "mse") is None


def test_paired_comparison_sees_a_small_consistent_gain():
    # a is better than b by exactly 5 mm² on every sample, while the samples spread over ±1000:
    # unpaired, that is noise; paired, it is a certain gain
    rng = np.random.default_rng(0)
    base = rng.normal(2000.0, 1000.0, 60)
    a_s = [
        {"index": i, "sequence": i // 6, "mse_mm2": v - 5.0, "ncs": 0.5} for i, v in enumerate(base)
    ]
    b_s = [{"index": i, "sequence": i // 6, "mse_mm2": v, "ncs": 0.5} for i, v in enumerate(base)]
    a, b = row("a", base.mean() - 5.0, std=1000.0, n=60), row("b", base.mean(), std=1000.0, n=60)
    assert compare(a, b, "mse")["verdict"] == "undecided"
    paired = compare(a, b, "mse", (a_s, b_s))
    assert paired["verdict"] == "holds" and paired["se_method"].startswith("paired")


def paper_row(experiment, ncs, loss):
    """A T-shirt GfG full-space row the paper's Table 1 names, with NCS ``ncs`` ± 0.01."""
    return row(experiment, 1000.0, ncs=ncs) | {
        "representation": "gfg", "space": "full", "views": "front", "input": "rgb",
        "model": "squeezenet", "head": "flatten", "loss": loss}  # fmt: skip


@pytest.mark.parametrize(
    ("ncs_normals", "verdict"),
    [
        (0.8010, "does not hold"),  # +0.001 ± 0.0014: zero is in, the paper's +0.010 is out
        (0.8060, "holds"),  # +0.006: 4 standard errors
        (0.7950, "does not hold"),  # reversed
    ],
)
def test_a_gain_smaller_than_the_papers_does_not_hold(ncs_normals, verdict):
    # Table 1: GfG-MSE+normals 0.916 vs GfG-MSE 0.906 NCS, a gain of +0.010
    res = compare(paper_row("n", ncs_normals, "mse+normals"), paper_row("m", 0.800, "mse"), "ncs")
    assert res["paper"] == pytest.approx((0.916, 0.906))
    assert res["paper_gain"] == pytest.approx(0.010)
    assert res["verdict"] == verdict
    assert res["paper_ruled_out"] == (ncs_normals == 0.8010)


def test_without_paper_numbers_a_small_difference_stays_undecided():
    # one anchor per vertex is not a paper row: no paper gain to rule out
    a = paper_row("c", 0.801, "mse+normals") | {"representation": "gfb_fixed"}
    res = compare(a, paper_row("m", 0.8, "mse") | {"representation": "gfb_fixed"}, "ncs")
    assert res["paper"] is None and res["verdict"] == "undecided"


def test_the_paper_gain_is_expected_of_another_head_too():
    a, b = paper_row("c", 0.801, "mse+normals") | {"head": "lowrank"}, paper_row("m", 0.8, "mse")
    assert compare(a, b, "ncs")["paper"] == (0.916, 0.906)


def test_seed_variance_widens_the_standard_error_and_can_undecide():
    a, b = row("a", 1000.0), row("b", 1100.0)  # 7 standard errors apart on the test set alone
    assert compare(a, b, "mse")["verdict"] == "holds"
    noisy = compare(a | {"mse_seed_var": 50.0**2, "seeds": 3}, b | {"mse_seed_var": 50.0**2}, "mse")
    assert noisy["standard_error"] == pytest.approx(math.sqrt(200.0 + 2 * 50.0**2))
    assert noisy["se_seeds"] == pytest.approx(math.sqrt(2) * 50.0)
    assert noisy["verdict"] == "undecided" and "seed-to-seed" in noisy["se_method"]


def test_to_resolve_names_sequences_seeds_or_both():
    from garmentnet.eval.conclusions import to_resolve

    # threshold (gain 10, no paper) 5 -> variance 25 to reach
    only_sequences = to_resolve(10.0, 40.0, 0.0, 20, 3, None)
    assert (
        only_sequences["sequences"] == math.ceil(20 * 40 / 25) and only_sequences["seeds"] is None
    )
    seeds = to_resolve(10.0, 5.0, 40.0, 20, 3, None)
    assert seeds["seeds"] == math.ceil(3 * 40 / 20) and seeds["sequences"] is None
    both = to_resolve(10.0, 30.0, 30.0, 20, 3, None)
    assert both["sequences"] is None and both["seeds"] is None
    assert both["scale"] == pytest.approx(60 / 25)


def test_check_all_compares_rows_of_the_shared_head_and_named_heads():
    rows = [
        row("t1_gfg_full", 1000.0) | {"head": "lowrank", "seeds": 3},
        row("t1_gfg_full", 1400.0) | {"head": "flatten", "seeds": 1},
        row("t1_gfg_full_silhouette", 1200.0) | {"head": "lowrank", "seeds": 3},
        row("t1_gfg_pca", 1300.0) | {"head": "flatten", "seeds": 3},
    ]
    out = check_all(rows)["by_key"]
    silhouette = out["rgb_vs_silhouette"]["results"][0]
    assert silhouette["a"]["head"] == "lowrank" and silhouette["b"]["mse_mean"] == 1200.0
    # PCA has its own head: the seeded full row, not the one-seed flatten row sharing its name
    pca = out["full_vs_pca"]["results"][0]
    assert (pca["a"]["head"], pca["b"]["head"]) == ("lowrank", "flatten")
    compact = out["compact_head"]["results"][0]
    assert (compact["a"]["head"], compact["b"]["head"]) == ("lowrank", "flatten")


def test_sequences_to_resolve_is_the_power_estimate():
    # issue 12's two-view comparison: 26 mm² better, clustered SE 55 over 37 sequences, the
    # paper's gain 28 mm²: a verdict needs SE under max(26, 2) / 2 = 13 -> 37 · (55/13)² ≈ 663
    assert sequences_to_resolve(26.0, 55.0, 37, 28.0) == math.ceil(37 * (55 / 13) ** 2)
    # no paper gain: the difference alone decides; worse than expected: the same rule
    assert sequences_to_resolve(-10.0, 10.0, 20, None) == 80
    # the paper's gain far from ours rules it out sooner than our difference decides
    assert sequences_to_resolve(2.0, 10.0, 20, 30.0) == math.ceil(20 * (10 / 14) ** 2)
    assert sequences_to_resolve(0.0, 10.0, 20, None) is None  # an exact tie: never
    assert sequences_to_resolve(5.0, 10.0, 1, None) is None  # no clusters


def test_an_undecided_paired_comparison_says_what_would_resolve_it():
    rng = np.random.default_rng(1)
    diffs = rng.normal(3.0, 40.0, 40)  # a gain of ~3 mm² in noise of 40 over 10 sequences
    a_s = [{"index": i, "sequence": i // 4, "mse_mm2": 1000.0 - d, "ncs": 0.5}
           for i, d in enumerate(diffs)]  # fmt: skip
    b_s = [{"index": i, "sequence": i // 4, "mse_mm2": 1000.0, "ncs": 0.5} for i in range(40)]
    a, b = row("a", 1000.0 - diffs.mean()), row("b", 1000.0)
    res = compare(a, b, "mse", (a_s, b_s))
    assert res["verdict"] == "undecided" and res["clusters"] == 10
    assert res["sequences_to_resolve"] > 10
    assert compare(a, b, "mse")["sequences_to_resolve"] is None  # unpaired: no cluster count
    strong = compare(row("a", 900.0), row("b", 1000.0), "mse")
    assert strong["verdict"] == "holds" and strong["sequences_to_resolve"] is None
