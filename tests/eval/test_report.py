from garmentnet.eval.report import _relative_error


def test_figures_rank_rows_by_their_blind_ratio_not_raw_mse():
    # a GfB row's MSE is measured around the frame's own body: lower by design, not better
    gfg = {"experiment": "t1_gfg_full", "mse_mean": "1139", "baseline_mse": "3500"}
    gfb_closest = {"experiment": "t1_gfb_full", "mse_mean": "183", "baseline_mse": "305"}
    rows = [gfg, gfb_closest]
    assert min(rows, key=_relative_error) is gfg
    assert max(rows, key=_relative_error) is gfb_closest


def test_a_row_without_a_blind_baseline_ranks_by_its_mse():
    assert _relative_error({"mse_mean": 12.0, "baseline_mse": ""}) == 12.0
    assert _relative_error({"mse_mean": 12.0, "baseline_mse": "nan"}) == 12.0
