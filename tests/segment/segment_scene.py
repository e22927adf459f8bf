"""The segmentation tests' scene: anny's rest body in a T-shirt-like mesh (and, for the photo
parser, trousers), rendered by Mitsuba with its exact garment mask. Imported by the tests."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

mi = pytest.importorskip("mitsuba")
anny = pytest.importorskip("anny")
trimesh = pytest.importorskip("trimesh")

STUDIO = (0.8, 0.8, 0.78)  # linear RGB of the studio backdrop
SKIN, BLUE, RED, GREEN = (0.8, 0.55, 0.42), (0.1, 0.25, 0.7), (0.7, 0.1, 0.08), (0.15, 0.5, 0.2)


def iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / max(1, (a | b).sum()))


def rgb(c):
    return {"type": "diffuse", "reflectance": {"type": "rgb", "value": list(c)}}


def _scene(scene_dir, o, mask: bool, dict_only: bool = False):
    """The scene dict (or scene) of :func:`render`'s options ``o``; ``mask``: the emitter pass."""
    T = mi.ScalarTransform4f
    black = rgb((0, 0, 0))
    back = rgb((0.85, 0.85, 0.82))
    if o.clutter is not None:
        back = {
            "type": "diffuse",
            "reflectance": {
                "type": "bitmap",
                "bitmap": mi.Bitmap(o.clutter),
                "filter_type": "nearest",
            },
        }
    d = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 1} if mask else {"type": "direct"},
        "sensor": {
            "type": "perspective",
            "fov": 28,
            "to_world": T().look_at(origin=[0, -2.2, 0.32], target=[0, 0, 0.3], up=[0, 0, 1]),
            "film": {
                "type": "hdrfilm",
                "width": o.res,
                "height": o.res,
                "rfilter": {"type": "box"},
            },
            "sampler": {"type": "independent", "sample_count": o.spp},
        },
        "body": {
            "type": "ply",
            "filename": str(scene_dir / "body.ply"),
            "to_world": o.pose,
            "bsdf": black if mask else rgb(SKIN),
        },
        "garment": {
            "type": "ply",
            "filename": str(scene_dir / "garment.ply"),
            "to_world": o.pose,
            "bsdf": black if mask or o.garment is None else rgb(o.garment),
        },
        "back": {
            "type": "rectangle",
            "bsdf": black if mask else back,
            "to_world": T().translate([0, 0.6, 0.3]).rotate([1, 0, 0], 90).scale(1.5),
        },
    }
    if not o.body:
        del d["body"]
    if o.garment is None:  # no shirt: the bare body (and the trousers)
        del d["garment"]
    if o.trousers is not None:
        d["trousers"] = {
            "type": "ply",
            "filename": str(scene_dir / "trousers.ply"),
            "to_world": o.pose,
            "bsdf": black if mask else rgb(o.trousers),
        }
    if mask:
        d[o.mask_of]["emitter"] = {"type": "area", "radiance": {"type": "rgb", "value": 1.0}}
    else:
        d["ambient"] = {"type": "constant", "radiance": {"type": "rgb", "value": 0.35}}
        d["key"] = {
            "type": "directional",
            "direction": [0.3, 1.0, -0.4],
            "irradiance": {"type": "rgb", "value": 2.2},
        }
    return d if dict_only else mi.load_dict(d)


def render(
    scene_dir,
    *,
    res=128,
    spp=16,
    yaw=0.0,
    shift=0.0,
    garment=BLUE,
    clutter=None,
    trousers=None,
    mask_of="garment",
    body=True,
    studio=False,
):
    """(rgb (res, res, 3) uint8 sRGB, mask (res, res) bool) of the dressed body."""
    mi.set_variant("scalar_rgb")
    pose = mi.ScalarTransform4f().translate([shift, 0.0, 0.0]).rotate([0, 0, 1], yaw)
    o = SimpleNamespace(res=res, spp=spp, pose=pose, garment=garment, clutter=clutter,
                        trousers=trousers, mask_of=mask_of, body=body)  # fmt: skip

    def scene(mask: bool, dict_only: bool = False):
        return _scene(scene_dir, o, mask, dict_only)

    if studio:  # a photo studio's seamless backdrop: composited from the alpha, noise-free
        d = scene(False, dict_only=True)
        del d["back"]
        d["sensor"]["film"]["pixel_format"] = "rgba"
        rgba = np.asarray(mi.render(mi.load_dict(d)))
        alpha = np.clip(rgba[..., 3:4], 0, 1)
        img = rgba[..., :3] * alpha + (1 - alpha) * np.array(STUDIO)
    else:
        img = np.asarray(mi.render(scene(False)))[..., :3]
    cover = np.asarray(mi.render(scene(True)))[..., 0]
    srgb = (np.clip(img, 0, 1) ** (1 / 2.2) * 255 + 0.5).astype(np.uint8)
    return srgb, cover >= 0.5
