"""Loading photos, videos and frame folders for inference, with one-line errors.

Every loader returns uint8 RGB frames (H, W, 3), whatever the file holds:

- grayscale (and grey + alpha) is replicated to three channels: the network was trained on RGB
  renders and a grey photo is still a valid (if harder) input;
- an alpha channel is **composited on black**: a cut-out PNG's transparent pixels become the
  zero background that the network's inputs have (crop_resize zeroes the background as well),
  and automatic segmentation then sees a uniform backdrop;
- 16-bit and float images are scaled to 8 bits; EXIF orientation is applied (phone photos are
  often stored sideways with a rotation tag);
- images smaller than 32 px on a side are refused: the garment crop is resized to 64×64 and a
  photo that small carries no shape to regress.

Errors are `ImageInputError` (a ValueError) whose message is ``<path>: <problem>``.
"""

from __future__ import annotations

import logging
import re
from pathlib import Path

import numpy as np

from garmentnet.errors import GarmentnetError

__all__ = [
    "IMAGE_SUFFIXES",
    "ImageInputError",
    "load_frames",
    "load_image",
    "load_video",
    "to_rgb8",
]

MIN_SIDE = 32
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")
log = logging.getLogger(__name__)


class ImageInputError(GarmentnetError):
    """A photo, video or frame folder cannot be used as input."""


def to_rgb8(a: np.ndarray, what: str = "image") -> np.ndarray:
    """Convert an (H, W), (H, W, 1|2|3|4) image of any integer/float dtype to (H, W, 3) uint8."""
    a = np.asarray(a)
    if a.ndim == 3 and a.shape[2] == 1:
        a = a[..., 0]
    if a.ndim not in (2, 3) or (a.ndim == 3 and a.shape[2] not in (2, 3, 4)):
        raise ImageInputError(f"{what}: expected an (H, W) or (H, W, 1-4) image, got {a.shape}")
    if min(a.shape[:2]) < MIN_SIDE:
        raise ImageInputError(
            f"{what}: {a.shape[1]}x{a.shape[0]} px, need at least {MIN_SIDE} px on each side"
        )
    if a.dtype == np.uint8 and a.ndim == 3 and a.shape[2] == 3:
        return a  # the common case (JPEG, PNG, video frames): no copy, no float round trip
    if a.dtype == bool:
        a = a.astype(np.uint8) * 255
    if np.issubdtype(a.dtype, np.floating):
        if not np.isfinite(a).all():
            raise ImageInputError(f"{what}: contains NaN or inf")
        peak = 1.0 if a.max() <= 1.0 else 255.0  # float images come as [0, 1] or [0, 255]
    elif np.issubdtype(a.dtype, np.integer):
        # 16-bit files may arrive as uint16 or int32 (pillow's "I" mode): scale by 16 bits then
        peak = 255.0 if a.dtype.itemsize == 1 else 65535.0 if a.max() <= 65535 else a.max()
    else:
        raise ImageInputError(f"{what}: unsupported pixel type {a.dtype}")
    f = np.clip(a.astype(np.float32) / np.float32(peak), 0.0, 1.0)
    if f.ndim == 2:
        log.info("%s: grayscale, replicated to RGB", what)
        f = np.repeat(f[..., None], 3, axis=2)
    elif f.shape[2] in (2, 4):
        log.info("%s: alpha channel composited on black", what)
        color = f[..., :-1] if f.shape[2] == 4 else np.repeat(f[..., :1], 3, axis=2)
        f = color * f[..., -1:]
    return np.rint(f * 255.0).astype(np.uint8)


def load_image(path: str | Path) -> np.ndarray:
    """A photo as (H, W, 3) uint8 RGB; ImageInputError for a missing, undecodable or tiny file."""
    import imageio.v3 as iio

    path = Path(path)
    if not path.is_file():
        raise ImageInputError(f"{path}: no such file")
    try:
        a = iio.imread(path, plugin="pillow", rotate=True)  # rotate: apply the EXIF orientation
    except Exception as e:  # pillow/imageio raise many types for non-images
        raise ImageInputError(f"{path}: not an image ({type(e).__name__})") from None
    if a.ndim == 4:  # animated GIF / multi-page TIFF: the first frame is the photo
        a = a[0]
    return to_rgb8(a, str(path))


def load_video(
    path: str | Path, *, max_frames: int | None = None, keep: list[int] | None = None
) -> tuple[list[np.ndarray], float]:
    """The frames of a clip as (H, W, 3) uint8 RGB (ffmpeg), and its frames per second.
    ``keep``: only these frame indices (in clip order), decoding no further than the last."""
    import imageio.v3 as iio

    path = Path(path)
    if not path.is_file():
        raise ImageInputError(f"{path}: no such file")
    frames: list[np.ndarray] = []
    try:
        fps = float(iio.immeta(path, plugin="FFMPEG").get("fps") or 0.0)
        wanted, last = (set(keep), max(keep)) if keep else (None, None)
        for i, frame in enumerate(iio.imiter(path, plugin="FFMPEG")):
            if wanted is None or i in wanted:
                frames.append(to_rgb8(frame, f"{path} frame {i}"))
            if (max_frames is not None and len(frames) >= max_frames) or (
                last is not None and i >= last
            ):
                break
    except ImageInputError:
        raise
    except Exception as e:  # ffmpeg's failures surface as OSError, RuntimeError, StopIteration…
        why = (str(e).strip().splitlines() or [type(e).__name__])[0].replace(f"{path}: ", "")
        why = why if len(why) <= 100 else why[:99] + "…"
        raise ImageInputError(f"{path}: cannot decode as video ({why})") from None
    if not frames:
        raise ImageInputError(f"{path}: video has no frames")
    return frames, fps


def _natural(name: str) -> list:
    """Sort key that puts frame_2 before frame_10."""
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", name)]


def load_frames(folder: str | Path, *, max_frames: int | None = None) -> list[np.ndarray]:
    """The images of a folder in natural name order, all (H, W, 3) uint8 of one size."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ImageInputError(f"{folder}: not a directory")
    files = sorted(
        (p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES),
        key=lambda p: _natural(p.name),
    )
    if not files:
        raise ImageInputError(f"{folder}: no image files ({', '.join(IMAGE_SUFFIXES)})")
    frames = [load_image(p) for p in files[:max_frames]]
    for p, frame in zip(files, frames, strict=False):
        if frame.shape != frames[0].shape:
            raise ImageInputError(
                f"{p}: {frame.shape[1]}x{frame.shape[0]} px, but {files[0].name} is "
                f"{frames[0].shape[1]}x{frames[0].shape[0]} px"
            )
    return frames
