"""crop_resize on analytic masks: framing, padding, aspect, zero background, bad input."""

import numpy as np
import pytest

from garmentnet.data.preprocess import (
    EmptyMaskError,
    PreprocessError,
    crop_resize,
    crop_resize_batch,
)


def disc(h, w, cy, cx, r):
    y, x = np.mgrid[:h, :w]
    return (y - cy) ** 2 + (x - cx) ** 2 <= r**2


def bbox(mask):
    rows, cols = np.flatnonzero(mask.any(1)), np.flatnonzero(mask.any(0))
    return rows[0], rows[-1], cols[0], cols[-1]


def test_disc_is_centred_with_5px_padding():
    m = disc(200, 300, 120, 170, 40)
    img = np.zeros((200, 300, 3), np.uint8)
    img[m] = (200, 100, 50)
    out, om = crop_resize(img, m)
    assert out.shape == (64, 64, 3) and out.dtype == np.uint8
    assert om.shape == (64, 64) and om.dtype == np.uint8 and set(np.unique(om)) == {0, 255}
    r0, r1, c0, c1 = bbox(om > 0)
    # the disc's 81 px diameter maps to 64 - 2 * 5 = 54 px: 5 px margin on every side (±1 px)
    for lo in (r0, c0):
        assert 4 <= lo <= 6
    for hi in (r1, c1):
        assert 57 <= hi <= 59
    ys, xs = np.nonzero(om)
    assert abs(ys.mean() - 31.5) < 0.6 and abs(xs.mean() - 31.5) < 0.6
    # a uniform garment keeps its colour up to the silhouette (no dark fringe)
    assert np.abs(out[om > 0].astype(int) - (200, 100, 50)).max() <= 1


def test_background_is_exactly_zero_and_inside_mask():
    rng = np.random.default_rng(0)
    img = rng.integers(1, 256, (150, 120, 3), dtype=np.uint8)  # nonzero everywhere
    m = disc(150, 120, 70, 60, 30) | disc(150, 120, 100, 80, 12)
    out, om = crop_resize(img, m)
    assert (out[om == 0] == 0).all()
    assert ((out.max(-1) > 0) <= (om > 0)).all()  # image nonzero ⊆ mask


def test_aspect_is_kept_by_padding_the_shorter_side():
    m = np.zeros((300, 300), bool)
    m[50:250, 100:180] = True  # 200 tall, 80 wide
    _, om = crop_resize(np.full((300, 300, 3), 90, np.uint8), m)
    r0, r1, c0, c1 = bbox(om > 0)
    assert r1 - r0 + 1 == pytest.approx(54, abs=1)
    assert (c1 - c0 + 1) / (r1 - r0 + 1) == pytest.approx(80 / 200, abs=0.03)


def test_mask_touching_the_border_is_zero_padded():
    m = disc(100, 100, 0, 0, 30)  # a quarter disc in the corner
    out, om = crop_resize(np.full((100, 100, 3), 255, np.uint8), m)
    r0, r1, c0, c1 = bbox(om > 0)
    assert r1 - r0 == pytest.approx(53, abs=1) and c1 - c0 == pytest.approx(53, abs=1)
    assert (out[om == 0] == 0).all() and (out[om > 0] == 255).all()


def test_dtypes_agree():
    m = disc(90, 90, 45, 40, 25)
    rng = np.random.default_rng(1)
    img = rng.integers(0, 256, (90, 90, 3), dtype=np.uint8)
    ref = crop_resize(img, m)
    for image, mask in [
        (img / 255.0, m.astype(np.uint8) * 255),
        (img, m.astype(np.uint8)),
        (img.astype(np.float32) / 255, m.astype(np.float32)),
    ]:
        out = crop_resize(image, mask)
        assert np.abs(out[0].astype(int) - ref[0]).max() <= 1 and (out[1] == ref[1]).all()


def test_batch_and_size():
    m = np.stack([disc(80, 80, 40, 40, 20), disc(80, 80, 30, 50, 10)])
    imgs = np.full((2, 80, 80, 3), 0.5, np.float32)
    out, om = crop_resize_batch(imgs, m, size=32, pad=2)
    assert out.shape == (2, 32, 32, 3) and om.shape == (2, 32, 32)


def test_bad_input_raises():
    img = np.zeros((10, 10, 3), np.uint8)
    with pytest.raises(EmptyMaskError, match="empty"):
        crop_resize(img, np.zeros((10, 10), bool))
    assert issubclass(EmptyMaskError, ValueError)
    with pytest.raises(PreprocessError, match="mask must be"):
        crop_resize(img, np.ones((10, 11), bool))
    with pytest.raises(PreprocessError, match="image must be"):
        crop_resize(np.zeros((10, 10)), np.ones((10, 10), bool))
    with pytest.raises(PreprocessError, match="NaN"):
        crop_resize(np.full((10, 10, 3), np.nan), np.ones((10, 10), bool))
    with pytest.raises(PreprocessError, match="size > 2"):
        crop_resize(img, np.ones((10, 10), bool), size=10, pad=5)
