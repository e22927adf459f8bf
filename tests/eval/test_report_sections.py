"""The results page's data-recipe section: one table row per measured variant, numbers as given."""

from __future__ import annotations

from garmentnet.eval.report_sections import data_recipe_section


def _variant(**kw):
    v = {"data": "/x/tshirt-repro-d3", "split": "random", "epochs": 6, "optimizer_steps": 324, "mse_mean": 1579.4,
         "mse_std": 1291.0, "mse_over_blind": 0.451, "ncs_mean": 0.9351, "baseline_ncs": 0.911,
         "knn_mse": 2398.0, "beats_knn": True, "train_seconds": 229.0}  # fmt: skip
    return v | kw


def test_each_variant_is_a_row_and_a_row_that_loses_to_knn_says_so():
    result = {
        "machine": {"cpu": "a CPU", "logical_cpus": 2},
        "variants": {
            "gfg_d3_e6": _variant(),
            "gfg_d1_e16": _variant(
                data="/x/looks",
                epochs=16,
                mse_mean=2500.0,
                knn_mse=2400.0,
                beats_knn=False,
                train_seconds=None,
            ),  # fmt: skip
        },
    }
    lines = data_recipe_section(result)
    rows = [line for line in lines if line.startswith("| gfg_")]
    assert len(rows) == 2
    assert rows[0] == (
        "| gfg_d3_e6 | `tshirt-repro-d3` | random | 6 | 324 | 1579 ± 1291 | 0.45 | 0.935 (0.911) | 2398 | 229 |"
    )
    assert "2400 (not beaten)" in rows[1] and rows[1].endswith("| — |")
    assert "a CPU (2 cores)" in lines[0]


def test_the_rebuild_line_names_the_renders_per_frame():
    from garmentnet.eval.report_sections import rebuild_section

    one, three = "\n".join(rebuild_section("repro")), "\n".join(rebuild_section("repro", 3))
    assert "`make reproduce`" in one and "DRAWS" not in one and "--docs docs\n" in one + "\n"
    assert "`DRAWS=3 make reproduce`" in three
    assert "datasets/tshirt-repro-d3" in three and "--docs docs/results-3-renders" in three


def test_other_settings_write_to_a_folder_named_for_what_differs():
    from garmentnet.eval.report_sections import docs_dir

    assert docs_dir() == "docs" and docs_dir(1, "repro", "compact") == "docs"
    assert docs_dir(3) == "docs/results-3-renders"
    assert docs_dir(1, "paper") == "docs/results-paper-scale"
    assert docs_dir(1, "repro", "flatten") == "docs/results-flatten-head"


def test_the_default_page_points_at_the_other_settings_pages(tmp_path):
    from garmentnet.eval.report_sections import other_page_section

    assert other_page_section(tmp_path, 1) == []  # none written yet
    (tmp_path / "results-3-renders").mkdir()
    (tmp_path / "results-3-renders" / "results.md").write_text("# three renders\n")
    link = "[results-3-renders/results.md](results-3-renders/results.md)"
    assert link in other_page_section(tmp_path, 1)[0]
    assert other_page_section(tmp_path / "results-3-renders", 3) == []  # not from the page itself
