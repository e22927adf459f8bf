"""The run's settings and stage times as the results page states them."""

from __future__ import annotations

import json

from garmentnet.eval.report_run import read_run, setting_section, stage_times, write_settings


def test_settings_and_stage_times_make_the_setup_lines(tmp_path):
    env = {"SIZE": "repro", "DRAWS": "1", "HEAD": "compact", "SEEDS": "1,2,3", "TRAINER": "cpu",
           "TRAIN_JOBS": "2", "EPOCHS_TSHIRT": "5", "EPOCHS_DRESS": "10"}  # fmt: skip
    write_settings(tmp_path / "settings.json", env)
    (tmp_path / "stages.tsv").write_text(
        "generate\t0\t1800\th\ntrain\t1800\t7800\th\ntrain\t100\t400\th\n"
    )
    (tmp_path / "generate").mkdir()
    summary = {"datasets": [{"root": "datasets/tshirt-repro", "garment": "tshirt",
                             "frames": 5279, "sequences": 225, "bodies": 25}]}  # fmt: skip
    (tmp_path / "generate" / "summary.json").write_text(json.dumps(summary))
    # a second worker's train line ran during generate: its own time, counted once in all
    assert stage_times(tmp_path / "stages.tsv") == {"generate": 1800.0, "train": 6300.0}
    run = read_run(tmp_path)
    assert run["settings"]["seeds"] == "1,2,3" and run["settings"]["logical_cpus"]
    text = "\n".join(setting_section(run, {"Table 1": "4000 training frames"}))
    assert (
        "HEAD=compact SEEDS=1,2,3" in text and "5279 frames in 225 sequences of 25 bodies" in text
    )
    assert "generate 30 min, train 1 h 45 min; **2 h 10 min** in all (stages overlapped" in text
    assert "Table 1**: 4000 training frames" in text


def test_no_run_directory_says_so(tmp_path):
    assert read_run(tmp_path) is None and read_run(None) is None
    assert "outside `scripts/reproduce.sh`" in setting_section(None, {})[0]
