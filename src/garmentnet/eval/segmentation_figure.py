"""The steps of ``segment=auto`` on a few CCP photos, one row each: the photo, the parser's
classes, the pose model's person mask, landmarks and head disc, and the final mask against
CCP's label (green: right, yellow: not the garment, red: garment missed).

    steps_figure(ccp_root, ["0214", "0186"], "docs/real_photos/segmentation_steps.jpg")
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from garmentnet.atomic import atomic_path
from garmentnet.segment.ccp import (
    PARSER_CLASSES,
    TARGET_LABEL,
    eval_photos,
    read_labels,
    read_photo,
)

__all__ = ["STEPS_PHOTOS", "steps_figure"]

# two photos the dress split and the pose model mended, one each gets wrong, one plain
STEPS_PHOTOS = ("0214", "0186", "0952", "0300", "0150")
PALETTE = np.array(
    [
        [0, 0, 0],
        [220, 40, 40],
        [220, 60, 220],
        [40, 60, 220],
        [250, 200, 160],
        [110, 60, 20],
        [60, 200, 60],
    ],
    np.uint8,
)  # fmt: skip  (PARSER_CLASSES order: background, upper, dress, lower, skin, hair, other)
assert len(PALETTE) == len(PARSER_CLASSES)
ROW_HEIGHT = 320


def _pose_panel(photo: np.ndarray, labels: np.ndarray) -> np.ndarray:
    from garmentnet.segment.person import person_pose

    panel = (0.35 * photo).astype(np.uint8)
    pose = person_pose(photo, labels, np.ones(photo.shape[:2], bool))
    if pose is None:
        return panel
    person = pose.person[..., None]
    panel = (panel * (1 - person) + person * (0.5 * photo + [0, 0, 110])).astype(np.uint8)
    head = pose.head(photo.shape[:2])
    panel[head] = (0.5 * panel[head] + [110, 0, 0]).astype(np.uint8)
    for x, y in pose.points:
        cv2.circle(panel, (int(x), int(y)), max(2, photo.shape[1] // 120), (255, 255, 0), -1)
    return panel


def steps_figure(root, ids=STEPS_PHOTOS, path: str | Path = "segmentation_steps.jpg") -> Path:
    """Write the figure (JPEG) of ``ids`` (CCP evaluation photos); returns its path."""
    import imageio.v3 as iio

    from garmentnet.segment import segment_person
    from garmentnet.segment.person import parse

    garments = {p.id: p.garment for p in eval_photos(root, verify=False)}
    rows = []
    for pid in ids:
        photo, truth_labels, garment = read_photo(root, pid), read_labels(root, pid), garments[pid]
        result = parse(photo)
        result = result.dress_split() if garment == "tshirt" else result
        labels = result.labels()
        classes = cv2.resize(PALETTE[labels], photo.shape[1::-1], interpolation=cv2.INTER_NEAREST)
        mask, _ = segment_person(photo, garment)
        truth = truth_labels == TARGET_LABEL[garment]
        final = (0.4 * photo).astype(np.uint8)
        final[mask & truth] = (60, 200, 60)
        final[mask & ~truth] = (240, 220, 40)
        final[truth & ~mask] = (220, 40, 40)
        row = np.concatenate([photo, classes, _pose_panel(photo, labels), final], 1)
        rows.append(cv2.resize(row, (row.shape[1] * ROW_HEIGHT // row.shape[0], ROW_HEIGHT)))
    width = max(r.shape[1] for r in rows)
    sheet = np.concatenate([np.pad(r, ((0, 0), (0, width - r.shape[1]), (0, 0))) for r in rows])
    path = Path(path)
    with atomic_path(path) as tmp:
        iio.imwrite(tmp, sheet, quality=85)
    return path
