"""Seconds per rendered sample (2 views: shaded pass + mask passes) for each usable Mitsuba variant.

Scene: the male reference anny body in its rest pose wearing Newton's unisex_shirt (6436
vertices, 12736 triangles) roughly placed (the test's placement), sunsky light, cameras from
:func:`sample_views`. Each timed sample moves the garment vertices, the cameras and the sun,
so it pays what the generator pays per frame (BVH refit, sensor updates, both passes). The first
call (scene build + JIT compilation) is reported apart. Also times :func:`crop_resize`.

    python bench/bench_render.py                 # writes bench/results/render.json
    python bench/bench_render.py --quick         # 3 samples per variant
    python bench/bench_render.py --variants scalar_rgb llvm_ad_rgb --resolution 128 --spp 16

Timings on a shared machine depend on its load, which is recorded with them.
"""

from __future__ import annotations

import argparse
import datetime as dt
import importlib.util
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
from garmentnet.data.preprocess import crop_resize  # noqa: E402
from garmentnet.synth.body.anny import make_body, reference_phenotype  # noqa: E402
from garmentnet.synth.render import mitsuba as R  # noqa: E402


def rough_shirt(body_v: np.ndarray):
    """The test suite's shirt placement (one definition, in tests/synth/test_render.py)."""
    spec = importlib.util.spec_from_file_location("_t", ROOT / "tests/synth/test_render.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.rough_shirt(body_v)


def bench_variant(variant, scene, samples, resolution, spp) -> dict:
    gv, gf, bv, bf, root = scene
    rng = np.random.default_rng(0)
    renderer = R.Renderer(gf, bf, resolution=resolution, spp=spp, variant=variant)
    t0 = time.perf_counter()
    renderer.render(gv, bv, R.sample_views(rng, root), R.sample_light(rng), R.sample_color(rng))
    first = time.perf_counter() - t0
    times, crop_times = [], []
    for k in range(samples):
        cams, light, color = R.sample_views(rng, root), R.sample_light(rng), R.sample_color(rng)
        moved = gv + rng.normal(0.0, 0.002, gv.shape).astype(np.float32)  # a new cloth state
        t0 = time.perf_counter()
        rgb, mask = renderer.render(moved, bv, cams, light, color, seed=k)
        times.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        for v in range(len(rgb)):
            crop_resize(rgb[v], mask[v])
        crop_times.append(time.perf_counter() - t0)
    per_sample = statistics.median(times)
    return {
        "first_call_s": round(first, 3),
        "s_per_sample": round(per_sample, 4),
        "s_per_view": round(per_sample / 2, 4),
        "samples_per_s": round(1 / per_sample, 3),
        "s_per_sample_min": round(min(times), 4),
        "crop_resize_ms_per_view": round(1000 * statistics.median(crop_times) / 2, 3),
        "samples": samples,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results/render.json")
    parser.add_argument(
        "--variants", nargs="*", default=["scalar_rgb", "llvm_ad_rgb", "cuda_ad_rgb"]
    )
    parser.add_argument("--resolution", type=int, default=128)
    parser.add_argument("--spp", type=int, default=16)
    parser.add_argument("--samples", type=int, default=8)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    samples = 3 if args.quick else args.samples
    load_before = os.getloadavg()
    body = make_body(reference_phenotype(0.0))
    root = np.eye(4)
    root[:3, 3] = body.rest_root
    gv, gf = rough_shirt(body.rest_vertices)
    scene = (gv, gf, body.rest_vertices, body.faces, root)
    results, skipped = {}, {}
    for variant in args.variants:
        try:
            R.select_variant(variant)
        except R.RenderError as err:
            skipped[variant] = str(err)
            print(f"skip {variant}: {err}", flush=True)
            continue
        results[variant] = bench_variant(variant, scene, samples, args.resolution, args.spp)
        print(json.dumps({variant: results[variant]}), flush=True)
    import mitsuba

    report = {
        "benchmark": "render",
        "date": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
        "settings": {
            "resolution": args.resolution,
            "spp": args.spp,
            "views": 2,
            "garment_vertices": len(gv),
            "body_vertices": len(body.rest_vertices),
            "mask": "2 emissive passes (front/back winding), 1 ray per sample",
        },
        "units": {"s_per_sample": "s (2 views + masks)", "s_per_view": "s"},
        "variants": results,
        "skipped": skipped,
        "machine": {
            "platform": platform.platform(),
            "cpus": os.cpu_count(),
            "python": platform.python_version(),
            "mitsuba": mitsuba.__version__,
            "DRJIT_LIBLLVM_PATH": os.environ.get("DRJIT_LIBLLVM_PATH"),
            "loadavg_before": [round(x, 2) for x in load_before],
            "loadavg_after": [round(x, 2) for x in os.getloadavg()],
        },
    }
    if "scalar_rgb" in results:  # speed-up of each variant over the always-available fallback
        base = results["scalar_rgb"]["s_per_sample"]
        report["speedup_vs_scalar"] = {
            v: round(base / r["s_per_sample"], 2) for v, r in results.items()
        }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.out.with_suffix(".tmp")
    tmp.write_text(json.dumps(report, indent=2) + "\n")
    os.replace(tmp, args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
