"""evaluate.py: a Table 1 sweep -> results.md; bad input -> one line, exit 1, no traceback."""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
FAST = [
    "model.head=pooled", "data.batch_size=4", "data.eval_batch_size=4", "trainer.max_epochs=1",
    "trainer.limit_train_batches=2", "trainer.limit_val_batches=1", "trainer.num_sanity_val_steps=0",
    "trainer.enable_progress_bar=false", "trainer.enable_model_summary=false", "~logger",
    "media_every_n_epochs=0",
]  # fmt: skip


def run(script: str, args: list[str], cwd: Path, timeout: int = 900) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
    return subprocess.run([sys.executable, str(REPO / script), *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=timeout)  # fmt: skip


def one_line_error(proc: subprocess.CompletedProcess, *needles: str) -> str:
    assert proc.returncode != 0, proc.stdout[-2000:]
    err = proc.stderr.strip()
    assert "Traceback" not in proc.stderr and "Traceback" not in proc.stdout
    assert len(err.splitlines()) == 1, err
    for needle in needles:
        assert needle in err, err
    return err


@pytest.fixture(scope="module")
def checkpoint(tiny_dataset, tmp_path_factory) -> Path:
    """A checkpoint trained in-process for two steps."""
    from hydra import compose, initialize_config_dir

    from garmentnet.tasks.train import train

    tmp = tmp_path_factory.mktemp("eval_ckpt")
    with initialize_config_dir(config_dir=str(REPO / "conf"), version_base="1.3"):
        cfg = compose(
            "train",
            overrides=[
                f"paths.root_dir={tmp}",
                f"paths.output_dir={tmp / 'run'}",
                f"data.root={tiny_dataset}",
                *FAST,
            ],
        )
    return Path(train(cfg)["best_ckpt"])


@pytest.mark.slow
def test_table1_sweep_then_evaluate(tiny_dataset, tmp_path):
    sweep = tmp_path / "multirun"
    proc = run("train.py", ["-m", "experiment=glob(t1_*)", f"data.root={tiny_dataset}", f"hydra.sweep.dir={sweep}",
                            f"paths.root_dir={tmp_path}", "callbacks.model_checkpoint.save_weights_only=true",
                            *FAST], tmp_path)  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    best = sorted(sweep.glob("*/checkpoints/best.ckpt"))
    # the eight Table 1 rows + the channel-concat, compact-head and blend-anchor GfB rows
    assert len(best) == 11
    out = tmp_path / "eval" / "random"
    proc = run(
        "evaluate.py",
        [f"ckpt_glob={sweep}/**/best.ckpt", f"out_dir={out}", "timing_runs=2", "samples=2"],
        tmp_path,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (
        "flatten head" in proc.stdout and "pooled head" in proc.stdout
    )  # both heads' sizes printed
    from garmentnet.eval.tables import COLUMNS, PAPER_ROWS

    md = (out / "results.md").read_text()
    lines = md.splitlines()
    for label in PAPER_ROWS["tshirt"]:
        hit = [ln for ln in lines if ln.startswith(f"| {label} |")]
        assert hit and "| — |" not in hit[0], (label, md)
    with open(out / "results.csv") as f:
        reader = csv.DictReader(f)
        assert tuple(reader.fieldnames) == COLUMNS
        rows = list(reader)
    assert len(rows) == 11 and all(np.isfinite(float(r["mse_mean"])) for r in rows)
    from garmentnet.eval.baselines import KS

    for r in rows:  # both baselines on both metrics, and the learned fraction of the blind MSE
        assert int(r["knn_k"]) in KS and 0 < float(r["baseline_ncs"]) <= 1
        assert np.isfinite(float(r["knn_mse"])) and 0 < float(r["knn_ncs"]) <= 1
        learned = 1 - float(r["mse_mean"]) / float(r["baseline_mse"])
        assert float(r["learned"]) == pytest.approx(learned, abs=1e-3)
        assert r["timing_threads"] == "1" and r["timing_runtime"] in ("torch", "onnxruntime")
    assert len(list(out.glob("per_vertex_error_*.png"))) == 11
    assert {r["experiment"] for r in json.loads((out / "results.json").read_text())} >= {
        "t1_gfg_pca",
        "t1_gfb_full_normals",
    }
    check_report(out.parent, tmp_path / "docs", rows)


def check_report(eval_dir: Path, docs: Path, rows: list[dict]) -> None:
    """docs/results.md from the sweep's CSV: every table number is the CSV's, figures drawn."""
    import re

    from garmentnet.eval.report import main

    assert main(["--eval-dir", str(eval_dir), "--docs", str(docs)]) == 0
    assert (docs / "results" / "random.csv").read_text() == (
        eval_dir / "random" / "results.csv"
    ).read_text()
    md = (docs / "results.md").read_text()
    from garmentnet.eval.seeds import config_key

    by_exp = {config_key(r)[1:]: r for r in rows}  # t1_gfg_full_compact: t1_gfg_full, lowrank
    heads = {"flatten (paper)": "flatten", "compact": "lowrank"}
    # | paper row | the paper's MSE / NCS | experiment | head (seeds) | MSE | NCS | ... (one seed)
    table_rows = re.findall(
        r"^\| [^|]+ \| [^|]+ \| `(t1_\w+)` \| ([a-z ()]+) \(1\) \| (\d+) \| ([\d.]+) \|", md, re.M
    )
    assert len(table_rows) == 11, md
    for exp, head, mse, ncs in table_rows:
        r = by_exp[(exp, heads.get(head, head))]
        assert int(mse) == round(float(r["mse_mean"]))
        assert float(ncs) == round(float(r["ncs_mean"]), 3)
    verdicts = re.findall(
        r"^- \*\*.+: (holds|does not hold|undecided|mixed|holds in part|does not hold in part)\.\*\*$",
        md,
        re.M,
    )
    assert len(verdicts) == 7, md  # every conclusion of the T-shirt table has a verdict
    for name in ("per_vertex_tshirt.png", "samples_tshirt.png"):
        assert (docs / "results" / "figures" / name).stat().st_size > 10_000
        assert f"results/figures/{name}" in md
    assert (docs / "results" / "comparisons.csv").read_text().count("\n") >= 8
    with open(docs / "results" / "random_per_sample.csv") as f:
        per_sample = list(csv.DictReader(f))
    assert len(per_sample) == sum(int(r["n_test"]) for r in rows)  # every row, every test sample
    assert "clustered by sequence" in md
    assert "| GfG-MSE full frontal | 342 / 0.906 |" in md  # the paper's own numbers beside ours
    assert "## Does the main row read its image?" in md and "| random | `t1_gfg_full` |" in md
    assert "The random split decides" in md  # the conclusions at a glance
    # the page is what docs/results/ alone rebuilds, and a number edited by hand is caught
    from garmentnet.eval.report import render_page

    assert render_page(docs)[0] == md
    hit = re.search(r"\| `t1_gfg_pca` \| [^|]+ \| (\d+) \|", md)
    edited = md[: hit.start(1)] + str(int(hit.group(1)) + 1) + md[hit.end(1) :]
    assert render_page(docs)[0] != edited


def test_evaluate_one_checkpoint_into_run_dir(checkpoint, tmp_path):
    proc = run(
        "evaluate.py",
        [f"ckpt_glob={checkpoint}", f"hydra.run.dir={tmp_path / 'evalrun'}", "timing_runs=1"],
        tmp_path,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (tmp_path / "evalrun" / "results.csv").is_file() and (
        tmp_path / "evalrun" / "results.md"
    ).is_file()
    assert list((tmp_path / "evalrun").glob("per_vertex_error_00_*.png"))


def test_bad_input_missing_dataset(tmp_path):
    one_line_error(
        run("train.py", [f"data.root={tmp_path / 'nowhere'}", *FAST], tmp_path),
        "nowhere",
        "does not exist",
    )


def test_bad_input_other_format_version(tiny_dataset, tmp_path):
    root = tmp_path / "v2"
    shutil.copytree(tiny_dataset, root)
    manifest = json.loads((root / "manifest.json").read_text())
    manifest["format_version"] = 99
    (root / "manifest.json").write_text(json.dumps(manifest))
    one_line_error(run("train.py", [f"data.root={root}", *FAST], tmp_path), "format version")


def test_bad_input_template_mismatch(checkpoint, tiny_dataset, tmp_path):
    root = tmp_path / "other_topology"
    shutil.copytree(tiny_dataset, root)
    with np.load(root / "template.npz") as npz:
        template = {k: npz[k] for k in npz.files}
    template["faces"] = template["faces"][:, [0, 2, 1]]
    np.savez(root / "template.npz", **template)
    one_line_error(
        run(
            "evaluate.py",
            [f"ckpt_glob={checkpoint}", f"data.root={root}", f"out_dir={tmp_path / 'e'}"],
            tmp_path,
        ),
        "trained on template",
    )


def test_bad_input_truncated_checkpoint(checkpoint, tmp_path):
    bad = tmp_path / "truncated.ckpt"
    bad.write_bytes(checkpoint.read_bytes()[:1000])
    one_line_error(
        run("evaluate.py", [f"ckpt_glob={bad}", f"out_dir={tmp_path / 'e'}"], tmp_path),
        "truncated.ckpt",
        "truncated",
    )


def test_bad_input_unknown_config_key(tmp_path):
    one_line_error(run("train.py", ["no_such_key=1"], tmp_path), "no_such_key")
    one_line_error(run("evaluate.py", ["ckpt_glob=x", "model.head=flatten"], tmp_path), "model")


def test_blind_baseline_of_gfg_is_the_training_mean_garment(checkpoint, tiny_dataset, tmp_path):
    """baseline_mse (GfG) = MSE of the training split's mean garment against each test garment."""
    from garmentnet.checkpoint import load
    from garmentnet.data.datamodule import split_indices
    from garmentnet.data.format import open_dataset

    proc = run("evaluate.py", [f"ckpt_glob={checkpoint}", f"out_dir={tmp_path / 'e'}", "timing_runs=1",
                               "figures=false"], tmp_path)  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    with open(tmp_path / "e" / "results.csv") as f:
        row = next(csv.DictReader(f))
    data = load(checkpoint).hparams.config["data"]
    ds = open_dataset(tiny_dataset)
    splits = split_indices(ds, split=data["split"], test_fraction=data["test_fraction"],
                           val=data["val"], val_fraction=data["val_fraction"], seed=data["seed"])  # fmt: skip
    garment = ds.arrays["garment"].take(np.arange(len(ds))).astype(np.float64)
    mean = garment[splits["train"]].mean(0)
    expect = (((garment[splits["test"]] - mean) ** 2).sum(-1).mean(-1) * 1e6).mean()
    assert float(row["baseline_mse"]) == pytest.approx(expect, rel=1e-3)


def test_data_root_is_data_root_and_the_old_name_still_works(checkpoint, tiny_dataset, tmp_path):
    new = run("evaluate.py", [f"ckpt_glob={checkpoint}", f"data.root={tiny_dataset}",
                              f"out_dir={tmp_path / 'new'}", "timing_runs=1", "figures=false"],
              tmp_path)  # fmt: skip
    assert new.returncode == 0, new.stderr[-2000:]
    assert "deprecated" not in new.stdout + new.stderr
    old = run("evaluate.py", [f"ckpt_glob={checkpoint}", f"data_root={tiny_dataset}",
                              f"out_dir={tmp_path / 'old'}", "timing_runs=1", "figures=false"],
              tmp_path)  # fmt: skip
    assert old.returncode == 0, old.stderr[-2000:]
    assert "data_root= is deprecated: use data.root=" in old.stdout + old.stderr
    rows = [(tmp_path / d / "results.csv").read_text().splitlines()[1].split(",")[:12]
            for d in ("new", "old")]  # fmt: skip
    assert rows[0] == rows[1]  # the same dataset evaluated either way
