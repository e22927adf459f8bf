#!/usr/bin/env bash
# GPU check: training samples/s and batch-1 / batch-256 inference latency of the main models
# (compact single view, flatten, two-view) on synthetic batches of the real shapes.
# Needs only torch + this repository (no dataset, no download); falls back to the CPU.
#   bash bench/gpu.sh [--quick] [--compile] [--only compact]
# Finishes in well under 8 minutes on one GPU (hard limit: 480 s).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python}
if [ -x .venv/bin/python ] && [ -z "${PYTHON:-}" ]; then PY=.venv/bin/python; fi
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader 2>/dev/null || true
exec timeout 480 "$PY" bench/gpu_check.py "$@"
