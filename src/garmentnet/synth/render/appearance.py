"""Appearance randomization: what makes a render look more like a photo of a real T-shirt.

The paper rendered flat-coloured garments under varied light. Real garments carry prints,
logos, stripes and the texture of the fabric, real people every skin tone, and photos are taken
indoors too. With ``render.randomize`` each sample draws, per view:

- a garment texture (:func:`garment_texture`): the sample's colour with stripes, a print on the
  chest (shapes and letters), both, or neither, always with a fine weave and a little
  low-frequency shading noise, mapped on the template by a cylindrical UV map (:func:`template_uv`);
- a skin tone out of :data:`SKIN_TONES` (light to dark);
- outdoor light (the sun and sky of the sample's ``light``) or indoor light (a ceiling panel in
  front of the person and a dim sky for the ambient).

The draws are four integers per view (:data:`APPEARANCE_FIELDS`), stored with the sample in the
dataset's ``appearance`` array, so a sample can be re-rendered exactly: the texture is a pure
function of (colour, kind, seed).

    texture = garment_texture(color, kind=3, seed=42)     # (256, 256, 3) float32 linear RGB
    uv = template_uv(template_vertices)                   # (n, 2) float32 in [0, 1]
"""

from __future__ import annotations

import cv2
import numpy as np

__all__ = [
    "APPEARANCE_FIELDS",
    "SKIN_TONES",
    "TEXTURE_KINDS",
    "garment_texture",
    "sample_appearance",
    "template_uv",
]

APPEARANCE_FIELDS = ("texture_kind", "texture_seed", "skin_tone", "indoor")
TEXTURE_KINDS = ("plain", "stripes", "print", "stripes_print")
SKIN_TONES = np.array(  # linear RGB albedo, light to dark (Fitzpatrick-like steps)
    [[0.70, 0.48, 0.38], [0.56, 0.38, 0.30], [0.42, 0.26, 0.18], [0.24, 0.14, 0.09],
     [0.12, 0.07, 0.05]], np.float32,
)  # fmt: skip
TEXTURE_SIZE = 256
PLAIN = np.array([0, 0, 1, 0], np.int32)  # the paper's look: flat colour, skin tone 1, sun


def sample_appearance(rng: np.random.Generator, views: int, randomize: bool = True) -> np.ndarray:
    """(views, 4) int32 draws (:data:`APPEARANCE_FIELDS`); all :data:`PLAIN` when not randomizing.

    A sample's views share the garment (its texture) and the person (skin) and the light."""
    if not randomize:
        return np.repeat(PLAIN[None], views, axis=0)
    row = [rng.integers(len(TEXTURE_KINDS)), rng.integers(2**31 - 1),
           rng.integers(len(SKIN_TONES)), rng.random() < 0.35]  # fmt: skip
    return np.repeat(np.array(row, np.int32)[None], views, axis=0)


def template_uv(vertices: np.ndarray) -> np.ndarray:
    """(n, 3) garment rest vertices (z up, facing -y) -> (n, 2) float32 cylindrical UVs: u is
    the angle about the vertical axis (0.5 on the chest's centre line), v the height."""
    v = np.asarray(vertices, np.float64)
    centre = v.mean(0)
    theta = np.arctan2(v[:, 0] - centre[0], -(v[:, 1] - centre[1]))
    z = v[:, 2]
    return np.stack([0.5 + theta / (2 * np.pi), (z - z.min()) / max(np.ptp(z), 1e-9)], 1).astype(
        np.float32
    )


def _contrast(rng: np.random.Generator, color: np.ndarray) -> np.ndarray:
    """A second colour: a random hue, light on a dark garment and dark on a light one."""
    other = rng.uniform(0.0, 1.0, 3)
    lum = float(color @ [0.2126, 0.7152, 0.0722])
    return (other * 0.25 + 0.7 if lum < 0.2 else other * 0.12).astype(np.float32)


def garment_texture(
    color: np.ndarray, kind: int, seed: int, size: int = TEXTURE_SIZE
) -> np.ndarray:
    """The garment's albedo texture (size, size, 3) float32 linear RGB in [0, 1].

    Image rows run with v (row 0 is v = 0, the hem), columns with u (the chest at the centre)."""
    rng = np.random.default_rng(int(seed))
    color = np.asarray(color, np.float32)
    tex = np.broadcast_to(color, (size, size, 3)).copy()
    name = TEXTURE_KINDS[int(kind)]
    if "stripes" in name:
        period = rng.uniform(0.03, 0.12) * size
        duty = rng.uniform(0.25, 0.6)
        rows = ((np.arange(size) / period) % 1.0) < duty
        tex[rows] = _contrast(rng, color)
    if "print" in name:
        ink = tuple(float(c) for c in _contrast(rng, color))
        cx, cy = int(size * 0.5), int(size * rng.uniform(0.6, 0.72))
        w, h = int(size * rng.uniform(0.05, 0.09)), int(size * rng.uniform(0.08, 0.16))
        shape = rng.integers(3)
        if shape == 0:
            cv2.ellipse(tex, (cx, cy), (w, h), 0, 0, 360, ink, -1)
        elif shape == 1:
            cv2.rectangle(tex, (cx - w, cy - h), (cx + w, cy + h), ink, -1)
        letters = "".join(rng.choice(list("ABCDEFGHKMNRSTXZ"), rng.integers(2, 5)))
        scale = size / 256 * rng.uniform(0.4, 0.7)
        (tw, th), _ = cv2.getTextSize(letters, cv2.FONT_HERSHEY_DUPLEX, scale, 2)
        text = np.zeros((size, size), np.uint8)
        baseline = (cx - tw // 2, size - cy + th // 2)  # drawn upright, then flipped to v order
        cv2.putText(text, letters, baseline, cv2.FONT_HERSHEY_DUPLEX, scale, 255, 2)
        text = text[::-1]  # row 0 is the hem
        tex[text > 127] = color if shape < 2 else np.array(ink, np.float32)  # letters cut out of
        # the shape in the garment's colour, or printed in ink when there is no shape
    # the fabric: a fine weave and low-frequency shading (creases, dye), multiplicative
    u = np.arange(size)[None, :] / size
    v = np.arange(size)[:, None] / size
    weave = 1.0 + 0.04 * np.sin(2 * np.pi * 90 * u) * np.sin(2 * np.pi * 90 * v)
    fabric = np.random.default_rng([int(seed), 1])  # its own stream: the same cloth under any print
    noise = cv2.GaussianBlur(
        fabric.normal(0, 1, (size, size)).astype(np.float32), (0, 0), size / 24
    )
    shade = 1.0 + 0.08 * noise / max(float(np.abs(noise).max()), 1e-6)
    return np.clip(tex * (weave * shade)[..., None], 0.0, 1.0).astype(np.float32)
