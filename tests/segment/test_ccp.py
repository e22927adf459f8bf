"""The CCP reader: label folding, the evaluation list and its checksums, bad folders."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from garmentnet.segment.ccp import (
    PARSER_CLASSES,
    CCPError,
    annotated_ids,
    eval_photos,
    fold_labels,
    target_mask,
)

CCP_FIXTURE = Path(__file__).resolve().parents[1] / "fixtures" / "ccp"  # 5 of the 48 photos


def test_fold_labels_separates_garment_from_what_surrounds_it():
    # CCP ids: 0 null, 51 t-shirt, 5 blouse, 14 dress, 25 jeans, 42 skirt, 41 skin, 19 hair,
    # 13 coat, 39 shoes
    ids = np.array([[0, 51, 5, 14, 25], [42, 41, 19, 13, 39]], np.uint8)
    names = [[PARSER_CLASSES[c] for c in row] for row in fold_labels(ids)]
    assert names == [
        ["background", "upper", "upper", "dress", "lower"],
        ["lower", "skin", "hair", "other", "other"],
    ]


def test_target_mask_is_the_exact_label():
    labels = np.array([[51, 5, 14]], np.uint8)
    assert target_mask(labels, "tshirt").tolist() == [[True, False, False]]
    assert target_mask(labels, "dress").tolist() == [[False, False, True]]


def test_evaluation_list():
    photos = eval_photos()
    assert len(photos) == 48 and len({p.id for p in photos}) == 48
    groups = {g: sum(p.group == g for p in photos) for g in {p.group for p in photos}}
    assert groups == {"tee_trousers": 24, "tee_shorts_skirt": 8, "dress": 16}
    assert all(len(p.photo_sha256) == 64 and len(p.anno_sha256) == 64 for p in photos)


def test_not_a_ccp_folder(tmp_path):
    with pytest.raises(CCPError, match="not a Clothing Co-Parsing folder"):
        annotated_ids(tmp_path)


def test_a_changed_file_is_refused(tmp_path):
    (tmp_path / "photos").mkdir()
    (tmp_path / "annotations" / "pixel-level").mkdir(parents=True)
    first = eval_photos()[0]
    (tmp_path / "photos" / f"{first.id}.jpg").write_bytes(b"not the photo")
    with pytest.raises(CCPError, match="sha256 differs"):
        eval_photos(tmp_path)
    (tmp_path / "photos" / f"{first.id}.jpg").unlink()
    with pytest.raises(CCPError, match="missing"):
        eval_photos(tmp_path)


def test_a_subset_folder_checks_only_the_ids_asked_for():
    ids = ["0214", "0150", "0193", "0244", "0408"]
    photos = eval_photos(CCP_FIXTURE, ids=ids)  # the shipped files match the recorded sha256
    assert [p.id for p in photos] == ["0150", "0193", "0244", "0408", "0214"]  # the list's order
    assert [p.garment for p in photos] == ["tshirt"] * 4 + ["dress"]
    with pytest.raises(CCPError, match="missing from the CCP folder"):
        eval_photos(CCP_FIXTURE)  # a checkout must hold all 48
    with pytest.raises(CCPError, match="not in the evaluation list: 0001"):
        eval_photos(CCP_FIXTURE, ids=["0150", "0001"])
