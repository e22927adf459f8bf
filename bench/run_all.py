"""make bench: run every bench/bench_*.py, then summarize bench/results/*.json as Markdown.

Each benchmark writes one JSON file (machine, versions, date, figures with units, and ratios
against a baseline measured in the same run); this script only runs them and tabulates.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"


def flatten(prefix: str, value, out: list[tuple[str, str]]) -> None:
    if isinstance(value, dict):
        for key, sub in value.items():
            flatten(f"{prefix}.{key}" if prefix else str(key), sub, out)
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        out.append((prefix, f"{value:.4g}"))
    elif isinstance(value, str) and prefix.split(".")[-1] not in ("date", "machine", "python"):
        out.append((prefix, value))


def main() -> int:
    RESULTS.mkdir(exist_ok=True)
    failed = []
    for script in sorted(HERE.glob("bench_*.py")):
        print(f"== {script.name}", flush=True)
        t0 = time.perf_counter()
        done = subprocess.run([sys.executable, str(script)], cwd=HERE.parent)
        print(f"   {script.name}: exit {done.returncode} in {time.perf_counter() - t0:.0f} s")
        if done.returncode != 0:
            failed.append(script.name)
    lines = ["# Benchmark summary", ""]
    for path in sorted(RESULTS.glob("*.json")):
        data = json.loads(path.read_text())
        rows: list[tuple[str, str]] = []
        flatten("", data.get("figures", data), rows)
        lines += [
            f"## {path.stem}",
            "",
            f"machine: {data.get('machine', '?')}, date: {data.get('date', '?')}",
            "",
        ]
        lines += (
            ["| figure | value |", "| --- | --- |"] + [f"| {k} | {v} |" for k, v in rows] + [""]
        )
    (RESULTS / "summary.md").write_text("\n".join(lines))
    print(f"summary: {RESULTS / 'summary.md'}")
    if failed:
        print(f"failed: {', '.join(failed)}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
