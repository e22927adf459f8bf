"""Photo / video / frame-folder loading: conversions and one-line errors for bad input."""

from __future__ import annotations

import imageio.v3 as iio
import numpy as np
import pytest
from PIL import Image

from garmentnet.infer.image_io import ImageInputError, load_frames, load_image, load_video


def gradient(h=48, w=64) -> np.ndarray:
    y, x = np.mgrid[:h, :w]
    return np.stack([x * 255 // (w - 1), y * 255 // (h - 1), np.full_like(x, 90)], 2).astype(
        np.uint8
    )


def test_rgb_png_roundtrip(tmp_path):
    rgb = gradient()
    iio.imwrite(tmp_path / "a.png", rgb)
    out = load_image(tmp_path / "a.png")
    assert out.dtype == np.uint8 and out.shape == (48, 64, 3)
    assert np.array_equal(out, rgb)


def test_grayscale_becomes_rgb(tmp_path):
    gray = gradient()[..., 0]
    iio.imwrite(tmp_path / "g.png", gray)
    out = load_image(tmp_path / "g.png")
    assert out.shape == (48, 64, 3) and np.array_equal(out[..., 1], gray)
    Image.fromarray(gray.astype(np.uint16) * 257).save(tmp_path / "g16.png")  # 16-bit grey
    assert np.array_equal(load_image(tmp_path / "g16.png")[..., 2], gray)


def test_rgba_is_composited_on_black(tmp_path):
    rgba = np.dstack([gradient(), np.zeros((48, 64), np.uint8)])
    rgba[:, 32:, 3] = 255
    rgba[:, 16:32, 3] = 128
    iio.imwrite(tmp_path / "c.png", rgba)
    out = load_image(tmp_path / "c.png")
    assert out.shape == (48, 64, 3)
    assert (out[:, :16] == 0).all()  # transparent -> black background
    assert np.array_equal(out[:, 32:], rgba[:, 32:, :3])  # opaque -> unchanged
    half = np.rint(rgba[:, 16:32, :3] * (128 / 255)).astype(np.uint8)
    assert np.abs(out[:, 16:32].astype(int) - half).max() <= 1


def test_exif_orientation_is_applied(tmp_path):
    img = Image.fromarray(gradient(40, 80))
    exif = img.getexif()
    exif[0x0112] = 6  # "rotate 90° clockwise to display"
    img.save(tmp_path / "phone.jpg", exif=exif)
    assert load_image(tmp_path / "phone.jpg").shape == (80, 40, 3)


def test_not_an_image(tmp_path):
    (tmp_path / "notes.png").write_text("certainly not a PNG")
    with pytest.raises(ImageInputError, match=r"notes.png: not an image") as e:
        load_image(tmp_path / "notes.png")
    assert "\n" not in str(e.value)
    with pytest.raises(ImageInputError, match=r"missing.jpg: no such file"):
        load_image(tmp_path / "missing.jpg")


def test_too_small(tmp_path):
    iio.imwrite(tmp_path / "tiny.png", gradient(20, 64))
    with pytest.raises(ImageInputError, match=r"tiny.png: 64x20 px, need at least 32 px"):
        load_image(tmp_path / "tiny.png")


def test_video_frames_and_fps(tmp_path):
    frames = [np.roll(gradient(64, 96), 4 * t, axis=1) for t in range(6)]
    iio.imwrite(tmp_path / "clip.mp4", np.stack(frames), plugin="FFMPEG", fps=30)
    out, fps = load_video(tmp_path / "clip.mp4")
    assert len(out) == 6 and out[0].shape == (64, 96, 3) and out[0].dtype == np.uint8
    assert fps == pytest.approx(30.0)
    assert np.abs(out[3].astype(int) - frames[3]).mean() < 8  # lossy codec, same picture
    assert len(load_video(tmp_path / "clip.mp4", max_frames=2)[0]) == 2
    kept = load_video(tmp_path / "clip.mp4", keep=[1, 4])[0]
    assert len(kept) == 2 and np.array_equal(kept[1], out[4])


def test_video_that_cannot_be_decoded(tmp_path):
    (tmp_path / "broken.mp4").write_bytes(b"\x00\x00\x00\x18ftypmp42" + b"\x13" * 500)
    with pytest.raises(ImageInputError, match=r"broken.mp4: cannot decode as video") as e:
        load_video(tmp_path / "broken.mp4")
    assert "\n" not in str(e.value)
    with pytest.raises(ImageInputError, match="no such file"):
        load_video(tmp_path / "none.mp4")


def test_frames_folder(tmp_path):
    for t in (1, 2, 10):  # natural order: 2 before 10
        iio.imwrite(tmp_path / f"frame_{t}.png", np.full((40, 40, 3), t, np.uint8))
    (tmp_path / "readme.txt").write_text("ignored")
    frames = load_frames(tmp_path)
    assert [int(f[0, 0, 0]) for f in frames] == [1, 2, 10]
    iio.imwrite(tmp_path / "frame_11.png", np.zeros((48, 40, 3), np.uint8))
    with pytest.raises(ImageInputError, match=r"frame_11.png: 40x48 px, but frame_1.png is 40x40"):
        load_frames(tmp_path)
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(ImageInputError, match="empty: no image files"):
        load_frames(empty)
