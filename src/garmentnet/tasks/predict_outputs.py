"""predict.py's outputs (task layer: they read its config): the staging folder they are
written into and how each kind is written.

:class:`Staging` collects every file under a hidden folder beside ``out`` and renames them into
place only on :meth:`Staging.commit`, so a failed run leaves nothing. :func:`write_photo` and
:func:`write_sequence` write a photo's or a video's meshes, masks, network input, ``sequence.npz``
and previews (timing ``export``, ``export_body`` and ``preview`` in milliseconds);
:func:`summarize` builds the ``predict.json`` summary. The file layout is listed in
:mod:`garmentnet.tasks.predict`, which drives these.
"""

from __future__ import annotations

import os
import shutil
import time
import uuid
from pathlib import Path

import numpy as np

__all__ = ["STAGES", "Staging", "ms_since", "summarize", "write_photo", "write_sequence"]


def ms_since(t0: float) -> float:
    """Milliseconds since ``t0`` (a :func:`time.perf_counter` reading)."""
    return 1e3 * (time.perf_counter() - t0)


# the stages of one photo's prediction, in order (predict.json's timings, summary.csv's columns)
STAGES = ("segmentation", "preprocessing", "network", "mesh_assembly", "interpenetration", "export")


class Staging:
    """Files written under ``out/.predict-<id>/`` and moved into ``out`` on commit."""

    def __init__(self, out: Path):
        self.out = out
        self.dir = out.parent / f".{out.name}.predict-{uuid.uuid4().hex[:8]}"
        self.files: list[Path] = []

    def path(self, rel: str) -> Path:
        p = self.dir / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        self.files.append(Path(rel))
        return p

    def commit(self) -> list[Path]:
        self.out.mkdir(parents=True, exist_ok=True)
        done = []
        for rel in self.files:
            dst = self.out / rel
            dst.parent.mkdir(parents=True, exist_ok=True)
            os.replace(self.dir / rel, dst)
            done.append(dst)
        shutil.rmtree(self.dir, ignore_errors=True)
        return done

    def abort(self) -> None:
        shutil.rmtree(self.dir, ignore_errors=True)


def write_photo(stage: Staging, cfg, result, photos, masks, body) -> dict:
    """A photo (pair)'s garment, masks, network input, body and preview; returns timings (ms)."""
    from garmentnet.infer.export import export_mesh, save_png

    fmt = str(cfg.format).lower()
    ms: dict[str, float] = {}
    t0 = time.perf_counter()
    export_mesh(stage.path(f"garment.{fmt}"), result.vertices[0], result.faces)
    for v, mask in enumerate(masks):
        save_png(stage.path("mask.png" if v == 0 else "mask_back.png"), mask.astype(np.uint8) * 255)
    save_png(stage.path("input.png"), np.concatenate(list(result.inputs[0]), axis=1))
    ms["export"] = ms_since(t0)
    if body is not None:  # the dressed body (13718 vertices): timed apart from the garment
        t0 = time.perf_counter()
        export_mesh(stage.path(f"body.{fmt}"), result.body_vertices[0], result.body_faces)
        ms["export_body"] = ms_since(t0)
    if cfg.preview:
        from garmentnet.infer.preview import preview_sheet

        t0 = time.perf_counter()
        sheet = preview_sheet(
            photos, masks, list(result.inputs[0]), result.vertices[0], result.faces,
            body=None if body is None else (result.body_vertices[0], result.body_faces),
            size=int(cfg.preview_size),
        )  # fmt: skip
        save_png(stage.path("preview.png"), sheet)
        ms["preview"] = ms_since(t0)
    return ms


