"""Segmentation on Mitsuba renders of a garment on an anny body, against the rendered mask.

The scene: anny's rest body (skin colour) wearing a T-shirt-like mesh (the body's torso and upper
arms offset 8 mm along the normals), in front of a backdrop that is uniform or a clutter of
random-coloured blocks. The known garment mask is a second render in which only the garment
emits and everything else is black, so it is exactly the visible garment, occlusions included.
"""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from garmentnet.segment import (
    SegmentationError,
    parse_scribbles,
    propagate,
    segment_auto,
    segment_mask,
    segment_scribbles,
)
from garmentnet.segment.video import propagation_seeds

mi = pytest.importorskip("mitsuba")
anny = pytest.importorskip("anny")
trimesh = pytest.importorskip("trimesh")

from segment_scene import BLUE, GREEN, RED, iou, render  # noqa: E402


def clutter_texture(seed: int = 0) -> np.ndarray:
    """A 12x12 grid of random colours (float32 RGB) as the cluttered backdrop."""
    rng = np.random.default_rng(seed)
    return np.repeat(np.repeat(rng.uniform(0, 1, (12, 12, 3)), 16, 0), 16, 1).astype(np.float32)


def scribbles_for(image: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """A user's strokes: red along the garment's skeleton, blue along the background's."""
    from skimage.morphology import skeletonize

    disk = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (9, 9))
    red = skeletonize(cv2.erode(mask.astype(np.uint8), disk).astype(bool))
    blue = skeletonize(cv2.erode((~mask).astype(np.uint8), disk).astype(bool))
    out = image.copy()
    out[blue] = (0, 0, 255)
    out[red] = (255, 0, 0)
    return out


@pytest.fixture(scope="module")
def uniform_scene(scene_dir):
    return render(scene_dir, garment=BLUE)


def test_auto_on_uniform_background(uniform_scene):
    image, known = uniform_scene
    assert 0.1 < known.mean() < 0.5, "the garment should fill a good part of the frame"
    mask = segment_auto(image)
    assert mask.shape == known.shape and mask.dtype == bool
    assert iou(mask, known) >= 0.9


def test_large_photos_are_cut_small_and_masks_come_back_full_size(uniform_scene):
    image, known = uniform_scene
    big = cv2.resize(image, (600, 500), interpolation=cv2.INTER_LINEAR)  # above MAX_SIDE
    big_known = cv2.resize(known.astype(np.uint8), (600, 500), interpolation=cv2.INTER_NEAREST)
    mask = segment_auto(big)
    assert mask.shape == (500, 600) and iou(mask, big_known > 0) >= 0.9
    strokes = cv2.resize(scribbles_for(image, known), (600, 500), interpolation=cv2.INTER_NEAREST)
    assert iou(segment_scribbles(big, strokes), big_known > 0) >= 0.9


def test_scribbles_on_cluttered_background(scene_dir):
    image, known = render(scene_dir, garment=RED, clutter=clutter_texture())
    scribbles = scribbles_for(image, known)
    mask = segment_scribbles(image, scribbles)
    assert iou(mask, known) >= 0.9
    # the red garment itself is not read as strokes when the scribbles are painted on the photo
    garment, _ = parse_scribbles(scribbles, known.shape, image)
    assert garment.sum() < 0.2 * known.sum()
    with pytest.raises(SegmentationError, match="no red"):
        parse_scribbles(image, known.shape, image)


def test_propagation_over_a_turning_sequence(scene_dir):
    frames, known = [], []
    for t in range(20):  # turns 1.5 degrees and steps 6 mm (about 0.6 px) per frame
        image, mask = render(
            scene_dir, res=112, spp=8, yaw=1.5 * t - 15, shift=0.006 * t, garment=GREEN
        )
        frames.append(image)
        known.append(mask)
    masks = propagate(frames, scribbles_for(frames[0], known[0]))
    scores = [iou(m, k) for m, k in zip(masks, known, strict=True)]
    assert len(masks) == 20
    assert min(scores) >= 0.85, [round(s, 3) for s in scores]


def test_propagation_seeds_shape_the_band():
    prev = np.zeros((40, 40), bool)
    prev[10:30, 10:30] = True
    seeds = propagation_seeds(prev, 3)
    assert seeds[20, 20] == cv2.GC_FGD and seeds[0, 0] == cv2.GC_BGD
    assert seeds[10, 20] == cv2.GC_PR_FGD and seeds[8, 20] == cv2.GC_PR_BGD


def test_no_garment_is_an_error():
    flat = np.full((64, 64, 3), 200, np.uint8)
    with pytest.raises(SegmentationError, match="segment_auto: segmentation found no garment"):
        segment_auto(flat)


def test_scribble_image_of_another_size(uniform_scene):
    image, known = uniform_scene
    scribbles = cv2.resize(scribbles_for(image, known), (100, 90))
    with pytest.raises(SegmentationError, match=r"scribbles: 100x90 px, but the photo is 128x128"):
        segment_scribbles(image, scribbles)


def test_scribbles_need_both_colours():
    blank = np.full((32, 32, 3), 255, np.uint8)
    blank[5:8, 5:20] = (230, 30, 30)
    with pytest.raises(SegmentationError, match="no blue"):
        parse_scribbles(blank, (32, 32))
    with pytest.raises(SegmentationError, match="no red"):
        parse_scribbles(np.full((32, 32, 4), 0, np.uint8), (32, 32))


def test_bad_image_arrays():
    with pytest.raises(SegmentationError, match=r"image: expected \(H, W, 3\) uint8"):
        segment_auto(np.zeros((64, 64), np.uint8))
    with pytest.raises(SegmentationError, match="image: expected"):
        segment_auto(np.zeros((64, 64, 3), np.float32))
    with pytest.raises(SegmentationError, match="frames: empty"):
        propagate([], np.ones((4, 4), bool))


def test_segment_mask_from_file(tmp_path):
    import imageio.v3 as iio

    m = np.zeros((48, 64), np.uint8)
    m[10:40, 20:50] = 255
    iio.imwrite(tmp_path / "m.png", m)
    mask = segment_mask(tmp_path / "m.png", (48, 64))
    assert mask.dtype == bool and mask.sum() == 30 * 30
    rgba = np.zeros((48, 64, 4), np.uint8)
    rgba[10:40, 20:50, 3] = 255
    iio.imwrite(tmp_path / "cut.png", rgba)
    assert segment_mask(tmp_path / "cut.png").sum() == 900  # alpha of a cut-out
    with pytest.raises(SegmentationError, match=r"m.png: 64x48 px, but the photo is 32x32"):
        segment_mask(tmp_path / "m.png", (32, 32))
    (tmp_path / "bad.png").write_text("not a png")
    with pytest.raises(SegmentationError, match="bad.png: not an image"):
        segment_mask(tmp_path / "bad.png")
    with pytest.raises(SegmentationError, match=r"mask: the mask is \(nearly\) empty"):
        segment_mask(np.zeros((48, 64), np.uint8))
