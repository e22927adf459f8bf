"""``GarmentModule``: a regressor + composite loss + metrics, as a LightningModule.

What the network predicts (``out_dim``): ``space="full"`` — the 3n *normalized* offsets
``z = (offset − mean) / std`` (:class:`~garmentnet.data.representation.Normalizer`);
``space="pca"`` — the l PCA coefficients of ``z``. Decoding: ``z -> offset -> vertices =
offset + anchor`` (gfg: the template; gfb: the closest body vertices of the frame).

Loss fields handed to :class:`~garmentnet.losses.CompositeLoss` (configs pick by key):

    pred_vertices, target_vertices      (B, n, 3) metres
    pred_normalized, target_normalized  (B, n, 3) normalized offsets (unit variance per axis)
    pred_coeffs, target_coeffs          (B, l)    PCA space only
    pca_weights                         (l,)      PCA explained-variance ratios (Eq. 2)
    faces                               (F, 3)

The configs compute Eq. 1's MSE on the *normalized* offsets (see ``conf/loss/mse.yaml``), so its
scale is O(1) whatever the garment or dataset, and the normal terms' λ is chosen for that scale.

The checkpoint is self-contained: the template (vertices and faces, their counts and faces
hash) and the target statistics (normalization, PCA basis) are buffers; the constructor's
arguments (plain containers, including the resolved run config) are Lightning's
``hyper_parameters``; and a ``garmentnet`` record names the topology.
``garmentnet.checkpoint.load(path)`` rebuilds the module with ``torch.load(weights_only=True)``.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from typing import Any

import lightning as L
import numpy as np
import torch

from .build import build
from .data.format import faces_hash as _faces_hash
from .data.pca import PCA
from .data.representation import Normalizer
from .metrics import ncs, vertex_mse_mm2

log = logging.getLogger(__name__)

__all__ = ["CHECKPOINT_FORMAT", "GarmentModule"]

CHECKPOINT_FORMAT = 1


def _plain(obj: Any) -> Any:
    """Mappings and sequences (a config's containers too) -> dict / list of plain values, so the
    hyper-parameters a checkpoint records load with ``weights_only=True``."""
    if isinstance(obj, Mapping):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple) or (isinstance(obj, Sequence) and not isinstance(obj, str)):
        return [_plain(v) for v in obj]
    return obj


class GarmentModule(L.LightningModule):
    """Images -> garment vertices.

    Args:
        model: the regressor config (``_target_`` + kwargs, without ``out_dim``).
        loss: the :class:`~garmentnet.losses.CompositeLoss` config.
        optimizer: optimizer config (``_target_`` + kwargs, without ``params``).
        scheduler: optional LR scheduler config (without ``optimizer``).
        num_vertices, num_faces, faces_hash, garment: the template the module is tied to.
        representation: ``gfg`` | ``gfb`` | ``gfb_fixed`` | ``gfb_blend``; space: ``full`` | ``pca``; n_components: l (pca).
        std_mode: the normalizer's std mode; input, views, num_views: what is fed.
        media_every_n_epochs: TensorBoard images / mesh renders every n validation epochs (0: off).
        config: the resolved run config, kept for provenance (plain containers).

    Speed options in the model config: ``model.channels_last`` (a constructor argument of every
    registered model: NHWC weights and activations) and ``+model.compile=true`` (or a dict of
    ``torch.compile`` kwargs; removed before the model is built; the compiled callable is kept
    outside the module tree, so the state dict keys do not change). bf16 autocast is
    Lightning's ``trainer.precision=bf16-mixed``.

    A model with a PCA-initialised head (``net.pca_init_rank > 0``, the ``lowrank`` head) gets
    the PCA basis of the training split's normalized offsets in :meth:`on_fit_start` (after a
    checkpoint restore, and only once: the head records it in a buffer).
    """

    def __init__(
        self,
        model: dict,
        loss: dict,
        optimizer: dict | None = None,
        scheduler: dict | None = None,
        *,
        num_vertices: int,
        num_faces: int,
        faces_hash: str = "",
        garment: str = "",
        representation: str = "gfg",
        space: str = "full",
        n_components: int = 0,
        std_mode: str = "axis",
        input: str = "rgb",  # noqa: A002
        views: str = "front",
        num_views: int = 1,
        media_every_n_epochs: int = 1,
        config: dict | None = None,
    ) -> None:
        super().__init__()
        model, loss = _plain(model), _plain(loss)
        optimizer = _plain(optimizer or {"_target_": "torch.optim.Adam", "lr": 1e-3})
        scheduler, config = _plain(scheduler), _plain(config)
        if space not in ("full", "pca"):
            raise ValueError(f"space must be 'full' or 'pca', got {space!r}")
        if space == "pca" and n_components < 1:
            raise ValueError("space='pca' needs n_components >= 1")
        self.save_hyperparameters(
            {
                "model": model,
                "loss": loss,
                "optimizer": optimizer,
                "scheduler": scheduler,
                "num_vertices": int(num_vertices),
                "num_faces": int(num_faces),
                "faces_hash": str(faces_hash),
                "garment": str(garment),
                "representation": representation,
                "space": space,
                "n_components": int(n_components) if space == "pca" else 0,
                "std_mode": std_mode,
                "input": input,
                "views": views,
                "num_views": int(num_views),
                "media_every_n_epochs": int(media_every_n_epochs),
                "config": config,
            }
        )
        n = int(num_vertices)
        self.out_dim = int(n_components) if space == "pca" else 3 * n
        model_kwargs = dict(model)
        self.channels_last = bool(model_kwargs.get("channels_last", False))
        compile_opts = model_kwargs.pop("compile", False)
        self.net = build(model_kwargs, out_dim=self.out_dim)
        self._forward_net = self.net
        if compile_opts:
            kwargs = compile_opts if isinstance(compile_opts, dict) else {}
            # outside the module tree (object.__setattr__): state_dict keys stay "net.*"
            object.__setattr__(self, "_forward_net", torch.compile(self.net, **kwargs))
        self.loss_fn = build(loss)
        self.normalizer = Normalizer(n, std_mode)
        self.pca = PCA(3 * n, int(n_components)) if space == "pca" else None
        self.register_buffer("template_vertices", torch.zeros(n, 3))
        self.register_buffer("template_faces", torch.zeros(int(num_faces), 3, dtype=torch.long))
        self._media: dict | None = None

    # -- setup -----------------------------------------------------------------------------------
    @torch.no_grad()
    def set_targets(
        self, template: dict, normalizer: Normalizer, pca: PCA | None = None
    ) -> GarmentModule:
        """Copy the template and the fitted target statistics into the module's buffers."""
        verts = torch.as_tensor(np.asarray(template["vertices"]), dtype=torch.float32)
        faces = torch.as_tensor(np.asarray(template["faces"]).astype(np.int64))
        if verts.shape != self.template_vertices.shape or faces.shape != self.template_faces.shape:
            raise ValueError(
                f"template {tuple(verts.shape)}/{tuple(faces.shape)} does not match the module's "
                f"{tuple(self.template_vertices.shape)}/{tuple(self.template_faces.shape)}"
            )
        if self.hparams.faces_hash and _faces_hash(faces.numpy()) != self.hparams.faces_hash:
            raise ValueError("template faces hash differs from the module's")
        self.template_vertices.copy_(verts)
        self.template_faces.copy_(faces)
        self.normalizer.load_state_dict(normalizer.state_dict())
        if self.pca is not None:
            if pca is None or pca.n_components != self.pca.n_components:
                raise ValueError("space='pca' needs a fitted PCA with n_components components")
            self.pca.load_state_dict(pca.state_dict())
        return self

    # -- prediction ------------------------------------------------------------------------------
    def forward(self, images: torch.Tensor) -> torch.Tensor:
        """``(B, S, 3, 64, 64)`` -> raw network output ``(B, out_dim)``."""
        return self._forward_net(images)

    def decode(self, out: torch.Tensor) -> torch.Tensor:
        """Raw output -> normalized offsets ``(B, 3n)``."""
        return self.pca.decode(out) if self.pca is not None else out

    def predict_offsets(self, images: torch.Tensor) -> torch.Tensor:
        """``(B, S, 3, 64, 64)`` -> offsets ``(B, n, 3)`` metres."""
        return self.normalizer.denormalize(self.decode(self(images)))

    def predict_vertices(
        self, images: torch.Tensor, anchor: torch.Tensor | None = None
    ) -> torch.Tensor:
        """Garment vertices ``(B, n, 3)``; ``anchor`` defaults to the template (right for gfg;
        gfb needs the frame's closest body vertices)."""
        if anchor is None:
            if self.hparams.representation != "gfg":
                raise ValueError("gfb: predict_vertices needs the anchor (closest body vertices)")
            anchor = self.template_vertices
        return self.predict_offsets(images) + anchor

    def _fields(self, batch: dict) -> dict:
        images, gt, anchor = batch["images"], batch["vertices"], batch["anchor"]
        b, n = gt.shape[0], gt.shape[1]
        out = self(images)
        target_norm = self.normalizer.normalize(gt - anchor)
        pred_norm = self.decode(out)
        fields = {
            "pred_vertices": self.normalizer.denormalize(pred_norm) + anchor,
            "target_vertices": gt,
            "pred_normalized": pred_norm.reshape(b, n, 3),
            "target_normalized": target_norm.reshape(b, n, 3),
            "faces": self.template_faces,
        }
        if self.pca is not None:
            fields.update(
                pred_coeffs=out,
                target_coeffs=self.pca.encode(target_norm),
                pca_weights=self.pca.explained_variance_ratio,
            )
        return fields

    # -- Lightning -------------------------------------------------------------------------------
    def on_fit_start(self) -> None:
        self.init_head_from_data()

    def init_head_from_data(self, dm=None) -> bool:
        """Fit the training split's PCA (k = ``net.pca_init_rank`` components) and hand it to
        ``net.init_from_pca``; a no-op for other heads and for an initialised head."""
        rank = int(getattr(self.net, "pca_init_rank", 0) or 0)
        if rank <= 0 or self.hparams.space != "full":
            return False
        if dm is None:
            dm = getattr(self._trainer, "datamodule", None) if self._trainer is not None else None
        if dm is None or not hasattr(dm, "fit_targets"):
            log.warning("lowrank head: no datamodule to fit the PCA basis; random decoder init")
            return False
        _, pca = dm.fit_targets(std_mode=self.hparams.std_mode, space="pca", n_components=rank)
        done = self.net.init_from_pca(pca.components, pca.mean, pca.explained_variance)
        log.info("lowrank head initialised from %d PCA components: %s", pca.n_components, done)
        return bool(done)

    def training_step(self, batch: dict, batch_idx: int) -> torch.Tensor:
        fields = self._fields(batch)
        total, parts = self.loss_fn(fields)
        bs = len(batch["vertices"])
        self.log("train/loss", total, prog_bar=True, batch_size=bs)
        for name, value in parts.items():
            self.log(f"train/{name}", value, batch_size=bs)
        with torch.no_grad():
            mse = vertex_mse_mm2(fields["pred_vertices"], fields["target_vertices"]).mean()
        self.log("train/mse_mm2", mse, batch_size=bs)
        return total

    def _eval_step(self, stage: str, batch: dict, batch_idx: int) -> dict:
        fields = self._fields(batch)
        total, parts = self.loss_fn(fields)
        bs = len(batch["vertices"])
        mse = vertex_mse_mm2(fields["pred_vertices"], fields["target_vertices"])
        cos = ncs(fields["pred_vertices"], fields["target_vertices"], self.template_faces)
        sync = self.trainer.world_size > 1 if self._trainer is not None else False
        self.log(f"{stage}/loss", total, batch_size=bs, sync_dist=sync)
        for name, value in parts.items():
            self.log(f"{stage}/{name}", value, batch_size=bs, sync_dist=sync)
        self.log(f"{stage}/mse_mm2", mse.mean(), prog_bar=True, batch_size=bs, sync_dist=sync)
        self.log(f"{stage}/ncs", cos.mean(), prog_bar=True, batch_size=bs, sync_dist=sync)
        return {"fields": fields, "mse": mse, "ncs": cos}

    def validation_step(self, batch: dict, batch_idx: int) -> None:
        result = self._eval_step("val", batch, batch_idx)
        every = self.hparams.media_every_n_epochs
        if (
            batch_idx == 0
            and every
            and self.current_epoch % every == 0
            and self._trainer is not None
            and not self.trainer.sanity_checking
            and self.global_rank == 0
        ):
            f = result["fields"]
            self._media = {
                "images": batch["images"][:4].detach().cpu(),
                "pred": f["pred_vertices"][:1].detach().cpu(),
                "target": f["target_vertices"][:1].detach().cpu(),
            }

    def test_step(self, batch: dict, batch_idx: int) -> None:
        self._eval_step("test", batch, batch_idx)

    def on_validation_epoch_end(self) -> None:
        media, self._media = self._media, None
        if media is None:
            return
        writer = _tensorboard(self)
        if writer is None:
            return
        step = self.global_step
        imgs = media["images"]
        writer.add_images("val/inputs", imgs.flatten(0, 1), step, dataformats="NCHW")
        faces = self.template_faces.cpu()
        try:
            from .eval.figures import mesh_comparison_figure

            fig = mesh_comparison_figure(
                media["pred"][0].numpy(), media["target"][0].numpy(), faces.numpy()
            )
            writer.add_figure("val/mesh_pred_vs_gt", fig, step, close=True)
        except Exception as err:  # a render failure must never stop training
            log.warning("mesh render skipped: %s", err)
        f = faces[None].int()
        writer.add_mesh("val/mesh_pred", vertices=media["pred"], faces=f, global_step=step)
        writer.add_mesh("val/mesh_gt", vertices=media["target"], faces=f, global_step=step)

    def configure_optimizers(self):
        opt = build(self.hparams.optimizer, params=self.parameters())
        if not self.hparams.scheduler:
            return opt
        sched = dict(self.hparams.scheduler)
        interval = sched.pop("interval", "epoch")
        monitor = sched.pop("monitor", "val/mse_mm2")
        if sched.get("total_steps") == "auto":  # OneCycleLR: the run's optimizer steps
            sched["total_steps"] = max(int(self.trainer.estimated_stepping_batches), 1)
        return {
            "optimizer": opt,
            "lr_scheduler": {
                "scheduler": build(sched, optimizer=opt),
                "interval": interval,
                "monitor": monitor,
            },
        }

    def on_save_checkpoint(self, checkpoint: dict) -> None:
        h = self.hparams
        checkpoint["garmentnet"] = {
            "format": CHECKPOINT_FORMAT,
            "garment": h.garment,
            "num_vertices": h.num_vertices,
            "num_faces": h.num_faces,
            "faces_hash": h.faces_hash,
            "representation": h.representation,
            "space": h.space,
            "n_components": h.n_components,
        }

    def describe(self) -> dict:
        """One row of facts about the model (for tables and logs)."""
        from .models import count_parameters, size_mb

        return {"params": count_parameters(self.net), "size_mb": size_mb(self.net)}


def _tensorboard(module: L.LightningModule):
    """The SummaryWriter of the first TensorBoard logger, or None."""
    from lightning.pytorch.loggers import TensorBoardLogger

    loggers = module.loggers if module._trainer is not None else []
    for lg in loggers:
        if isinstance(lg, TensorBoardLogger):
            return lg.experiment
    return None
