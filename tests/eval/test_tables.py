"""Row labels follow the paper; results.md holds Tables 1 and 2 in the paper's order."""

from __future__ import annotations

import csv

from garmentnet.eval.tables import (
    COLUMNS,
    PAPER_ROWS,
    loss_name,
    markdown,
    model_name,
    row_label,
    write_csv,
)


def row(**kw):
    base = dict(experiment="x", garment="tshirt", representation="gfg", space="full", model="squeezenet",
                head="flatten", views="front", input="rgb", loss="mse", mse_mean=1.0, mse_std=0.5,
                ncs_mean=0.9, ncs_std=0.01, n_test=3, params=10, size_mb=0.1, ms_per_image=1.0)  # fmt: skip
    return {**base, **kw}


def test_labels_match_the_paper_rows():
    t1 = [
        row(space="pca", loss="pca"),
        row(),
        row(input="silhouette"),
        row(loss="mse+normals"),
        row(loss="mse+normals_exp"),
        row(loss="mse+normals", views="front+back", model="late_fusion_max"),
        row(representation="gfb"),
        row(representation="gfb", loss="mse+normals"),
    ]
    assert [row_label(r) for r in t1] == PAPER_ROWS["tshirt"]
    # the paper's GfB is the per-frame closest anchor; this project's anchors are rows of their own
    assert row_label(row(representation="gfb_blend")) == "GfB(blend)-MSE full frontal"
    assert row_label(row(representation="gfb_fixed")) == "GfB(one anchor)-MSE full frontal"
    assert (
        row_label(row(loss="mse+normals", views="front+back", model="late_fusion_concat"))
        == PAPER_ROWS["dress"][3]
    )
    assert (
        row_label(row(views="front+back", model="channel_concat"))
        == "GfG-MSE channelConcat two views"
    )


def test_names_from_configs():
    assert (
        model_name({"_target_": "garmentnet.models.LateFusionRegressor", "pooling": "concat"})
        == "late_fusion_concat"
    )
    assert model_name({"_target_": "garmentnet.models.ChannelConcatRegressor"}) == "channel_concat"
    terms = {"mse": {"module": {"_target_": "garmentnet.losses.VertexMSE"}},
             "normals": {"module": {"_target_": "garmentnet.losses.NormalTerm", "exponent": 3}}}  # fmt: skip
    assert loss_name({"terms": terms}) == "mse+normals_exp"


def test_markdown_and_csv(tmp_path):
    rows = [
        row(experiment="t1_gfg_full"),
        row(experiment="t1_pooled", head="pooled"),
        row(garment="dress", loss="mse+normals"),
    ]
    md = markdown(rows)
    assert "## Table 1 (T-shirt)" in md and "## Table 2 (Dress)" in md
    lines = md.splitlines()
    full = [ln for ln in lines if ln.startswith("| GfG-MSE full frontal |")]
    assert (
        "t1_gfg_full" in full[0] and "1.0 ± 0.5" in full[0]
    )  # the flatten head takes the paper row
    assert any("t1_pooled" in ln for ln in lines)  # the other head is listed below
    assert (
        sum(ln.startswith("| GfG-PCA frontal | — |") for ln in lines) == 1
    )  # missing row shown empty
    path = write_csv(rows, tmp_path / "results.csv")
    with open(path) as f:
        reader = csv.DictReader(f)
        assert tuple(reader.fieldnames) == COLUMNS
        assert len(list(reader)) == 3
