"""The real-photo evaluation: its summary, its groups, its refusal of a folder that is not CCP,
and the parser on four held-out CCP photos (the full figures are docs/real_photos.md's).

The CCP photos are the five shipped in tests/fixtures/ccp (README.md there), or, with
GARMENTNET_CCP pointing at a full Clothing Co-Parsing checkout (scripts/fetch_ccp.sh), that
checkout's, all 48 evaluation photos checked by sha256 first."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from garmentnet.eval.real_photos import sleeve_groups, summarize

# CCP photos 0150, 0193, 0244, 0408 (the first four of "tee_trousers") and 0214, with their labels
CCP_FIXTURE = Path(__file__).resolve().parents[1] / "fixtures" / "ccp"


def _ccp_root() -> str:
    return os.environ.get("GARMENTNET_CCP") or str(CCP_FIXTURE)


def _row(pid, group, method, iou, trousers):
    garment = "dress" if group == "dress" else "tshirt"
    return {"id": pid, "group": group, "garment": garment, "method": method, "iou": iou,
            "trousers_in_mask": trousers, "ms": 10.0, "notes": ""}  # fmt: skip


def test_summarize_counts_low_photos_and_trousers():
    rows = [
        _row("1", "tee_trousers", "parser", 0.9, 0.0),
        _row("2", "tee_trousers", "parser", 0.5, 0.05),
        _row("3", "dress", "parser", 0.8, ""),
        _row("1", "tee_trousers", "grabcut", 0.3, 0.4),
    ]
    s = summarize(rows)
    assert s["parser"]["mean_iou"] == pytest.approx(0.7333, abs=1e-4)
    assert s["parser"]["min_iou"] == 0.5 and s["parser"]["under_0.6"] == 1
    assert s["parser"]["tshirt_photos_with_trousers"] == 2
    assert s["parser"]["trousers_in_mask_over_2pct"] == 1
    assert s["grabcut"]["photos"] == 1


def test_sleeve_groups():
    rows = [("0150", 60.0, "hanging", ""), ("back_view", 58.0, "hanging", ""),
            ("taiji_10", 62.0, "hanging", "taiji"), ("taiji_372", 40.0, "away", "taiji"),
            ("arms_raised", 30.0, "away", ""), ("clip_0", 45.0, "", ""), ("0193", None, "hanging", "")]  # fmt: skip
    meshes = [{"id": i, "sleeve_angle": a, "pose": p, "person": who} for i, a, p, who in rows]
    g = sleeve_groups(meshes)
    assert g["arms_hanging_photos"] == 3 and g["arms_hanging_mean"] == pytest.approx(60.0)
    assert g["arms_away_photos"] == 2 and g["arms_away_mean"] == pytest.approx(35.0)
    assert g["difference_deg"] == pytest.approx(25.0)
    assert g["same_person"] == {"taiji": {"hanging": 62.0, "away": 40.0, "difference_deg": 22.0}}
    assert "clip_0" in g["per_photo"] and "0193" not in g["per_photo"]


def test_not_a_ccp_folder_is_one_line(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "garmentnet.eval.real_photos", "--ccp", str(tmp_path), "--check"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert proc.returncode == 1
    assert proc.stderr.strip().splitlines() == [
        f"error: {tmp_path}: not a Clothing Co-Parsing folder (needs photos/ and "
        "annotations/pixel-level/; see docs/real_photos.md)"
    ]


def test_parser_on_held_out_ccp_photos():
    from garmentnet.segment import segment_person
    from garmentnet.segment.ccp import eval_photos, read_labels, read_photo, target_mask

    root = _ccp_root()
    first4 = [q.id for q in eval_photos() if q.group == "tee_trousers"][:4]
    # a full checkout: all 48 photos' sha256 checked; the fixture: these four's
    checked = eval_photos(root, ids=None if os.environ.get("GARMENTNET_CCP") else first4)
    photos = [q for q in checked if q.group == "tee_trousers"][:4]
    assert [p.id for p in photos] == first4
    for p in photos:
        labels = read_labels(root, p.id)
        mask, _ = segment_person(read_photo(root, p.id), "tshirt")
        truth, trousers = target_mask(labels, "tshirt"), np.isin(labels, (25, 27, 31, 53))
        assert (mask & truth).sum() / (mask | truth).sum() >= 0.6, p.id
        assert (mask & trousers).sum() <= 0.02 * max(trousers.sum(), 1), p.id


def test_steps_figure_has_a_row_per_photo(tmp_path):
    import imageio.v3 as iio

    from garmentnet.eval.segmentation_figure import ROW_HEIGHT, steps_figure

    path = steps_figure(_ccp_root(), ["0150", "0214"], tmp_path / "steps.jpg")
    sheet = iio.imread(path)
    assert sheet.shape[0] == 2 * ROW_HEIGHT and sheet.shape[1] > 3 * ROW_HEIGHT // 2
    assert not list(tmp_path.glob(".*tmp*"))  # written under a temporary name, then renamed
