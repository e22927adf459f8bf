"""The generator's settings as typed, frozen records: made once in the task layer from the
composed config (:func:`GeneratorOptions.from_mapping`), read below it by attribute.

Each record lists the fields the generator reads, with their types; a config may hold more
(documentation keys, settings for other tasks), which are left out. A field the config lacks
takes the default given here, the same as ``conf/``'s.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "BodyOptions", "CameraOptions", "GarmentOptions", "GeneratorOptions", "MotionOptions",
    "RenderOptions", "SimOptions",
]  # fmt: skip


def _record(cls, values: Mapping | None):
    """``cls`` from the known keys of ``values`` (nested records built by their own type)."""
    values = dict(values or {})
    kwargs = {}
    for f in dataclasses.fields(cls):
        if f.name not in values:
            continue
        value = values[f.name]
        sub = _NESTED.get((cls.__name__, f.name))
        kwargs[f.name] = _record(sub, value) if sub is not None else value
    return cls(**kwargs)


@dataclass(frozen=True)
class CameraOptions:
    target_offset: tuple = (0.0, 0.0, 0.2)  # root-frame offset of the cameras' target (m)
    fov_deg: float = 25.0
    distance: float = 2.6


@dataclass(frozen=True)
class GarmentOptions:
    name: str = "tshirt"
    template: str = "tshirt"  # a built-in name or a mesh path
    gender: Any = "male"
    material: dict = field(default_factory=dict)  # conf/garment/material/*.yaml
    camera: CameraOptions = field(default_factory=CameraOptions)


@dataclass(frozen=True)
class BodyOptions:
    num_bodies: int = 7
    gender: Any = "male"
    mesh: str | None = None  # a user body: OBJ path, with its JSON skeleton
    skeleton: str | None = None


@dataclass(frozen=True)
class MotionOptions:
    # None: the built-in library (names); "cmu": the shipped CMU clips (names: clip ids, or
    # None / empty for all, or categories); else a folder of BVH / AMC files
    source: str | None = None
    names: tuple | None = ("walk", "run", "jump", "turn", "dance", "boxing")
    categories: tuple = ()
    files: tuple = ()
    fps: float = 30.0
    max_frames: int | None = None
    chunk_frames: int = 120
    # clips each body plays (each from a seeded start frame, the clips spread evenly over the
    # bodies); None: every motion on every body from its first frame
    per_body: int | None = None


@dataclass(frozen=True)
class SimOptions:
    solver: str = "vbd"
    substeps: int = 30
    iterations: int = 1
    cloth_vertices: int | None = 1600  # the simulated proxy's size (None: the template itself)
    device: str | None = None
    gravity: tuple = (0.0, 0.0, -9.81)
    contact: dict = field(default_factory=dict)
    morph_frames: int = 8
    lead_in_frames: int = 8
    settle_frames: int = 2
    max_inside_fraction: float = 0.01
    push_out_fraction: float = 0.15  # a proxy frame at most this much inside is pushed out
    push_out_depth: float = 0.04  # m, and no vertex deeper than this


@dataclass(frozen=True)
class RenderOptions:
    variant: str | None = None
    resolution: int = 128
    spp: int = 16
    draws: int = 1
    yaw_deg: float = 30.0
    pitch_deg: float = 10.0
    image_size: int = 64
    pad: int = 5
    randomize: bool = True
    exclusive: bool = True  # jobs on one machine take turns at rendering (render/turns.py)


@dataclass(frozen=True)
class GeneratorOptions:
    garment: GarmentOptions = field(default_factory=GarmentOptions)
    body: BodyOptions = field(default_factory=BodyOptions)
    motion: MotionOptions = field(default_factory=MotionOptions)
    sim: SimOptions = field(default_factory=SimOptions)
    render: RenderOptions = field(default_factory=RenderOptions)
    seed: int = 0

    @classmethod
    def from_mapping(cls, config: Mapping) -> GeneratorOptions:
        """From a plain mapping (``OmegaConf.to_container(cfg, resolve=True)``), ``sim`` being
        the garment's own simulation settings already merged over ``conf/sim``."""
        return _record(cls, config)


_NESTED = {
    ("GeneratorOptions", "garment"): GarmentOptions,
    ("GeneratorOptions", "body"): BodyOptions,
    ("GeneratorOptions", "motion"): MotionOptions,
    ("GeneratorOptions", "sim"): SimOptions,
    ("GeneratorOptions", "render"): RenderOptions,
    ("GarmentOptions", "camera"): CameraOptions,
}
