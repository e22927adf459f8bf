"""Re-render a generated dataset: new looks on the same simulated cloth, without simulating again.

    python -m garmentnet.synth.rerender SRC DST [--plain] [--seed 0] [--spp 16]

Every sample of SRC keeps its garment and body (the expensive part: the cloth simulation), its
cameras, sun and colour; what changes is its appearance (``synth.render.appearance``): drawn
anew per sample from ``--seed`` (or the paper's plain look with ``--plain``), rendered by the
generator's own renderer and crop, and written to DST shard by shard with the other arrays as
they were, so both datasets have the same frames, sequences and splits and a model trained on
each can be compared sample by sample. The ``appearance`` array records the draws.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from garmentnet.data.format import MANIFEST, SHARDS, open_dataset
from garmentnet.data.preprocess import crop_resize
from garmentnet.data.writer import DatasetWriter
from garmentnet.geometry.transforms import apply_transform
from garmentnet.synth.render import mitsuba as render_lib
from garmentnet.synth.render.appearance import sample_appearance, template_uv

__all__ = ["rerender"]


def _shard(ds, start: int, stop: int, rng, *, randomize: bool, render_cfg: dict, uv) -> dict:
    t = ds.template
    arrays = {k: np.asarray(v[start:stop]) for k, v in ds.arrays.items() if k != "appearance"}
    images, masks, looks = [], [], []
    for i in range(stop - start):
        root = arrays["root"][i].astype(np.float64)
        garment = apply_transform(root, arrays["garment"][i].astype(np.float64))
        body = apply_transform(root, arrays["body_vertices"][i].astype(np.float64))
        cams = arrays["camera"][i]
        look = sample_appearance(rng, len(cams), randomize)
        rgb, mask = render_lib.render_views(
            garment, t["faces"], body, t["body_faces"], cams, arrays["light"][i][0],
            arrays["color"][i][0], resolution=render_cfg["resolution"], spp=render_cfg["spp"],
            seed=int(rng.integers(2**31)), uv=uv if randomize else None, appearance=look[0],
        )  # fmt: skip
        crops = [
            crop_resize(rgb[v], mask[v], size=64, pad=render_cfg["pad"]) for v in range(len(rgb))
        ]
        images.append(np.stack([c[0] for c in crops]))
        masks.append(np.stack([c[1] for c in crops]))
        looks.append(look)
    return arrays | {
        "images": np.stack(images),
        "masks": np.stack(masks),
        "appearance": np.stack(looks),
    }


def rerender(src, dst, *, randomize: bool = True, seed: int = 0, spp: int | None = None) -> Path:
    """Write DST: SRC's samples rendered anew (see the module docstring); returns DST."""
    from tqdm import tqdm

    ds = open_dataset(src)
    m = ds.manifest
    render_cfg = dict(m.get("config", {}).get("render", {}))
    render_cfg = {"resolution": int(render_cfg.get("resolution", 128)),
                  "spp": int(spp or render_cfg.get("spp", 16)), "pad": int(render_cfg.get("pad", 5))}  # fmt: skip
    config = dict(m.get("config", {}))
    config["render"] = dict(config.get("render", {})) | {
        "randomize": randomize,
        "spp": render_cfg["spp"],
    }
    config["rerendered_from"] = {"dataset": str(src), "seed": seed}
    writer = DatasetWriter(
        dst, garment=m["garment"], template=ds.template, config=config, views=tuple(m["views"]),
        fps=float(m["fps"]),
        extra={k: m[k] for k in ("motions", "bodies", "num_sequences") if k in m},
    )  # fmt: skip
    uv = template_uv(ds.template["vertices"])
    rng = np.random.default_rng(seed)
    start = 0
    with tqdm(total=len(ds), desc="re-rendering", unit="sample") as bar:
        for shard in m["shards"]:
            stop = start + int(shard["num_samples"])
            if not writer.has_shard(shard["id"]):
                arrays = _shard(
                    ds, start, stop, rng, randomize=randomize, render_cfg=render_cfg, uv=uv
                )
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
    a = ap.parse_args(argv)
    if (Path(a.dst) / MANIFEST).exists() or (Path(a.dst) / SHARDS).exists():
        print(f"{a.dst}: resuming (shards already written are kept)")
    one_line_errors(rerender)(a.src, a.dst, randomize=not a.plain, seed=a.seed, spp=a.spp)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
