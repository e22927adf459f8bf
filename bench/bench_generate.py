"""Generator throughput at paper resolution (6436-vertex shirt, two views + masks).

Measures, in one run: seconds per sample end to end for one process, split into simulation,
rendering and writing (from the job's own stage timers), and samples/s with two processes
(joblib, one body each) against one process on the same work; and the same one-process job with
the previous generator's weightless cloth (gravity off, VBD 5 x 5, its contact) as the baseline
the gravity-on cost is compared against; and samples per CPU hour with each simulated frame
rendered three times (``render.draws=3``). Writes bench/results/generate.json.

    python bench/bench_generate.py [--frames 40] [--variant auto]   (the demo preset's sequences)
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
# the generator before cloth had weight: no gravity, VBD 5 x 5, Newton's averaged default contact
GRAVITY_OFF = ["sim.gravity=[0,0,0]", "sim.substeps=5", "sim.iterations=5",
               "sim.contact.contact_ke=5.125e4", "sim.contact.contact_kd=50.05"]  # fmt: skip


def run(overrides: list[str]) -> float:
    flags = [o for o in overrides if o.startswith("-")]  # Hydra wants flags before overrides
    overrides = [o for o in overrides if not o.startswith("-")]
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, str(REPO / "generate.py"), *flags, "progress=false", "contact_sheet=false",
         *overrides],
        cwd=REPO, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--frames", type=int, default=40, help="recorded frames per sequence")
    parser.add_argument("--variant", default="null", help="mitsuba variant (null: automatic)")
    args = parser.parse_args()
    common = ["size=demo", "motion.names=[walk]", f"motion.max_frames={args.frames}",
              f"render.variant={args.variant}", "render.spp=16"]  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        one = Path(tmp) / "one"
        wall_one = run([*common, "body.num_bodies=2", f"out_dir={one}"])
        manifest = json.loads((one / "manifest.json").read_text())
        samples = manifest["num_samples"]
        stages = manifest["last_job"]["stage_seconds"]
        draws = Path(tmp) / "draws"
        wall_draws = run([*common, "body.num_bodies=2", f"out_dir={draws}", "render.draws=3"])
        samples_draws = json.loads((draws / "manifest.json").read_text())["num_samples"]
        off = Path(tmp) / "off"
        wall_off = run([*common, "body.num_bodies=2", f"out_dir={off}", *GRAVITY_OFF])
        off_manifest = json.loads((off / "manifest.json").read_text())
        two = Path(tmp) / "two"
        wall_two = run([*common, "body.num_bodies=2", f"out_dir={two}", "-m", "jobs=2", "job=0,1",
                        "hydra/launcher=joblib", f"hydra.sweep.dir={Path(tmp) / 'sweep'}"])  # fmt: skip
        samples_two = json.loads((two / "manifest.json").read_text())["num_samples"]
    per_sample = {stage: sec / samples for stage, sec in stages.items()}
    figures = {
        "samples": samples,
        "one_process": {
            "wall_s": wall_one,
            "s_per_sample_end_to_end": wall_one / samples,
            "s_per_sample_by_stage": per_sample,
            "samples_per_s": samples / wall_one,
        },
        "two_processes": {"wall_s": wall_two, "samples_per_s": samples_two / wall_two},
        "speedup_two_vs_one": (samples_two / wall_two) / (samples / wall_one),
        "rejected_frames": manifest["rejected_frames"],
        "samples_per_cpu_hour": {
            "one_render_per_frame": 3600 * samples / wall_one,
            "three_renders_per_frame": 3600 * samples_draws / wall_draws,
            "ratio": (samples_draws / wall_draws) / (samples / wall_one),
            "note": "one process on one core; render.draws=3 draws camera, sun and colour anew",
        },
        "gravity_off_baseline": {
            "overrides": GRAVITY_OFF,
            "samples": off_manifest["num_samples"],
            "s_per_sample_end_to_end": wall_off / off_manifest["num_samples"],
            "s_per_sample_by_stage": {
                k: v / off_manifest["num_samples"]
                for k, v in off_manifest["last_job"]["stage_seconds"].items()
            },
            "rejected_frames": off_manifest["rejected_frames"],
        },
        "gravity_on_vs_off_s_per_sample": (wall_one / samples)
        / (wall_off / off_manifest["num_samples"]),
        "target_s_per_sample_gravity_on": 2.5,
        "note": "end to end includes process start, anny/template loading and each sequence's "
        "morph + lead-in frames, which are simulated but not recorded",
    }
    out = {
        "benchmark": "generate",
        "machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores",
        "load_average": os.getloadavg(),
        "date": time.strftime("%Y-%m-%dT%H:%M:%S"),
        "figures": figures,
    }
    path = REPO / "bench" / "results" / "generate.json"
    path.parent.mkdir(exist_ok=True)
    path.write_text(json.dumps(out, indent=2))
    print(json.dumps(figures, indent=2))


if __name__ == "__main__":
    main()
