"""Garment segmentation.

- `segment_person(image, garment)`: a photo of a person (``segment=auto``): the human parser
  (trained on Clothing Co-Parsing) keeps the garment and leaves out trousers, skin, hair and
  background; a photo with no person in it goes to GrabCut;
- `segment_auto(image)`: the paper's setting (Sec. 4.1), a garment on a uniform background, by
  GMM + graph cut (``segment=grabcut``);
- `segment_scribbles(image, scribbles)`: red strokes garment, blue strokes background;
- `segment_mask(path_or_array)`: a mask the user made;
- `propagate(frames, first)`: a clip, scribbles or a mask on the first frame only.

All return (H, W) bool masks (``segment_person`` also its warnings) and raise
`SegmentationError` (one line) on bad input or when no garment is found.
"""

from garmentnet.segment.grabcut import SegmentationError, segment_auto
from garmentnet.segment.person import segment_person
from garmentnet.segment.scribbles import parse_scribbles, segment_mask, segment_scribbles
from garmentnet.segment.video import propagate

__all__ = [
    "SegmentationError",
    "parse_scribbles",
    "propagate",
    "segment_auto",
    "segment_mask",
    "segment_person",
    "segment_scribbles",
]
