"""User-guided segmentation: scribbles (red = garment, blue = background) and ready-made masks.

For cluttered backgrounds the paper lets the user draw a few strokes; the strokes become hard
GrabCut constraints (``GC_FGD`` / ``GC_BGD``) and train the two colour GMMs, every other pixel
starts as *probable background*, so the garment model is learnt only from what the user marked
and the cut grows the garment from the red strokes over pixels of the same colours.

A scribble image is an RGB(A) image of the photo's size: strokes on a white/black/transparent
canvas, or the photo itself with strokes painted on. A pixel is a red stroke when R ≥ 160 and
G, B ≤ 100 (blue alike) — bounds that pure brush colours keep through JPEG and anti-aliasing —
and, when the photo is known, when it also differs from the photo by more than 48 in some
channel: a red garment under a photo-based scribble image is not a stroke, a brush of pure red
(255, 0, 0) painted on it still is.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from garmentnet.segment.grabcut import (
    MAX_SIDE,
    SegmentationError,
    check_image,
    clean_mask,
    downscaled,
    grabcut,
    require_garment,
    resized_mask,
)

__all__ = ["parse_scribbles", "segment_mask", "segment_scribbles"]

HIGH, LOW, CHANGED = 160, 100, 48


def parse_scribbles(
    scribbles, shape: tuple[int, int], photo: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Split a scribble image into garment and background strokes.

    Args:
        scribbles: (H, W, 3) or (H, W, 4) uint8 RGB(A); transparent pixels (alpha < 128) are no
            stroke.
        shape: (H, W) of the photo; a scribble image of another size is an error (a resized
            scribble would no longer mark the pixels the user meant).
        photo: the (H, W, 3) uint8 photo, to tell painted strokes from the photo's own colours.

    Returns:
        ``garment`` (H, W) bool and ``background`` (H, W) bool.
    """
    s = np.asarray(scribbles)
    if s.ndim != 3 or s.shape[2] not in (3, 4) or s.dtype != np.uint8:
        raise SegmentationError(
            f"scribbles: expected (H, W, 3|4) uint8 RGB(A), got {s.dtype} {s.shape}"
        )
    if s.shape[:2] != tuple(shape):
        raise SegmentationError(
            f"scribbles: {s.shape[1]}x{s.shape[0]} px, but the photo is {shape[1]}x{shape[0]} px"
        )
    r, g, b = (s[..., c].astype(np.int16) for c in range(3))
    drawn = s[..., 3] >= 128 if s.shape[2] == 4 else np.ones(shape, bool)
    if photo is not None:
        drawn &= np.abs(s[..., :3].astype(np.int16) - photo).max(axis=2) > CHANGED
    garment = drawn & (r >= HIGH) & (g <= LOW) & (b <= LOW)
    background = drawn & (b >= HIGH) & (r <= LOW) & (g <= LOW)
    if not garment.any():
        raise SegmentationError("scribbles: no red (garment) stroke found (need R≥160, G,B≤100)")
    if not background.any():
        raise SegmentationError(
            "scribbles: no blue (background) stroke found (need B≥160, R,G≤100)"
        )
    return garment, background


def _strokes_resized(mask: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """Resize a bool stroke mask; a pixel any stroke touches stays a stroke (thin strokes survive)."""
    return cv2.resize(mask.astype(np.float32), size, interpolation=cv2.INTER_AREA) > 0


def segment_scribbles(
    image, scribbles, *, iterations: int = 5, max_side: int = MAX_SIDE
) -> np.ndarray:
    """Segment the garment from user strokes (paper Sec. 4.1, cluttered backgrounds).

    Args:
        image: (H, W, 3) uint8 RGB photo.
        scribbles: (H, W, 3|4) uint8 scribble image, see `parse_scribbles`.
        iterations: GrabCut EM iterations.
        max_side: cut at most at this resolution; the mask is scaled back to (H, W).

    Returns:
        (H, W) bool garment mask; SegmentationError when no garment is found.
    """
    image = check_image(image)
    garment, background = parse_scribbles(scribbles, image.shape[:2], image)
    small, _ = downscaled(image, max_side)
    size = (small.shape[1], small.shape[0])
    if small is not image:
        garment, background = _strokes_resized(garment, size), _strokes_resized(background, size)
    seeds = np.full(small.shape[:2], cv2.GC_PR_BGD, np.uint8)
    seeds[background] = cv2.GC_BGD
    seeds[garment] = cv2.GC_FGD  # a pixel marked both ways: trust the garment stroke
    mask = clean_mask(grabcut(small, seeds, iterations=iterations), keep=garment) | garment
    return require_garment(resized_mask(mask, image.shape[:2]), "segment_scribbles")


def segment_mask(mask, shape: tuple[int, int] | None = None) -> np.ndarray:
    """A user-made mask, from a path or an array, as (H, W) bool.

    A grey or RGB mask is garment where its brightest channel is ≥ 128; an RGBA mask whose alpha
    is not constant uses the alpha channel (a cut-out). ``shape`` (H, W), when given, must match.
    """
    what = str(mask) if isinstance(mask, str | Path) else "mask"
    if isinstance(mask, str | Path):
        import imageio.v3 as iio

        path = Path(mask)
        if not path.is_file():
            raise SegmentationError(f"{path}: mask file not found")
        try:
            mask = iio.imread(path)
        except Exception as e:  # imageio raises many types for undecodable files
            raise SegmentationError(f"{path}: not an image ({type(e).__name__})") from None
    m = np.asarray(mask)
    if m.ndim == 3 and m.shape[2] == 4 and m[..., 3].min() != m[..., 3].max():
        m = m[..., 3]
    elif m.ndim == 3 and m.shape[2] in (3, 4):
        m = m[..., :3].max(axis=2)
    if m.ndim != 2:
        raise SegmentationError(f"{what}: expected a (H, W) or (H, W, 3|4) mask, got {m.shape}")
    if m.dtype == bool:
        out = m
    else:
        scale = 1.0 if np.issubdtype(m.dtype, np.floating) else np.iinfo(m.dtype).max
        out = m.astype(np.float64) >= 0.5 * scale
    if shape is not None and out.shape != tuple(shape):
        raise SegmentationError(
            f"{what}: {out.shape[1]}x{out.shape[0]} px, but the photo is {shape[1]}x{shape[0]} px"
        )
    return require_garment(out, what, "the mask is (nearly) empty", hint="")
