"""The shipped CMU motion library: curated clips of the CMU Graphics Lab Motion Capture Database.

The clips live in ``cmu_data/`` beside this module (``scripts/build_motion_library.py`` makes
them from the source BVH files through :func:`~garmentnet.synth.motion.files.load_motion`):

- ``clips.npz``: every clip's local joint rotations as unit quaternions (``x, y, z, w``,
  float16) on the :data:`~garmentnet.synth.motion.clip.CMU_MB_JOINTS` order, its root
  translation (float32, metres, z up) at 30 fps, and its subject's rest skeleton (offsets);
- ``clips.tsv``: one row a clip (id, subject, trial, category, CMU's description, frames,
  seconds, the crop in the source trial, and the source repository, commit, path, blob);
- ``SOURCES.md``: where the trials come from, CMU's terms and the acknowledgement CMU asks for.

A clip is a plain :class:`~garmentnet.synth.motion.clip.Motion` named ``cmu:<id>`` (``cmu:07_01``:
subject 7, trial 1); it is retargeted onto a body like any BVH or ASF/AMC file.
"""

from __future__ import annotations

import csv
import dataclasses
import functools
from collections.abc import Iterable
from importlib import resources
from importlib.resources.abc import Traversable

import numpy as np
from scipy.spatial.transform import Rotation

from garmentnet.synth.motion.clip import CMU_MB_JOINTS, CMU_MB_PARENTS, Motion, MotionError

__all__ = [
    "CMU_CATEGORIES",  # noqa: F822 (made by the module's __getattr__)
    "CMU_CLIPS",  # noqa: F822
    "CMU_FPS",
    "CmuClipInfo",
    "cmu_clip",
    "cmu_clip_info",
    "cmu_clips",
    "library_files",
]

CMU_FPS = 30.0
PREFIX = "cmu:"
# the categories' order in listings (a category not named here comes after these)
CATEGORY_ORDER = (
    "walk", "run", "jump", "turn", "dance", "fight", "reach", "sport", "everyday", "sit",
)  # fmt: skip
TSV_COLUMNS = (
    "id", "subject", "trial", "category", "description", "frames", "seconds", "start_s",
    "stop_s", "source_repo", "commit", "path", "blob",
)  # fmt: skip


@dataclasses.dataclass(frozen=True)
class CmuClipInfo:
    """One row of ``clips.tsv``: the clip and where it was cut from.

    ``start_s`` / ``stop_s``: the crop, in seconds of the source trial at 30 fps (its first
    motion frame is 0, after the reader drops cgspeed's stance frame); ``blob``: the git blob
    hash of the source file at ``commit``.
    """

    id: str
    subject: int
    trial: int
    category: str
    description: str
    frames: int
    seconds: float
    start_s: float
    stop_s: float
    source_repo: str
    commit: str
    path: str
    blob: str

    @classmethod
    def from_row(cls, row: dict[str, str]) -> CmuClipInfo:
        kinds = {f.name: f.type for f in dataclasses.fields(cls)}
        conv = {"int": int, "float": float, "str": str}
        return cls(**{k: conv[kinds[k]](row[k]) for k in kinds})


def library_files() -> dict[str, Traversable]:
    """The library's files inside the installed package: ``npz``, ``tsv``, ``sources``."""
    root = resources.files("garmentnet.synth.motion") / "cmu_data"
    return {"npz": root / "clips.npz", "tsv": root / "clips.tsv", "sources": root / "SOURCES.md"}


def read_index(text: str) -> dict[str, CmuClipInfo]:
    """``clips.tsv`` text -> ``{id: info}`` in the file's order."""
    rows = list(csv.DictReader(text.splitlines(), delimiter="\t"))
    if not rows or tuple(rows[0]) != TSV_COLUMNS:
        raise MotionError(f"CMU library index: expected the columns {TSV_COLUMNS}")
    return {row["id"]: CmuClipInfo.from_row(row) for row in rows}


