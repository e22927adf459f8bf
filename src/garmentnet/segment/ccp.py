"""Clothing Co-Parsing (CCP) photos with pixel labels: the real-photo set behind the parser.

CCP [Yang, Luo & Lin, CVPR 2014] is 1004 street photos of people, each with a pixel-level label
map of 59 classes (``annotations/pixel-level/NNNN.mat``, key ``groundtruth``), released under
Apache-2.0 at github:bearpaw/clothing-co-parsing (commit fe34fb7). The package keeps no
photo: it keeps the ids and sha256 sums of its evaluation subset (``ccp_eval.tsv``) and reads a
CCP folder you point it at (``photos/`` + ``annotations/pixel-level/``); the tests ship five of
the photos with their labels (``tests/fixtures/ccp``).

The parser does not need 59 classes; it needs to tell the garment from what a photo of a person
shows around it. CCP's labels are folded into seven (``PARSER_CLASSES``): background, upper
garment, dress, lower garment, skin, hair and "other" (outerwear, shoes, bags, accessories).

Arrays: photos (H, W, 3) uint8 RGB; label maps (H, W) uint8.
"""

from __future__ import annotations

import csv
import hashlib
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from garmentnet.errors import GarmentnetError

__all__ = [
    "CCP_COMMIT",
    "CCPError",
    "EvalPhoto",
    "PARSER_CLASSES",
    "annotated_ids",
    "eval_photos",
    "fold_labels",
    "read_labels",
    "read_photo",
]

CCP_COMMIT = "fe34fb77721a9973fbae92c05f7f12b664d10110"
EVAL_LIST = Path(__file__).with_name("ccp_eval.tsv")

PARSER_CLASSES = ("background", "upper", "dress", "lower", "skin", "hair", "other")
# CCP label ids (label_list.mat) per parser class; every id not listed is "other".
_FOLD = {
    "background": (0,),
    "upper": (5, 6, 8, 22, 26, 38, 48, 49, 50, 51, 54),  # blouse … t-shirt, top
    "dress": (14, 35),  # dress, romper
    "lower": (25, 27, 30, 31, 40, 42, 44, 45, 53),  # jeans, leggings, pants, shorts, skirt, tights
    "skin": (41,),
    "hair": (19,),
}
_LUT = np.full(256, PARSER_CLASSES.index("other"), np.uint8)
for _name, _ids in _FOLD.items():
    _LUT[list(_ids)] = PARSER_CLASSES.index(_name)

# The evaluation target per garment: the CCP label itself, not the folded class, so a blouse
# beside a T-shirt counts as an error.
TARGET_LABEL = {"tshirt": 51, "dress": 14}


class CCPError(GarmentnetError):
    """A CCP folder is missing, incomplete or does not match the recorded checksums."""


@dataclass(frozen=True)
class EvalPhoto:
    """One photo of the evaluation subset: its id, group, garment and recorded checksums."""

    id: str
    group: str  # tee_trousers | tee_shorts_skirt | dress
    garment: str  # tshirt | dress
    photo_sha256: str
    anno_sha256: str


def fold_labels(labels: np.ndarray) -> np.ndarray:
    """(H, W) uint8 CCP label ids -> (H, W) uint8 parser class ids (``PARSER_CLASSES``)."""
    return _LUT[labels]


def _check_root(root: Path) -> Path:
    root = Path(root)
    if not (root / "photos").is_dir() or not (root / "annotations" / "pixel-level").is_dir():
        raise CCPError(
            f"{root}: not a Clothing Co-Parsing folder (needs photos/ and "
            "annotations/pixel-level/; see docs/real_photos.md)"
        )
    return root


def annotated_ids(root: str | Path) -> list[str]:
    """The ids (``"0001"`` …) of every photo that has a pixel-level label map, sorted."""
    folder = _check_root(Path(root)) / "annotations" / "pixel-level"
    return sorted(p.stem for p in folder.glob("*.mat"))


def read_photo(root: str | Path, photo_id: str) -> np.ndarray:
    """The photo ``photos/<id>.jpg`` as (H, W, 3) uint8 RGB."""
    path = _check_root(Path(root)) / "photos" / f"{photo_id}.jpg"
    bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if bgr is None:
        raise CCPError(f"{path}: missing or not a readable JPEG")
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def read_labels(root: str | Path, photo_id: str) -> np.ndarray:
    """The label map ``annotations/pixel-level/<id>.mat`` as (H, W) uint8 CCP label ids."""
    from scipy.io import loadmat  # only the CCP tools need it

    path = _check_root(Path(root)) / "annotations" / "pixel-level" / f"{photo_id}.mat"
    try:
        labels = loadmat(str(path))["groundtruth"]
    except (OSError, ValueError, KeyError) as e:
        raise CCPError(f"{path}: not a CCP label map ({e})") from None
    return np.ascontiguousarray(labels, np.uint8)


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def eval_photos(
    root: str | Path | None = None, *, verify: bool = True, ids: Iterable[str] | None = None
) -> list[EvalPhoto]:
    """The evaluation subset (48 photos: 24 T-shirt + trousers, 8 T-shirt + shorts or skirt,
    16 dresses). With ``root`` and ``verify``, every file's sha256 is checked against the list,
    so a result is always on the same photos and labels. ``ids``: only these photos of the list
    (in its order; an id not in it is an error), and only their files are checked: a folder
    that holds a few of them (the tests' ``tests/fixtures/ccp``) is enough."""
    with EVAL_LIST.open() as f:
        rows = [
            r for r in csv.DictReader((ln for ln in f if not ln.startswith("#")), delimiter="\t")
        ]
    photos = [
        EvalPhoto(
            id=r["id"],
            group=r["group"],
            garment="dress" if r["group"] == "dress" else "tshirt",
            photo_sha256=r["photo_sha256"],
            anno_sha256=r["anno_sha256"],
        )
        for r in rows
    ]
    if ids is not None:
        wanted = set(ids)
        if unknown := wanted - {p.id for p in photos}:
            raise CCPError(f"not in the evaluation list: {', '.join(sorted(unknown))}")
        photos = [p for p in photos if p.id in wanted]
    if root is not None and verify:
        root = _check_root(Path(root))
        for p in photos:
            for path, want in (
                (root / "photos" / f"{p.id}.jpg", p.photo_sha256),
                (root / "annotations" / "pixel-level" / f"{p.id}.mat", p.anno_sha256),
            ):
                if not path.is_file():
                    raise CCPError(f"{path}: missing from the CCP folder")
                if _sha256(path) != want:
                    raise CCPError(
                        f"{path}: sha256 differs from the recorded one (another CCP version?)"
                    )
    return photos


def target_mask(labels: np.ndarray, garment: str) -> np.ndarray:
    """(H, W) bool: the pixels of ``garment`` (tshirt | dress) in a CCP label map."""
    return labels == TARGET_LABEL[garment]
