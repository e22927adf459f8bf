"""A trained checkpoint as an image -> garment-mesh function (DeepGarment Sec. 5.2).

    p = Predictor.load("best.ckpt", garment="tshirt")       # refuses a checkpoint of another garment
    x, crops, crop_masks = p.prepare([photo], [mask])      # crop 5 px, zero background, 64×64
    offsets = p.offsets(x)                                 # (B, n, 3) metres, the network
    p = Predictor.load("best.ckpt", runtime="onnxruntime") # the same graph in ONNX Runtime
    vertices = p.vertices(offsets[0])                      # gfg: + template
    vertices = p.vertices(offsets[0], body=b, tree=...)    # gfb: + closest body vertices

Everything the network needs is in the checkpoint (:mod:`garmentnet.checkpoint`): the template
(topology and GfG reference), the target normalization, the PCA basis, the representation
(gfg/gfb), the views (front | front+back) and the input (rgb | silhouette). Decoding reuses
:meth:`GarmentModule.predict_offsets` and :mod:`garmentnet.data.representation`.

Preprocessing is :func:`garmentnet.data.preprocess.crop_resize` — the generator's own — and the
tensor conversion matches :class:`garmentnet.data.dataset.GarmentDataset` (rgb / 255; a
silhouette is the mask repeated to 3 channels).

``runtime``: ``torch`` runs the module; ``onnxruntime`` exports the image -> offsets graph once
at load (:mod:`garmentnet.infer.onnx_runtime`, ~6 s, then cached) and runs it in ONNX Runtime,
3.1× faster at batch 1 on the 2-core CPU (compact model: 2.0 vs 6.2 ms); ``auto`` picks
onnxruntime on a CPU unless the head is the paper's flatten head (no faster there, and a 637 MB
export).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import torch

from garmentnet.data.representation import BODY_REPRESENTATIONS
from garmentnet.errors import UserError

__all__ = ["RUNTIMES", "Prediction", "Predictor"]

RUNTIMES = ("auto", "torch", "onnxruntime")

IMAGE_SIZE, PAD = 64, 5  # the dataset's crops (garmentnet.data.format.IMAGE_SIZE, paper: 5 px)


class Predictor:
    """Wraps a loaded :class:`~garmentnet.module.GarmentModule` (eval mode, no grad)."""

    def __init__(
        self,
        module,
        *,
        device: str | torch.device = "cpu",
        runtime: str = "torch",
        threads: int | None = None,
    ):
        if runtime not in RUNTIMES:
            raise UserError(f"runtime={runtime}: choose one of {', '.join(RUNTIMES)}")
        self.module = module.to(device).eval()
        self.device = torch.device(device)
        if runtime == "auto":
            # ONNX Runtime wins where the convolutions dominate; the flatten head is one 637 MB
            # matrix-vector product at memory bandwidth, no faster there at one thread, and its
            # export costs seconds and 637 MB of cache (docs/performance.md, predict.json)
            head = (module.hparams.model or {}).get("head", "flatten")
            runtime = "onnxruntime" if self.device.type == "cpu" and head != "flatten" else "torch"
        if runtime == "onnxruntime" and self.device.type != "cpu":
            raise UserError(f"runtime=onnxruntime runs on the CPU, not device={device}")
        self.runtime = runtime
        self._onnx = None
        if runtime == "onnxruntime":
            from garmentnet.infer.onnx_runtime import OnnxOffsets

            self._onnx = OnnxOffsets(self.module, threads=threads)
        h = module.hparams
        self.garment = str(h.garment)
        self.representation = str(h.representation)
        self.input = str(h.input)
        self.views = str(h.views)
        self.num_views = int(h.num_views)
        self.template_vertices = module.template_vertices.detach().cpu().double().numpy()
        self.faces = module.template_faces.detach().cpu().numpy().astype(np.int64)
        self.faces_hash = str(h.faces_hash)
        self.path = getattr(module, "checkpoint_path", None)

    @classmethod
    def load(
        cls,
        path,
        *,
        garment: str | None = None,
        device: str = "cpu",
        warmup: bool = True,
        runtime: str = "torch",
        threads: int | None = None,
    ) -> Predictor:
        """Load ``path``; with ``garment`` given, a checkpoint of another garment is a UserError.

        ``warmup`` runs one forward pass on a blank input: PyTorch builds its convolution
        kernels on the first pass (~0.5 s on the CPU), which belongs to loading, not to the
        per-image network time."""
        from garmentnet.checkpoint import load

        module = load(path, map_location="cpu")
        got = str(module.hparams.garment)
        if garment is not None and str(garment) != got:
            raise UserError(
                f"{path}: a checkpoint for garment {got!r}, but garment={garment} was asked"
            )
        predictor = cls(module, device=device, runtime=runtime, threads=threads)
        if warmup:
            predictor.offsets(torch.zeros(1, predictor.num_views, 3, IMAGE_SIZE, IMAGE_SIZE))
        return predictor

    def describe(self) -> dict:
        h = self.module.hparams
        return {
            "path": None if self.path is None else str(self.path),
            "garment": self.garment, "representation": self.representation,
            "space": str(h.space), "input": self.input, "views": self.views,
            "num_vertices": int(h.num_vertices), "num_faces": int(h.num_faces),
            "faces_hash": self.faces_hash,
            "experiment": (h.config or {}).get("experiment_name"), "runtime": self.runtime,
        }  # fmt: skip

    # -- preprocessing ---------------------------------------------------------------------------
    def prepare(self, photos, masks) -> tuple[torch.Tensor, np.ndarray, np.ndarray]:
        """``photos`` (S, H, W, 3) uint8 and ``masks`` (S, H, W) bool, S = the views this
        checkpoint takes -> (input (1, S, 3, 64, 64) float32, crops (S, 64, 64, 3) uint8,
        crop masks (S, 64, 64) uint8)."""
        from garmentnet.data.preprocess import crop_resize

        if len(photos) != self.num_views or len(masks) != self.num_views:
            raise UserError(
                f"this checkpoint takes {self.num_views} view(s) ({self.views}), got {len(photos)}"
            )
        pairs = [
            crop_resize(p, m, size=IMAGE_SIZE, pad=PAD) for p, m in zip(photos, masks, strict=True)
        ]
        crops = np.stack([c for c, _ in pairs])
        cmasks = np.stack([m for _, m in pairs])
        return self.to_tensor(crops[None], cmasks[None]), crops, cmasks

    def to_tensor(self, crops: np.ndarray, cmasks: np.ndarray) -> torch.Tensor:
        """crops (B, S, 64, 64, 3) uint8, masks (B, S, 64, 64) -> (B, S, 3, 64, 64) float in [0, 1]
        (the dataset's conversion: rgb, or the silhouette repeated to 3 channels)."""
        if self.input == "rgb":
            x = torch.from_numpy(np.ascontiguousarray(crops)).float().div_(255.0)
            return x.permute(0, 1, 4, 2, 3).contiguous()
        x = torch.from_numpy(np.ascontiguousarray(cmasks)).float().div_(255.0)
        return x[:, :, None].expand(-1, -1, 3, -1, -1).contiguous()

    def network_input_image(self, crops: np.ndarray, cmasks: np.ndarray) -> np.ndarray:
        """What the network sees for one view, as an image (64, 64, 3) uint8."""
        return crops if self.input == "rgb" else np.repeat(cmasks[..., None], 3, axis=2)

    # -- network + assembly ----------------------------------------------------------------------
    @torch.inference_mode()
    def offsets(self, x: torch.Tensor, *, batch_size: int = 64) -> np.ndarray:
        """(B, S, 3, 64, 64) -> offsets (B, n, 3) float64 metres (network, PCA decode, denormalize)."""
        net = self._onnx or (lambda images: self.module.predict_offsets(images.to(self.device)))
        out = [net(x[i : i + batch_size]).cpu() for i in range(0, len(x), batch_size)]
        return torch.cat(out).double().numpy()

    def vertices(
        self,
        offsets: np.ndarray,
        *,
        body: np.ndarray | None = None,
        tree=None,
        closest0=None,
        iterations: int = 1,
        blend=None,
    ) -> np.ndarray:
        """Offsets (n, 3) -> garment vertices (n, 3) float64: gfg adds the template; gfb adds the
        closest vertices of ``body`` (nb, 3) (:func:`garmentnet.infer.dress_body.gfb_vertices`;
        ``tree`` and ``closest0`` are its KD-tree and template correspondence, if known);
        gfb_fixed adds the template correspondence itself (no re-search: it is its definition);
        gfb_blend adds ``blend (n, nb) · body`` (``TargetBody.template_blend``; computed from
        ``body`` when not given)."""
        from garmentnet.data.representation import anchors, from_offsets

        if self.representation == "gfg":
            return from_offsets(offsets, anchors("gfg", template_vertices=self.template_vertices))
        if body is None:
            raise UserError("a gfb checkpoint needs a body to reconstruct the garment on")
        if self.representation == "gfb_blend":
            from garmentnet.data.representation import blend_weights

            blend = blend_weights(self.template_vertices, body) if blend is None else blend
            anchor = anchors("gfb_blend", body_vertices=np.asarray(body, np.float64), blend=blend)
            return from_offsets(np.asarray(offsets, np.float64), anchor)
        from garmentnet.infer.dress_body import gfb_vertices

        if self.representation == "gfb_fixed":
            iterations = 0
        return gfb_vertices(
            offsets, self.template_vertices, body, tree, closest0=closest0, iterations=iterations
        )[0]

    def _frame_vertices(self, offsets: np.ndarray, body, t: int) -> np.ndarray:
        """Frame t's garment: gfg on the template, gfb on ``body``'s frame t (its KD-tree, and
        the template correspondence or anchor blend cached by :meth:`TargetBody.prepare`)."""
        if self.representation == "gfg":
            return self.vertices(offsets)
        t_vertices = self.template_vertices
        if self.representation == "gfb_blend":
            return self.vertices(
                offsets, body=body.frame(t), blend=body.template_blend(t, t_vertices)
            )
        return self.vertices(offsets, body=body.frame(t), tree=body.tree(t),
                             closest0=body.template_closest(t, t_vertices), iterations=body.iterations)  # fmt: skip

    # -- the whole reconstruction ----------------------------------------------------------------
    def run(
        self,
        photos: list[list[np.ndarray]],
        masks: list[list[np.ndarray]],
        *,
        body=None,
        resolve: bool = True,
        smooth: float = 0.0,
        resolve_kwargs: dict | None = None,
    ) -> Prediction:
        """Reconstruct T frames: ``photos[t]`` / ``masks[t]`` hold the S views of frame t.

        ``body`` (a :class:`~garmentnet.infer.dress_body.TargetBody`) is required for gfb and
        optional for gfg; with a body and ``resolve`` the interpenetration removal runs per
        frame (after the temporal smoothing of ``smooth`` frames, which could push vertices back
        in). Returns vertices in the output frame and per-stage milliseconds."""
        import time

        from garmentnet.infer.video import smooth_trajectories

        ms: dict[str, float] = {}
        t0 = time.perf_counter()
        prepared = [self.prepare(p, m) for p, m in zip(photos, masks, strict=True)]
        x = torch.cat([p[0] for p in prepared])
        crops = np.stack([p[1] for p in prepared])
        cmasks = np.stack([p[2] for p in prepared])
        ms["preprocessing"] = 1e3 * (time.perf_counter() - t0)

        t0 = time.perf_counter()
        offsets = self.offsets(x)
        ms["network"] = 1e3 * (time.perf_counter() - t0)

        if self.representation in BODY_REPRESENTATIONS and body is None:
            raise UserError("a gfb checkpoint needs a body to reconstruct the garment on")
        if body is not None and self.representation in BODY_REPRESENTATIONS:
            body.prepare(self.template_vertices, self.representation)  # per body: not assembly
        t0 = time.perf_counter()
        verts = np.stack([self._frame_vertices(o, body, t) for t, o in enumerate(offsets)])
        ms["mesh_assembly"] = 1e3 * (time.perf_counter() - t0)

        if smooth and len(verts) > 1:
            t0 = time.perf_counter()
            verts = smooth_trajectories(verts, smooth)
            ms["smoothing"] = 1e3 * (time.perf_counter() - t0)

        t0 = time.perf_counter()
        infos = []
        if body is not None and resolve:
            from garmentnet.geometry.interpenetration import resolve as resolve_fn

            for t in range(len(verts)):
                verts[t], info = resolve_fn(
                    verts[t], self.faces, body.frame(t), body.faces, **(resolve_kwargs or {})
                )
                info.pop("history", None)
                infos.append(info)
        ms["interpenetration"] = 1e3 * (time.perf_counter() - t0)

        body_out = None
        if body is not None:
            verts = body.output(verts)
            body_out = body.output(body.vertices)
        if not np.isfinite(verts).all():
            raise UserError("the network produced non-finite vertices (a broken checkpoint?)")
        return Prediction(
            vertices=verts, faces=self.faces, crops=crops, crop_masks=cmasks,
            inputs=np.stack([[self.network_input_image(c, m) for c, m in zip(cs, ms_, strict=True)]
                             for cs, ms_ in zip(crops, cmasks, strict=True)]),
            body_vertices=body_out, body_faces=None if body is None else body.faces,
            timings_ms=ms, interpenetration=infos,
        )  # fmt: skip


@dataclasses.dataclass
class Prediction:
    """T reconstructed frames: ``vertices (T, n, 3)`` float64 (output frame), ``faces (m, 3)``;
    the network's inputs ``crops (T, S, 64, 64, 3)``, ``crop_masks (T, S, 64, 64)``, ``inputs``
    (the same as images, (T, S, 64, 64, 3)); the body ``(T or 1, nb, 3)`` and its faces when one
    was dressed; ``timings_ms`` per stage; ``interpenetration`` one `resolve` info per frame."""

    vertices: np.ndarray
    faces: np.ndarray
    crops: np.ndarray
    crop_masks: np.ndarray
    inputs: np.ndarray
    body_vertices: np.ndarray | None
    body_faces: np.ndarray | None
    timings_ms: dict
    interpenetration: list