@functools.cache
def _index() -> dict[str, CmuClipInfo]:
    return read_index(library_files()["tsv"].read_text(encoding="utf-8"))


def __getattr__(name: str):
    # CMU_CLIPS (the ids, in the index's order) and CMU_CATEGORIES (in CATEGORY_ORDER) are read
    # from clips.tsv on first use, so importing the package never needs the library.
    if name == "CMU_CLIPS":
        return tuple(_index())
    if name == "CMU_CATEGORIES":
        used = dict.fromkeys(info.category for info in _index().values())
        return tuple(c for c in CATEGORY_ORDER if c in used) + tuple(
            c for c in used if c not in CATEGORY_ORDER
        )
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _clip_id(clip_id) -> str:
    if not isinstance(clip_id, str):
        raise MotionError(
            f"CMU clip id {clip_id!r} is not a string: quote it ('07_01'), or write cmu:07_01 "
            "(YAML and Hydra read 16_01 as the number 1601)"
        )
    key = clip_id.removeprefix(PREFIX)
    index = _index()
    if key not in index:
        shown = ", ".join(list(index)[:4])
        raise MotionError(
            f"unknown CMU clip {clip_id!r}: the shipped library has {len(index)} clips "
            f"({shown}, ...; garmentnet.synth.motion.cmu.cmu_clips() lists them)"
        )
    return key


def cmu_clip_info(clip_id: str) -> CmuClipInfo:
    """The ``clips.tsv`` row of ``clip_id`` (``07_01`` or ``cmu:07_01``)."""
    return _index()[_clip_id(clip_id)]


def cmu_clips(categories: str | Iterable[str] | None = None) -> tuple[str, ...]:
    """The clip ids, all of them or those of ``categories`` (one name or several)."""
    index = _index()
    if categories is None:
        return tuple(index)
    wanted = [categories] if isinstance(categories, str) else list(categories)
    known = __getattr__("CMU_CATEGORIES")
    unknown = [c for c in wanted if c not in known]
    if unknown:
        raise MotionError(
            f"unknown CMU library categories {unknown}: the library has {list(known)}"
        )
    return tuple(k for k, info in index.items() if info.category in wanted)


@functools.cache
def _library() -> dict[str, np.ndarray]:
    with library_files()["npz"].open("rb") as f, np.load(f) as npz:
        lib = {k: npz[k] for k in npz.files}
    if tuple(str(n) for n in lib["joint_names"]) != CMU_MB_JOINTS:
        raise MotionError("CMU library clips.npz: joints are not the cmu_mb joints in order")
    ids = tuple(str(i) for i in lib["ids"])
    frames = np.diff(lib["start"])
    index = _index()
    if ids != tuple(index) or any(
        int(n) != index[i].frames for i, n in zip(ids, frames, strict=True)
    ):
        raise MotionError("CMU library: clips.npz and clips.tsv list different clips or frames")
    return lib


def cmu_clip(clip_id: str, *, fps: float = CMU_FPS) -> Motion:
    """The shipped clip ``clip_id`` (``07_01`` or ``cmu:07_01``) as a :class:`Motion` at ``fps``.

    The rotation matrices are rebuilt from the stored quaternions (renormalised); another ``fps``
    than the library's 30 goes through :meth:`Motion.resample`.
    """
    key = _clip_id(clip_id)
    lib = _library()
    k = list(_index()).index(key)
    a, b = int(lib["start"][k]), int(lib["start"][k + 1])
    quat = lib["quaternions"][a:b].astype(np.float64)
    t, j = quat.shape[:2]
    rot = Rotation.from_quat(quat.reshape(-1, 4)).as_matrix().reshape(t, j, 3, 3)
    motion = Motion(
        name=PREFIX + key,
        fps=float(lib["fps"]),
        joint_names=CMU_MB_JOINTS,
        parents=CMU_MB_PARENTS,
        offsets=lib["offsets"][k].astype(np.float64),
        rotations=rot,
        root_translation=lib["root_translation"][a:b].astype(np.float64),
    )
    return motion.resample(fps)
