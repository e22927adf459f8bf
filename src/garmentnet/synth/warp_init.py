"""Initialise NVIDIA Warp once, without its native CUDA-driver warning on machines with no GPU.

Warp's C++ init prints "Could not find or load the NVIDIA CUDA driver" straight to file
descriptor 2 when there is no driver; on a CPU machine that is expected, and it would precede
every one-line error our entry points print. So stderr is silenced for that one call only.
"""

from __future__ import annotations

import ctypes.util
import functools
import os


@functools.cache
def init_warp():
    """Import and initialise warp (idempotent); returns the module."""
    import warp as wp

    wp.config.log_level = wp.LOG_WARNING  # no init banner, no line per kernel module loaded
    if ctypes.util.find_library("cuda") is not None:
        wp.init()
        return wp
    saved = os.dup(2)
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 2)
            wp.init()
    finally:
        os.dup2(saved, 2)
        os.close(saved)
    return wp
