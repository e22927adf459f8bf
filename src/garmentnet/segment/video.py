"""Video segmentation by mask propagation: scribbles (or a mask) on the first frame only.

The garment moves little between consecutive frames, so the mask of frame t says where the
garment of frame t+1 surely is (the mask eroded by a band of r px) and where it surely is not
(outside the mask dilated by r px); the band in between starts as probable garment / probable
background after frame t and the graph cut of frame t+1 decides it with GMMs learnt on frame
t+1's own colours (lighting and shading change as the person turns). r bounds the motion that
can be followed: by default 4 % of the shorter image side per frame.
"""

from __future__ import annotations

from collections.abc import Iterable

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
from garmentnet.segment.scribbles import segment_mask, segment_scribbles

__all__ = ["propagate", "propagation_seeds"]


def propagation_seeds(prev: np.ndarray, radius: int) -> np.ndarray:
    """GrabCut seeds (H, W) uint8 for the next frame from the previous mask (H, W) bool."""
    disk = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))
    m = prev.astype(np.uint8)
    sure_fg = cv2.erode(m, disk).astype(bool)
    maybe = cv2.dilate(m, disk).astype(bool)
    seeds = np.full(prev.shape, cv2.GC_BGD, np.uint8)
    seeds[maybe] = cv2.GC_PR_BGD
    seeds[prev] = cv2.GC_PR_FGD
    seeds[sure_fg] = cv2.GC_FGD
    return seeds


def propagate(
    frames: Iterable[np.ndarray],
    first,
    *,
    band: float = 0.04,
    iterations: int = 3,
    max_side: int = MAX_SIDE,
) -> list[np.ndarray]:
    """Segment every frame of a clip, seeding each cut with the previous frame's mask.

    Args:
        frames: T ≥ 1 frames, each (H, W, 3) uint8 RGB, all the same size (a list or a
            (T, H, W, 3) array).
        first: the first frame's garment mask (H, W) (bool, or 0/255), or a scribble image
            (H, W, 3|4) uint8 segmented with `segment_scribbles`.
        band: the uncertain band around the previous mask, as a fraction of the shorter side.
        iterations: GrabCut iterations per frame (fewer than for a photo: the seeds are good).
        max_side: cut at most at this resolution; masks are returned at full size.

    Returns:
        T masks (H, W) bool. SegmentationError names the frame where the garment was lost.
    """
    frames = list(frames)
    if not frames:
        raise SegmentationError("frames: empty sequence, nothing to segment")
    f0 = check_image(frames[0], "frames[0]")
    shape = f0.shape[:2]
    first = np.asarray(first)
    if first.ndim == 3:
        mask = segment_scribbles(f0, first, max_side=max_side)
    else:
        mask = segment_mask(first, shape)
    masks = [mask]
    small, _ = downscaled(f0, max_side)
    prev = resized_mask(mask, small.shape[:2]) if small.shape != f0.shape else mask
    radius = max(2, round(band * min(small.shape[:2])))
    for t, frame in enumerate(frames[1:], start=1):
        frame = check_image(frame, f"frames[{t}]")
        if frame.shape[:2] != shape:
            raise SegmentationError(
                f"frames[{t}]: {frame.shape[1]}x{frame.shape[0]} px, but frame 0 is "
                f"{shape[1]}x{shape[0]} px"
            )
        small, _ = downscaled(frame, max_side)
        seeds = propagation_seeds(prev, radius)
        try:
            cut = grabcut(small, seeds, iterations=iterations)
        except SegmentationError as e:
            raise SegmentationError(f"frames[{t}]: {e}") from None
        prev = clean_mask(cut, keep=seeds == cv2.GC_FGD)
        masks.append(require_garment(resized_mask(prev, shape), f"frames[{t}]"))
    return masks
