"""Mask-aware image augmentation on the device (kornia): colour jitter and a small affine jitter.

``data.augment=true`` (the training recipe's default, measured in ``bench/bench_recipe.py``;
``false`` trains on the renders as they are) or a dict of :class:`DeviceAugment` kwargs: every
view of every training batch gets, independently:

- colour jitter (brightness, contrast, saturation, hue) of the garment pixels: one batched
  per-view 3×3 colour matrix (hue = rotation and saturation = scaling of the chroma plane in
  YIQ space), a gain, and a contrast stretch about the mean luminance of the *garment* pixels —
  vectorised torch (kornia's ``ColorJitter`` took 1.7 s per 64 views on the 2-core CPU, its
  HSV round trip dominating);
- a small affine jitter (rotation, translation, scale) of image and mask together with kornia's
  ``warp_affine`` — the crop's own noise (the paper's 5 px padded crop moves with the
  silhouette's extent);
- camera degradations (``p_degrade`` per view): a Gaussian blur, sensor noise and JPEG
  compression (kornia), so the network meets the blur and block artefacts of real photos.

Mask-aware: the jittered image is multiplied by the (warped, re-binarised) garment mask, so
the background stays exactly zero, as in every real input (``crop_resize`` zeroes it).
"""

from __future__ import annotations

import math

import torch
from torch import nn

from garmentnet.geometry.mirror import MIRROR_AXIS

from .representation import torch_sparse

__all__ = ["DeviceAugment", "MirrorFlip", "make_augment"]

# RGB -> YIQ (NTSC); hue rotates and saturation scales the (I, Q) chroma plane
_YIQ = torch.tensor(
    [[0.299, 0.587, 0.114], [0.596, -0.274, -0.322], [0.211, -0.523, 0.312]], dtype=torch.float64
)


class DeviceAugment(nn.Module):
    """``(images (B, S, 3, H, W) float in [0, 1], masks (B, S, H, W) bool) -> images``.

    Args:
        brightness, contrast, saturation, hue: kornia ``ColorJitter`` ranges (0: off).
        degrees: max rotation (degrees); translate: max shift (fraction of the side);
        scale: (min, max) scale of the affine jitter. ``degrees = translate = 0`` and
        ``scale = (1, 1)`` switch the affine part off.
        p_color, p_affine, p_degrade: probability of each transform per view.
        blur: max Gaussian sigma (px); noise: max noise std; jpeg: (min, max) JPEG quality.
        color: apply the colour jitter.
        silhouette: the input is a mask repeated ×3: only the affine jitter, and the output is
            the re-binarised warped mask (no interpolated grey edges).
    """

    def __init__(
        self,
        *,
        brightness: float = 0.2,
        contrast: float = 0.2,
        saturation: float = 0.2,
        hue: float = 0.03,
        degrees: float = 4.0,
        translate: float = 0.04,
        scale: tuple[float, float] = (0.95, 1.05),
        p_color: float = 0.8,
        p_affine: float = 0.8,
        p_degrade: float = 0.5,
        blur: float = 1.0,
        noise: float = 0.03,
        jpeg: tuple[float, float] = (40.0, 95.0),
        color: bool = True,
        silhouette: bool = False,
    ) -> None:
        super().__init__()
        self.p_degrade, self.blur, self.noise = float(p_degrade), float(blur), float(noise)
        self.jpeg = tuple(float(q) for q in jpeg)
        self.degrade = self.p_degrade > 0 and not silhouette

        self.silhouette = bool(silhouette)
        self.brightness, self.contrast = float(brightness), float(contrast)
        self.saturation, self.hue = float(saturation), float(hue)
        self.p_color, self.p_affine = float(p_color), float(p_affine)
        self.degrees, self.translate = float(degrees), float(translate)
        self.scale = tuple(float(v) for v in scale)
        self.color = bool(
            color and not silhouette and max(brightness, contrast, saturation, hue) > 0
        )
        self.affine = bool(degrees > 0 or translate > 0 or self.scale != (1.0, 1.0))
        self.register_buffer("yiq", _YIQ.float(), persistent=False)
        self.register_buffer("yiq_inv", torch.linalg.inv(_YIQ).float(), persistent=False)

    def _uniform(self, n: int, spread: float, like: torch.Tensor) -> torch.Tensor:
        return (torch.rand(n, device=like.device, dtype=like.dtype) * 2 - 1) * spread

    def _color(self, x: torch.Tensor, m: torch.Tensor) -> torch.Tensor:
        n = len(x)
        on = (torch.rand(n, device=x.device) < self.p_color).to(x.dtype)
        sat = 1 + self._uniform(n, self.saturation, x) * on
        theta = self._uniform(n, self.hue * 2 * math.pi, x) * on  # hue in turns, as kornia
        rot = torch.zeros(n, 3, 3, device=x.device, dtype=x.dtype)
        rot[:, 0, 0] = 1
        rot[:, 1, 1] = rot[:, 2, 2] = sat * torch.cos(theta)
        rot[:, 1, 2] = -sat * torch.sin(theta)
        rot[:, 2, 1] = sat * torch.sin(theta)
        mat = self.yiq_inv.to(x.dtype) @ rot @ self.yiq.to(x.dtype)  # (n, 3, 3)
        y = torch.einsum("nij,njhw->nihw", mat, x)
        y = y * (1 + self._uniform(n, self.brightness, x) * on)[:, None, None, None]
        luma = (y * self.yiq[0].to(x.dtype)[None, :, None, None]).sum(1, keepdim=True)
        mean = (luma * m).sum((2, 3), keepdim=True) / m.sum((2, 3), keepdim=True).clamp_min(1)
        c = (1 + self._uniform(n, self.contrast, x) * on)[:, None, None, None]
        return ((y - mean) * c + mean).clamp_(0.0, 1.0)

    def _warp(self, x: torch.Tensor) -> torch.Tensor:
        from kornia.geometry.transform import get_rotation_matrix2d, warp_affine

        n, _, h, w = x.shape
        on = (torch.rand(n, device=x.device) < self.p_affine).to(x.dtype)
        lo, hi = self.scale
        angle = self._uniform(n, self.degrees, x) * on
        sc = 1 + ((lo + hi) / 2 - 1 + self._uniform(n, (hi - lo) / 2, x)) * on
        center = torch.tensor([(w - 1) / 2, (h - 1) / 2], device=x.device, dtype=x.dtype)
        mat = get_rotation_matrix2d(center.expand(n, 2), angle, torch.stack([sc, sc], 1))
        shift = torch.stack([self._uniform(n, self.translate * w, x),
                             self._uniform(n, self.translate * h, x)], 1)  # fmt: skip
        mat[:, :, 2] += shift * on[:, None]
        return warp_affine(x, mat, (h, w), mode="bilinear", padding_mode="zeros")

    def _degrade(self, x: torch.Tensor) -> torch.Tensor:
        import kornia.augmentation as K

        n = len(x)
        on = torch.rand(n, device=x.device) < self.p_degrade
        if not on.any():
            return x
        y = x[on]
        if self.blur > 0:
            y = K.RandomGaussianBlur((5, 5), (0.1, self.blur), p=1.0)(y)
        if self.noise > 0:
            y = y + torch.randn_like(y) * torch.rand(len(y), 1, 1, 1, device=y.device) * self.noise
        if self.jpeg[1] > 0:
            y = K.RandomJPEG(jpeg_quality=self.jpeg, p=1.0)(y.clamp(0, 1))
        x = x.clone()
        x[on] = y.clamp(0, 1).to(x.dtype)
        return x

    @torch.no_grad()
    def forward(self, images: torch.Tensor, masks: torch.Tensor | None = None) -> torch.Tensor:
        b, s, c, h, w = images.shape
        x = images.reshape(b * s, c, h, w)
        m = (x.amax(1, keepdim=True) > 0) if masks is None else masks.reshape(b * s, 1, h, w)
        m = m.to(x.dtype)
        if self.color and c == 3:
            x = self._color(x, m)
        if self.degrade and c == 3:
            x = self._degrade(x)
        if self.affine:
            both = self._warp(torch.cat([x, m], dim=1))  # one transform for image and mask
            x, m = both[:, :c], (both[:, c:] > 0.5).to(x.dtype)
        x = m.expand_as(x) if self.silhouette else x * m  # background exactly zero
        return x.reshape(b, s, c, h, w)