def write_sequence(stage: Staging, cfg, result, frames, masks, fps, body) -> dict:
    """A sequence's meshes, masks, ``sequence.npz``, body and previews; returns timings (ms)."""
    from garmentnet.infer.export import export_mesh, save_npz, save_png

    fmt = str(cfg.format).lower()
    ms: dict[str, float] = {}
    t0 = time.perf_counter()
    width = max(4, len(str(len(frames) - 1)))
    for t in range(len(frames)):
        export_mesh(
            stage.path(f"meshes/garment_{t:0{width}d}.{fmt}"), result.vertices[t], result.faces
        )
        save_png(stage.path(f"masks/mask_{t:0{width}d}.png"), masks[t].astype(np.uint8) * 255)
    arrays = dict(
        vertices=result.vertices.astype(np.float32), faces=result.faces.astype(np.int32),
        fps=np.float32(fps), smooth=np.float32(cfg.smooth or 0.0),
        inputs=result.inputs[:, 0].astype(np.uint8), input_masks=result.crop_masks[:, 0],
    )  # fmt: skip
    if body is not None:
        arrays.update(body_vertices=result.body_vertices.astype(np.float32),
                      body_faces=result.body_faces.astype(np.int32))  # fmt: skip
    save_npz(stage.path("sequence.npz"), **arrays)
    ms["export"] = ms_since(t0)
    if body is not None:  # the body of the first frame (all frames are in sequence.npz)
        t0 = time.perf_counter()
        export_mesh(stage.path(f"body.{fmt}"), result.body_vertices[0], result.body_faces)
        ms["export_body"] = ms_since(t0)
    if cfg.preview:
        from garmentnet.infer.preview import preview_sheet
        from garmentnet.infer.video import preview_animation

        t0 = time.perf_counter()
        bv = None if body is None else result.body_vertices
        sheet = preview_sheet(
            [frames[0]], [masks[0]], [result.inputs[0, 0]], result.vertices[0], result.faces,
            body=None if body is None else (bv[0], result.body_faces), size=int(cfg.preview_size),
        )  # fmt: skip
        save_png(stage.path("preview.png"), sheet)
        preview_animation(
            stage.path("preview.gif"), frames, masks, result.vertices, result.faces,
            body_vertices=bv, body_faces=result.body_faces, fps=fps or 30.0,
        )  # fmt: skip
        ms["preview"] = ms_since(t0)
    return ms


def summarize(cfg, kind, predictor, result, photos, masks, body, fps, timings, started) -> dict:
    """The ``predict.json`` summary: input, checkpoint, mesh, interpenetration and timings."""
    stages = STAGES
    n = len(result.vertices)
    ip = result.interpenetration
    return {
        "input": {
            "kind": kind,
            "image": cfg.get("image"), "back_image": cfg.get("back_image"),
            "video": cfg.get("video"), "frames": cfg.get("frames"),
            "num_frames": n, "fps": fps or None, "size": [int(photos[0].shape[1]), int(photos[0].shape[0])],
        },
        "checkpoint": predictor.describe(),
        "segment": cfg.segment.name,
        "mask_fraction": [float(np.mean(m)) for m in masks[:1]] if kind != "photo"
        else [float(np.mean(m)) for m in masks],
        "mesh": {"num_vertices": int(result.vertices.shape[1]), "num_faces": int(len(result.faces)),
                 "format": str(cfg.format).lower()},
        "smooth": float(cfg.smooth or 0.0) if kind != "photo" else 0.0,
        "body": None if body is None else body.source,
        "interpenetration": None if not ip else {
            "penetrating_before": [int(i["penetrating_before"]) for i in ip],
            "penetrating_after": [int(i["penetrating_after"]) for i in ip],
            "iterations": [int(i["iterations"]) for i in ip],
        },
        "timings_ms": {s: round(float(timings.get(s, 0.0)), 3) for s in stages}
        | {k: round(float(v), 3) for k, v in timings.items() if k not in stages},
        "timings_ms_per_frame": {s: round(float(timings.get(s, 0.0)) / n, 3) for s in stages},
        "total_s": round(time.perf_counter() - started, 3),
    }  # fmt: skip
