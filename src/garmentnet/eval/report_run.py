"""What one ``make reproduce`` run was: its settings and stage times, for the results page.

``scripts/reproduce.sh`` writes ``<run>/stages.tsv`` (one line a stage: name, start and end in
Unix seconds, host) and, before the report, ``<run>/settings.json``:

    SIZE=repro HEAD=compact SEEDS=1,2,3 ... python -m garmentnet.eval.report_run OUT/settings.json

(the script's variables, the commit, the machine). :func:`setting_section` turns both, with the
generator's ``<run>/generate/summary.json``, into the page's "How this page was made".
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from garmentnet.atomic import atomic_write_text
from garmentnet.machine import cpu_model

__all__ = ["read_run", "setting_section", "stage_times", "write_settings"]

KEYS = (
    "SIZE", "DRAWS", "HEAD", "SEEDS", "FLATTEN_SEEDS", "TRAINER", "TRAIN_JOBS", "EPOCHS_TSHIRT",
    "EPOCHS_DRESS", "SEQUENCE_TEST_FRACTION", "TSHIRT", "DRESS",
)  # fmt: skip


def _commit() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                             text=True, check=True, timeout=10)  # fmt: skip
        return out.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def write_settings(path: Path, env: dict[str, str] | None = None) -> Path:
    """The run's settings (from ``env``: the script's variables), commit and machine."""
    env = os.environ if env is None else env
    settings = {k.lower(): env.get(k, "") for k in KEYS}
    settings.update(commit=_commit(), cpu=cpu_model(), logical_cpus=os.cpu_count())
    return atomic_write_text(Path(path), json.dumps(settings, indent=2) + "\n")


def _intervals(path: Path) -> list[tuple[str, float, float]]:
    if not Path(path).is_file():
        return []
    rows = [line.split("\t") for line in Path(path).read_text().splitlines()]
    return [(r[0], float(r[1]), float(r[2])) for r in rows if len(r) >= 3]


def _union(spans: list[tuple[float, float]]) -> float:
    """Seconds covered by the spans (overlaps counted once)."""
    total, end = 0.0, float("-inf")
    for a, b in sorted(spans):
        if b > end:
            total += b - max(a, end)
            end = b
    return total


def stage_times(path: Path) -> dict[str, float]:
    """``stages.tsv`` -> seconds per stage: the time any of its lines covered (a stage run in
    parts, resumed or as two workers' shares, counts the time its parts ran, once)."""
    stages: dict[str, list] = {}
    for name, a, b in _intervals(path):
        stages.setdefault(name, []).append((a, b))
    return {name: _union(spans) for name, spans in stages.items()}


def wall_time(path: Path) -> float:
    """Seconds during which any stage ran (stages that overlapped counted once)."""
    return _union([(a, b) for _, a, b in _intervals(path)])


def read_run(run_dir: Path | None) -> dict | None:
    """``{"settings", "stages", "generate"}`` of a run directory, or None without one."""
    if run_dir is None or not (Path(run_dir) / "settings.json").is_file():
        return None
    run_dir = Path(run_dir)
    summary = run_dir / "generate" / "summary.json"
    return {
        "settings": json.loads((run_dir / "settings.json").read_text()),
        "stages": stage_times(run_dir / "stages.tsv"),
        "wall_s": wall_time(run_dir / "stages.tsv"),
        "generate": json.loads(summary.read_text()) if summary.is_file() else None,
    }


def _minutes(seconds: float) -> str:
    h, m = divmod(round(seconds / 60), 60)
    return f"{h} h {m:02d} min" if h else f"{m} min"


def setting_section(run: dict | None, steps: dict[str, str]) -> list[str]:
    """Markdown: every setting the run used and its wall time per stage. ``steps``: garment ->
    the optimizer steps of its main row, as the page words them."""
    if run is None:
        return ["(No run settings: this page was written outside `scripts/reproduce.sh`.)"]
    s, stages = run["settings"], run["stages"]
    out = [
        f"- **Machine**: {s['cpu']}, {s['logical_cpus']} logical CPUs; commit `{s['commit']}`; "
        f"trainer `{s['trainer']}`, {s['train_jobs']} training processes of one thread.",
        f"- **Settings**: `SIZE={s['size']} DRAWS={s['draws']} HEAD={s['head']} SEEDS={s['seeds']} "
        f"FLATTEN_SEEDS={s['flatten_seeds']} EPOCHS_TSHIRT={s['epochs_tshirt']} "
        f"EPOCHS_DRESS={s['epochs_dress']} SEQUENCE_TEST_FRACTION={s['sequence_test_fraction']}`.",
    ]
    for d in (run.get("generate") or {}).get("datasets", []):
        out.append(
            f"- **`{d['root']}`** ({d['garment']}): {d['frames']} frames in {d['sequences']} "
            f"sequences of {d['bodies']} bodies, {s['draws']} render(s) per frame."
        )
    for garment, text in steps.items():
        out.append(f"- **Training, {garment}**: {text}.")
    if stages:
        total = run.get("wall_s") or sum(stages.values())
        times = ", ".join(f"{k} {_minutes(v)}" for k, v in stages.items())
        overlap = (" (stages overlapped: the time any of them ran, counted once)"
                   if sum(stages.values()) > total + 60 else "")  # fmt: skip
        out.append(f"- **Wall time**: {times}; **{_minutes(total)}** in all{overlap}.")
    return out


if __name__ == "__main__":
    print(write_settings(Path(sys.argv[1])))