def make_augment(spec, *, input: str = "rgb") -> DeviceAugment | None:  # noqa: A002
    """``False``/``None`` -> None; ``True`` -> defaults; a dict -> :class:`DeviceAugment` kwargs."""
    if spec is None or spec is False or (isinstance(spec, str) and spec.lower() == "false"):
        return None
    kwargs = (
        {} if spec is True or (isinstance(spec, str) and spec.lower() == "true") else dict(spec)
    )
    kwargs.setdefault("silhouette", input == "silhouette")
    return DeviceAugment(**kwargs)


class MirrorFlip(nn.Module):
    """Left-right mirroring of whole samples: ``(images (B, S, C, H, W), vertices (B, n, 3),
    anchor (B, n, 3)) -> the same, a random ``p`` of the samples mirrored``.

    A flipped image is the image of the mirrored scene (body, garment, gravity and cameras
    reflected about the body's sagittal plane), a new pose the simulation never produced, so its
    label is the garment reflected and resampled at the template's vertices
    (:func:`garmentnet.geometry.mirror.mirror_map`'s ``P``): ``P @ reflect(vertices)``, and the
    anchor likewise, so every representation's offsets mirror with it. Each view is flipped: the
    back camera of the mirrored scene sees the flipped back view. ``P`` is (n, n) scipy sparse.
    """

    def __init__(self, mirror, *, p: float = 0.5, axis: int = MIRROR_AXIS) -> None:
        super().__init__()
        self.register_buffer("p_matrix", torch_sparse(mirror), persistent=False)
        sign = torch.ones(3)
        sign[axis] = -1.0
        self.register_buffer("sign", sign, persistent=False)
        self.p = float(p)

    def _mirror_points(self, x: torch.Tensor) -> torch.Tensor:
        b, n, _ = x.shape
        flat = (x.float() * self.sign).permute(1, 0, 2).reshape(n, b * 3)
        return torch.sparse.mm(self.p_matrix, flat).reshape(n, b, 3).permute(1, 0, 2).to(x.dtype)

    @torch.no_grad()
    def forward(self, images: torch.Tensor, vertices: torch.Tensor, anchor: torch.Tensor):
        on = torch.rand(len(images), device=images.device) < self.p
        if not on.any():
            return images, vertices, anchor
        images, vertices, anchor = images.clone(), vertices.clone(), anchor.clone()
        images[on] = images[on].flip(-1)
        vertices[on] = self._mirror_points(vertices[on])
        anchor[on] = self._mirror_points(anchor[on])
        return images, vertices, anchor
