"""Full-body renders of the generator's own samples, with exact parser labels, for the parser.

CCP's photos are street shots of people with hair, faces and arms hanging; the project's own
renders (the test scenes, the stance check, a user's render) show anny's body, often in an
A-pose, seen from the back too. So the parser also learns from renders of a generated
dataset's samples: the simulated garment on its body, trousers added for a T-shirt (the legs,
offset 8 mm along the normals), random skin tone, garment and trouser colours, a random
backdrop (a flat colour, a gradient or colour blocks), a camera in front or behind (±40° yaw), from
upper-body shots to full length.
The label map comes from one emitter pass per part (garment, trousers, body), so it is exactly
what the camera sees, occlusions included.

    photos, labels = render_parsing_samples("datasets/tshirt-repro", count=200, seed=0)
    # (N, H, W, 3) uint8 sRGB, (N, H, W) uint8 parser classes (ccp.PARSER_CLASSES)
"""

from __future__ import annotations

import numpy as np

from garmentnet.segment.ccp import PARSER_CLASSES
from garmentnet.synth.render.appearance import SKIN_TONES
from garmentnet.synth.render.draws import linear_to_srgb

__all__ = ["render_parsing_samples"]

SIZE = (320, 200)  # (H, W): parser_train's stored size


def _trousers_faces(body_v: np.ndarray, body_f: np.ndarray) -> np.ndarray:
    """The body's hip and leg faces (below the hips, inside the hands' reach)."""
    x, z = np.abs(body_v[:, 0]), body_v[:, 2]
    legs = (z < 0.03) & (z > -0.84) & (x < 0.2)  # down to the ankles
    return body_f[legs[body_f].all(1)]


def _backdrop(rng: np.random.Generator, h: int, w: int) -> np.ndarray:
    """(h, w, 3) float32 linear RGB: a flat colour, a vertical gradient or colour blocks."""
    kind = rng.integers(3)
    if kind == 0:
        return np.broadcast_to(rng.uniform(0.05, 0.9, 3), (h, w, 3)).astype(np.float32).copy()
    if kind == 1:
        a, b = rng.uniform(0.05, 0.9, 3), rng.uniform(0.05, 0.9, 3)
        t = np.linspace(0, 1, h)[:, None, None]
        return np.broadcast_to(a * (1 - t) + b * t, (h, w, 3)).astype(np.float32).copy()
    k = int(rng.integers(3, 9))
    blocks = rng.uniform(0.05, 0.9, (k, k, 3))
    ys, xs = np.arange(h) * k // h, np.arange(w) * k // w
    return blocks[ys][:, xs].astype(np.float32)


def _mesh(mi, name, v, f, bsdf, emitter=None):
    props = mi.Properties()
    props["bsdf"] = mi.load_dict(bsdf)
    if emitter is not None:
        props["emitter"] = mi.load_dict(emitter)
    m = mi.Mesh(name, len(v), len(f), props=props, has_vertex_normals=False)
    params = mi.traverse(m)
    params["faces"] = type(params["faces"])(np.ascontiguousarray(f, np.uint32).ravel())
    params["vertex_positions"] = type(params["vertex_positions"])(
        np.ascontiguousarray(v, np.float32).ravel()
    )
    params.update()
    return m


def _render(mi, parts, cam, res, spp, colors=None, light=None, mask_of=None) -> np.ndarray:
    """Render the parts [(name, v, f)] from ``cam`` (origin, target) -> (H, W, 4) float32 linear
    RGBA; with ``mask_of`` only that part emits (unit radiance), everything else is black."""
    T = mi.ScalarTransform4f
    d = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 1} if mask_of else {"type": "direct"},
        "sensor": {
            "type": "perspective", "fov": 36, "fov_axis": "y",
            "to_world": T().look_at(origin=cam[0], target=cam[1], up=[0, 0, 1]),
            "film": {"type": "hdrfilm", "width": res[1], "height": res[0], "pixel_format": "rgba",
                     "rfilter": {"type": "box"}},
            "sampler": {"type": "independent", "sample_count": spp},
        },
    }  # fmt: skip
    for name, v, f in parts:
        rgb = [0.0] * 3 if mask_of else list(map(float, colors[name]))
        bsdf = {"type": "twosided", "bsdf": {"type": "diffuse",
                "reflectance": {"type": "rgb", "value": rgb}}}  # fmt: skip
        emitter = {"type": "area", "radiance": {"type": "rgb", "value": 1.0}}
        d[name] = _mesh(mi, name, v, f, bsdf, emitter if mask_of == name else None)
    if not mask_of:
        d["ambient"] = {"type": "constant", "radiance": {"type": "rgb", "value": light[0]}}
        d["key"] = {"type": "directional", "direction": list(map(float, light[1])),
                    "irradiance": {"type": "rgb", "value": light[2]}}  # fmt: skip
    return np.asarray(mi.render(mi.load_dict(d)), np.float32)


