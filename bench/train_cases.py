"""The cases bench/bench_train.py times: datamodules and modules built as training builds them,
one training step per case (``Trainer``), interleaved timing rounds, and the figures' units.

Kept apart from the benchmark's main flow so that the benchmark reads as a list of comparisons.
"""

from __future__ import annotations

import contextlib
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import torch

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "src"))

from benchlib import timed  # noqa: E402

from garmentnet.data.datamodule import GarmentDataModule  # noqa: E402
from garmentnet.module import GarmentModule  # noqa: E402

BATCH = 64
N_TSHIRT = 6436


def config(path: str) -> dict:
    """A config group file as a plain dict, e.g. ``config("loss/mse")`` (what training composes)."""
    from omegaconf import OmegaConf

    return OmegaConf.to_container(OmegaConf.load(REPO / "conf" / f"{path}.yaml"))


LOSS = config("loss/mse")  # Eq. 1 on normalized offsets, as every paper row trains


def write_synthetic(root: Path, n_samples: int = 256, n_vertices: int = N_TSHIRT) -> Path:
    """A format-v1 dataset of random arrays with the real shapes (for timing only)."""
    from garmentnet.data.writer import DatasetWriter

    rng = np.random.default_rng(0)
    verts = rng.normal(scale=0.2, size=(n_vertices, 3)).astype(np.float32)
    faces = rng.integers(0, n_vertices, size=(2 * n_vertices, 3)).astype(np.int32)
    tmpl = {
        "vertices": verts,
        "faces": faces,
        "body_vertices": rng.normal(size=(64, 3)).astype(np.float32),
        "body_faces": np.array([[0, 1, 2]], np.int32),
    }
    w = DatasetWriter(root, garment="tshirt", template=tmpl)
    per = n_samples // 4
    for s in range(4):
        masks = np.zeros((per, 2, 64, 64), np.uint8)
        masks[:, :, 8:56, 12:52] = 255
        images = rng.integers(1, 256, size=(per, 2, 64, 64, 3), dtype=np.uint8)
        images[masks == 0] = 0
        garment = verts + rng.normal(scale=0.02, size=(per, n_vertices, 3)).astype(np.float32)
        w.write_shard(
            f"s{s}",
            {
                "images": images,
                "masks": masks,
                "garment": garment,
                "body_vertices": np.zeros((per, 64, 3), np.float32),
                "body_closest": np.zeros((per, n_vertices), np.int32),
                "camera": np.zeros((per, 2, 10), np.float32),
                "light": np.zeros((per, 2, 4), np.float32),
                "color": np.zeros((per, 2, 3), np.float32),
                "root": np.repeat(np.eye(4, dtype=np.float32)[None], per, 0),
                "sequence": np.full(per, s, np.int32),
                "frame": np.arange(per, dtype=np.int32),
                "body_id": np.zeros(per, np.int32),
                "motion_id": np.zeros(per, np.int32),
            },
        )
    w.finalize()
    return root


def make_dm(root: Path, batch_size: int = BATCH, **kw) -> GarmentDataModule:
    dm = GarmentDataModule(str(root), garment=None, batch_size=batch_size, val="test", **kw)
    dm.setup("fit")
    return dm


def make_module(dm: GarmentDataModule, model: dict) -> GarmentModule:
    norm, _ = dm.fit_targets()
    tmpl = dm.template
    module = GarmentModule(
        model=model,
        loss=LOSS,
        num_vertices=len(tmpl["vertices"]),
        num_faces=len(tmpl["faces"]),
        num_views=2 if dm.views == "front+back" else 1,
        media_every_n_epochs=0,
    )
    return module.set_targets(tmpl, norm)


def compact(**extra) -> dict:
    """The compact model exactly as ``model=squeezenet_compact`` trains it, plus ``extra``."""
    cfg = config("model/squeezenet_compact")
    cfg.pop("in_channels")  # an interpolation of the input group; 3 (RGB) is the default
    return {**cfg, **extra}


class Trainer:
    """One training case: a module, its optimizer, an endless batch iterator, options."""

    def __init__(self, module, loader, *, bf16=False, fused=True, compile_=False):
        # fused Adam: what conf/train.yaml trains with (one kernel for the whole step)
        self.module = module.train()
        self.opt = torch.optim.Adam(module.parameters(), lr=1e-4, fused=fused or None)
        self.loader = loader
        self._it = iter(loader)
        self.bf16 = bf16
        if compile_:
            object.__setattr__(module, "_forward_net", torch.compile(module.net))

    def next_batch(self):
        try:
            return next(self._it)
        except StopIteration:
            self._it = iter(self.loader)
            return next(self._it)

    def step(self) -> None:
        batch = self.next_batch()
        ctx = torch.autocast("cpu", dtype=torch.bfloat16) if self.bf16 else contextlib.nullcontext()
        self.opt.zero_grad(set_to_none=True)
        with ctx:
            total, _ = self.module.loss_fn(self.module._fields(batch))
        total.backward()
        self.opt.step()


def interleaved(cases: dict, *, warmup: int, rounds: int, steps: int) -> dict[str, list[float]]:
    """Per-step seconds of every case, measured in alternating rounds."""
    for c in cases.values():
        timed(c.step, warmup)
    times = {name: [] for name in cases}
    for _ in range(rounds):
        for name, c in cases.items():
            times[name] += timed(c.step, steps)
    return times


def sps(times: list[float], batch: int = BATCH) -> float:
    return round(batch / statistics.median(times), 1)


def data_only(loader, n_batches: int) -> float:
    it, count = iter(loader), 0
    t0 = time.perf_counter()
    for _ in range(n_batches):
        try:
            b = next(it)
        except StopIteration:
            it = iter(loader)
            b = next(it)
        count += len(b["vertices"])
    return round(count / (time.perf_counter() - t0), 1)


def infer_ms(module, batch: int, runs: int) -> float:
    """Median ms of ``module.predict_offsets`` (network, decode, denormalize) in eager PyTorch:
    the graph :func:`onnx_infer_ms` times in ONNX Runtime."""
    module.eval()
    x = torch.rand(batch, int(module.hparams.num_views), 3, 64, 64)
    with torch.inference_mode():
        for _ in range(3):
            module.predict_offsets(x)
        t = timed(lambda: module.predict_offsets(x), runs)
    module.train()
    return round(1e3 * statistics.median(t), 3)


def onnx_infer_ms(net, batch: int, runs: int) -> float:
    """Median ms of an :class:`~garmentnet.infer.onnx_runtime.OnnxOffsets` session."""
    x = np.random.default_rng(0).random((batch, net.views, 3, 64, 64), dtype=np.float32)
    for _ in range(3):
        net.run_numpy(x)
    return round(1e3 * statistics.median(timed(lambda: net.run_numpy(x), runs)), 3)
