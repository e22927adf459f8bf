"""Re-render a generated dataset: new looks on the same simulated cloth, without simulating again.

    python -m garmentnet.synth.rerender SRC DST [--plain] [--seed 0] [--spp 16] [--draws 1]

Every sample of SRC keeps its garment and body (the expensive part: the cloth simulation), its
cameras, sun and colour; what changes is its appearance (``synth.render.appearance``): drawn
anew per sample from ``--seed`` (or the paper's plain look with ``--plain``), rendered by the
generator's own renderer and crop, and written to DST shard by shard with the other arrays as
they were, so both datasets have the same frames, sequences and splits and a model trained on
each can be compared sample by sample. The ``appearance`` array records the draws.

``--draws K`` writes K renders of every sample, as ``render.draws=K`` would have at generation:
the first with SRC's cameras, sun and colour, the other K - 1 with cameras, a sun and a colour
drawn anew (the generator's ``render.yaw_deg``/``pitch_deg`` and garment camera, from SRC's
manifest). They share the sample's ``sequence`` and ``frame``, so a random split keeps them on
one side. Only the rendering is paid: more distinct training images per simulated frame.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from garmentnet.data.format import MANIFEST, SHARDS, open_dataset
from garmentnet.data.preprocess import crop_resize
from garmentnet.data.writer import DatasetWriter
from garmentnet.errors import GarmentnetError
from garmentnet.geometry.transforms import apply_transform
from garmentnet.synth.render import mitsuba as render_lib
from garmentnet.synth.render.appearance import sample_appearance, template_uv

__all__ = ["RerenderError", "rerender"]

# the garment camera of conf/garment/*.yaml, for datasets whose manifest predates recording it
_DEFAULT_CAMERA = {"distance": 2.6, "fov_deg": 25.0, "target_offset": [0.0, 0.0, 0.2]}


class RerenderError(GarmentnetError):
    """A re-render was asked for something it cannot do; the message says what."""


def _new_draw(rng, root: np.ndarray, render_cfg: dict) -> dict:
    """Cameras (V, 10), light (V, 4) and colour (V, 3) drawn as the generator draws them."""
    cam = render_cfg["camera"]
    return render_lib.sample_draw(
        rng, root, yaw_deg=render_cfg["yaw_deg"], pitch_deg=render_cfg["pitch_deg"],
        views=render_cfg["views"], distance=cam["distance"], fov_deg=cam["fov_deg"],
        target_offset=tuple(cam["target_offset"]),
    )  # fmt: skip


def _shard(ds, start: int, stop: int, rng, *, randomize: bool, render_cfg: dict, uv, draws: int = 1) -> dict:  # fmt: skip
    t = ds.template
    src = {k: np.asarray(v[start:stop]) for k, v in ds.arrays.items() if k != "appearance"}
    rows, renders = [], {"images": [], "masks": [], "appearance": [], "camera": [], "light": [], "color": []}  # fmt: skip
    for i in range(stop - start):
        root = src["root"][i].astype(np.float64)
        garment = apply_transform(root, src["garment"][i].astype(np.float64))
        body = apply_transform(root, src["body_vertices"][i].astype(np.float64))
        for d in range(draws):
            views = len(src["camera"][i])
            draw = (
                {k: src[k][i] for k in ("camera", "light", "color")}
                if d == 0
                else _new_draw(rng, root, render_cfg)
            )
            if d > 0:  # the source's sky: a new turbidity costs Mitsuba's sunsky 2.5-3 s
                draw["light"] = draw["light"].copy()
                draw["light"][:, 3] = src["light"][i][:, 3]
            look = sample_appearance(rng, views, randomize)
            rgb, mask = render_lib.render_views(
                garment, t["faces"], body, t["body_faces"], draw["camera"], draw["light"][0],
                draw["color"][0], resolution=render_cfg["resolution"], spp=render_cfg["spp"],
                seed=int(rng.integers(2**31)), uv=uv if randomize else None, appearance=look[0],
            )  # fmt: skip
            crops = [crop_resize(rgb[v], mask[v], size=64, pad=render_cfg["pad"]) for v in range(views)]  # fmt: skip
            renders["images"].append(np.stack([c[0] for c in crops]))
            renders["masks"].append(np.stack([c[1] for c in crops]))
            renders["appearance"].append(look)
            for k in ("camera", "light", "color"):
                renders[k].append(draw[k])
            rows.append(i)
    return {k: v[rows] for k, v in src.items()} | {k: np.stack(v) for k, v in renders.items()}


def rerender(
    src, dst, *, randomize: bool = True, seed: int = 0, spp: int | None = None, draws: int = 1
) -> Path:
    """Write DST: SRC's samples rendered anew, ``draws`` times each (module docstring); returns DST."""
    from tqdm import tqdm

    ds = open_dataset(src)
    m = ds.manifest
    if int(draws) < 1:
        raise RerenderError(f"--draws: {draws}; must be at least 1")
    config = dict(m.get("config", {}))
    given = dict(config.get("render", {}))
    render_cfg = {
        "resolution": int(given.get("resolution", 128)),
        "spp": int(spp or given.get("spp", 16)),
        "pad": int(given.get("pad", 5)),
        "yaw_deg": float(given.get("yaw_deg", 30.0)),
        "pitch_deg": float(given.get("pitch_deg", 10.0)),
        "views": tuple(m["views"]),
        "camera": dict(config.get("garment", {}).get("camera") or _DEFAULT_CAMERA),
    }
    config["render"] = given | {
        "randomize": randomize,
        "spp": render_cfg["spp"],
        "draws": int(given.get("draws", 1)) * int(draws),
    }
    config["rerendered_from"] = {"dataset": str(src), "seed": seed, "draws": int(draws)}
    writer = DatasetWriter(
        dst, garment=m["garment"], template=ds.template, config=config, views=tuple(m["views"]),
        fps=float(m["fps"]),
        extra={k: m[k] for k in ("motions", "bodies", "num_sequences") if k in m},
    )  # fmt: skip
    uv = template_uv(ds.template["vertices"])
    rng = np.random.default_rng(seed)
    start = 0
    with tqdm(total=len(ds), desc=f"re-rendering x{draws}", unit="sample") as bar:
        for shard in m["shards"]:
            stop = start + int(shard["num_samples"])
            if not writer.has_shard(shard["id"]):
                arrays = _shard(
                    ds, start, stop, rng, randomize=randomize, render_cfg=render_cfg, uv=uv,
                    draws=int(draws),
                )  # fmt: skip
                writer.write_shard(shard["id"], arrays, {"rerendered": time.strftime("%Y-%m-%d")})
            bar.update(stop - start)
            start = stop
    extra = {k: m[k] for k in ("split", "rejected_frames") if k in m}
    writer.finalize(**extra)
    return Path(dst)


def main(argv: list[str] | None = None) -> int:
    from garmentnet.cli import one_line_errors

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("src")
    ap.add_argument("dst")
    ap.add_argument("--plain", action="store_true", help="the paper's look, not randomized")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--spp", type=int, default=None)
    ap.add_argument(
        "--draws", type=int, default=1, help="renders per sample (camera, sun, colour anew)"
    )
    a = ap.parse_args(argv)
    if (Path(a.dst) / MANIFEST).exists() or (Path(a.dst) / SHARDS).exists():
        print(f"{a.dst}: resuming (shards already written are kept)")
    one_line_errors(rerender)(
        a.src, a.dst, randomize=not a.plain, seed=a.seed, spp=a.spp, draws=a.draws
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