def render_parsing_samples(
    root, *, count: int = 100, seed: int = 0, size: tuple[int, int] = SIZE, spp: int = 8
) -> tuple[np.ndarray, np.ndarray]:
    """``count`` random samples of the dataset at ``root`` rendered full-body -> photos
    (N, H, W, 3) uint8 sRGB and labels (N, H, W) uint8 parser classes."""
    import mitsuba as mi
    from tqdm import tqdm

    from garmentnet.data.format import open_dataset
    from garmentnet.synth.render.variant import select_variant

    mi.set_variant(select_variant(None))
    ds = open_dataset(root)
    t = ds.template
    dress = str(ds.manifest.get("garment", "")) == "dress"
    cls = {"garment": PARSER_CLASSES.index("dress" if dress else "upper"),
           "trousers": PARSER_CLASSES.index("lower"), "body": PARSER_CLASSES.index("skin")}  # fmt: skip
    rng = np.random.default_rng(seed)
    picks = rng.choice(
        len(ds.arrays["garment"]), size=count, replace=count > len(ds.arrays["garment"])
    )
    h, w = size
    photos, labels = np.zeros((count, h, w, 3), np.uint8), np.zeros((count, h, w), np.uint8)
    for i, k in enumerate(tqdm(picks, desc="parser renders", unit="render", leave=False)):
        gv = np.asarray(ds.arrays["garment"][int(k)], np.float64)
        bv = np.asarray(ds.arrays["body_vertices"][int(k)], np.float64)
        parts = [("body", bv, t["body_faces"]), ("garment", gv, t["faces"])]
        if not dress:
            from garmentnet.geometry.proximity import body_vertex_normals

            lift = bv + 0.008 * body_vertex_normals(bv, t["body_faces"])
            parts.append(("trousers", lift, _trousers_faces(t["body_vertices"], t["body_faces"])))
        yaw = np.radians(rng.uniform(-40, 40) + (180 if rng.random() < 0.3 else 0))
        dist = rng.uniform(1.6, 4.2)  # upper-body shots to full length
        target = np.array([0.0, 0.0, rng.uniform(-0.25, 0.05) + 0.35 * (4.2 - dist) / 2.6])
        cam = (target + dist * np.array([np.sin(yaw), -np.cos(yaw), 0.05]), target)
        colors = {"body": SKIN_TONES[rng.integers(len(SKIN_TONES))] * rng.uniform(0.85, 1.15),
                  "garment": rng.uniform(0.02, 0.8, 3), "trousers": rng.uniform(0.01, 0.5, 3)}  # fmt: skip
        light = (rng.uniform(0.2, 0.5), [rng.uniform(-1, 1), rng.uniform(0.3, 1) * np.cos(yaw), -0.5],
                 rng.uniform(1.5, 3.0))  # fmt: skip
        rgba = _render(mi, parts, cam, size, spp, colors, light)
        alpha = np.clip(rgba[..., 3:4], 0, 1)
        linear = np.clip(rgba[..., :3] + (1 - alpha) * _backdrop(rng, h, w), 0, 1)
        photos[i] = np.clip(np.rint(linear_to_srgb(linear) * 255), 0, 255).astype(np.uint8)
        for name, _, _ in parts:  # later parts lie on top: garment and trousers over the body
            cover = _render(mi, parts, cam, size, 4, mask_of=name)[..., 0]
            labels[i][cover >= 0.5] = cls[name]
    return photos, labels
