"""Garment segmentation (DeepGarment Sec. 4.1): GMM + graph cut via OpenCV GrabCut.

- `segment_auto(image)`: uniform background, no user input;
- `segment_scribbles(image, scribbles)`: red strokes garment, blue strokes background;
- `segment_mask(path_or_array)`: a mask the user made;
- `propagate(frames, first)`: a clip, scribbles or a mask on the first frame only.

All return (H, W) bool masks and raise `SegmentationError` (one line) on bad input or when no
garment is found.
"""

from garmentnet.segment.grabcut import SegmentationError, segment_auto
from garmentnet.segment.scribbles import parse_scribbles, segment_mask, segment_scribbles
from garmentnet.segment.video import propagate

__all__ = [
    "SegmentationError",
    "parse_scribbles",
    "propagate",
    "segment_auto",
    "segment_mask",
    "segment_scribbles",
]
