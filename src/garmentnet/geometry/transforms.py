"""Rigid transforms as 4x4 matrices: fitting one to point pairs and applying stacks of them."""

from __future__ import annotations

import numpy as np


def rigid_fit(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """The 4x4 rotation + translation (Kabsch) taking points ``src (n, 3)`` onto ``dst (n, 3)``."""
    src, dst = np.asarray(src, np.float64), np.asarray(dst, np.float64)
    if src.shape != dst.shape or src.ndim != 2 or src.shape[1] != 3:
        raise ValueError(f"rigid_fit needs two (n, 3) arrays, got {src.shape} and {dst.shape}")
    cs, cd = src.mean(0), dst.mean(0)
    u, _, vt = np.linalg.svd((src - cs).T @ (dst - cd))
    d = np.sign(np.linalg.det(vt.T @ u.T))  # no reflection
    rot = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    out = np.eye(4)
    out[:3, :3], out[:3, 3] = rot, cd - rot @ cs
    return out


def apply_transform(transform: np.ndarray, points: np.ndarray) -> np.ndarray:
    """A 4x4 transform ``(4, 4)`` (or a stack ``(T, 4, 4)``) applied to points ``(..., n, 3)``."""
    transform = np.asarray(transform)
    return points @ np.swapaxes(transform[..., :3, :3], -1, -2) + transform[..., None, :3, 3]
