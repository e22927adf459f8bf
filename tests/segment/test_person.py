"""segment=auto on photos of a person: the shipped parser keeps the T-shirt and leaves out the
trousers, skin and backdrop; several people, a cut-off garment and no person are reported.

The photos are Mitsuba renders of anny's body in a shirt and trousers (``segment_scene``), a
kind of photo the parser also learnt from (``segment.synthetic``). The real-photo figures (CCP)
are in docs/real_photos.md (``garmentnet.eval.real_photos``)."""

from __future__ import annotations

import numpy as np
import pytest

from garmentnet.segment import SegmentationError, segment_auto, segment_person
from garmentnet.segment.person import grid_size, load_parser, parse

mi = pytest.importorskip("mitsuba")
from segment_scene import BLUE, STUDIO, iou, render  # noqa: E402

DARK = (0.05, 0.05, 0.07)  # dark trousers


@pytest.fixture(scope="module")
def person(scene_dir):
    image, shirt = render(scene_dir, res=256, garment=BLUE, trousers=DARK, studio=True)
    _, trousers = render(scene_dir, res=256, garment=BLUE, trousers=DARK, mask_of="trousers")
    return image, shirt, trousers


def test_shirt_without_trousers(person):
    image, shirt, trousers = person
    mask, notes = segment_person(image, "tshirt")
    assert mask.shape == shirt.shape and mask.dtype == bool
    assert iou(mask, shirt) >= 0.8
    assert (mask & trousers).sum() <= 0.02 * trousers.sum()


def test_two_people_warn_and_keep_one(person):
    image, shirt, _ = person
    gap = np.full((256, 64, 3), round(255 * STUDIO[0] ** (1 / 2.2)), np.uint8)  # a step apart
    pair = np.concatenate([image, gap, image[:, ::-1]], axis=1)
    mask, notes = segment_person(pair, "tshirt")
    assert any("2 people" in n for n in notes), notes
    left, right = mask[:, :256].sum(), mask[:, 320:].sum()
    assert min(left, right) <= 0.05 * max(left, right), "one person's shirt, not both"


def test_cut_off_garment_warns(person):
    image, shirt, _ = person
    rows = np.flatnonzero(shirt.any(1))
    cut = image[: (rows[0] + rows[-1]) // 2]  # the frame ends across the shirt
    mask, notes = segment_person(cut, "tshirt")
    assert mask.any() and any("runs off the frame (bottom" in n for n in notes), notes


def test_garment_alone_goes_to_grabcut(scene_dir):
    """No person: the paper's case (a garment on a uniform backdrop) is GrabCut's, exactly (its
    accuracy is test_segment's; this render's cast shadow is not part of the garment)."""
    image, _ = render(scene_dir, res=128, garment=BLUE, body=False)
    mask, notes = segment_person(image, "tshirt")
    assert any("no person" in n for n in notes), notes
    assert np.array_equal(mask, segment_auto(image))


def test_person_on_uniform_background(scene_dir):
    image, shirt = render(scene_dir, res=128, garment=BLUE, studio=True)
    mask, _ = segment_person(image, "tshirt")
    assert iou(mask, shirt) >= 0.9


def test_no_person_no_garment_is_one_line():
    with pytest.raises(SegmentationError, match="no garment"):
        segment_person(np.full((120, 100, 3), 200, np.uint8), "tshirt")


def test_parse_shapes_and_probabilities(person):
    image, _, _ = person
    result = parse(image[:200, :150])
    assert result.probs.shape[1:] == grid_size(200, 150, (256, 160)) == (256, 192)
    assert grid_size(100, 1000, (256, 160)) == (256, 512)  # very wide: letterboxed
    labels = result.labels()
    assert labels.dtype == np.uint8 and labels.max() < 7
    assert np.allclose(result.probs.sum(0), 1, atol=1e-4)
    assert result.margin(1).shape == (200, 150)


def test_weights_ship_and_load():
    net = load_parser()
    assert not net.training and net.input_size == (256, 160)
    with pytest.raises(SegmentationError, match="weights are missing"):
        load_parser("/nonexistent/parser.pt")


def test_garment_pieces_keep_what_a_strap_cuts_off_not_a_far_region():
    from garmentnet.segment.person import _garment_pieces

    mask = np.zeros((200, 200), bool)
    mask[60:140, 60:100] = True  # the garment's larger half
    mask[60:140, 102:130] = True  # cut off by a 2 px strap: kept
    mask[0:40, 160:200] = True  # a door panel in a corner, 1600 px, far away: left out
    mask[150:152, 10:12] = True  # a speck: left out
    kept = _garment_pieces(mask)
    assert kept[60:140, 60:130].sum() == mask[60:140, 60:130].sum()
    assert not kept[0:40, 160:200].any() and not kept[150:152, 10:12].any()


def test_dress_split_hands_a_dress_to_the_likelier_of_top_and_bottom():
    from garmentnet.segment.ccp import PARSER_CLASSES
    from garmentnet.segment.person import Parse

    u, d, lo = (PARSER_CLASSES.index(c) for c in ("upper", "dress", "lower"))
    probs = np.zeros((len(PARSER_CLASSES), 2, 1), np.float32)
    probs[[d, u, lo], 0, 0] = 0.6, 0.3, 0.1  # a dress pixel that looks more like a top
    probs[[d, u, lo], 1, 0] = 0.6, 0.1, 0.3  # ... more like shorts
    split = Parse(probs, (0, 2, 0, 1), (2, 1)).dress_split()
    assert np.allclose(split.probs.sum(0), 1) and not split.probs[d].any()
    assert np.allclose(split.probs[[u, lo], 0, 0], [0.75, 0.25])
    margin = split.margin((u, d), (2, 1))
    assert margin[0, 0] > 0 > margin[1, 0]  # the top is T-shirt, the shorts are not
