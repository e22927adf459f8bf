"""Generator jobs on one machine take turns at rendering (``render.exclusive``).

Two Mitsuba renders at once slow each other down several times more than a render and a
cloth simulation (one Warp thread) do (``bench/bench_render_turns.py``; the figures are in
docs/generator.md), so two jobs that hold this machine-wide lock while they render, and simulate
freely, keep both cores busy: one simulates while the other renders. The lock lives in the machine's temporary
folder, so cluster jobs on different machines never wait for each other.
"""

from __future__ import annotations

import contextlib
import tempfile
import time
from pathlib import Path

__all__ = ["LOCK_NAME", "render_turn"]

LOCK_NAME = "garmentnet-render.lock"


@contextlib.contextmanager
def render_turn(enabled: bool = True, lock_dir: str | Path | None = None):
    """Hold this machine's render lock for the ``with`` block; yields the seconds waited."""
    try:
        import fcntl
    except ImportError:  # no flock (Windows): jobs render side by side
        fcntl = None
    if not enabled or fcntl is None:
        yield 0.0
        return
    path = Path(lock_dir or tempfile.gettempdir()) / LOCK_NAME
    with open(path, "a") as handle:
        t0 = time.perf_counter()
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield time.perf_counter() - t0
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
