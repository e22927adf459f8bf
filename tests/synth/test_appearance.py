"""Appearance randomization: textures, skin tones, indoor light; recorded draws re-render exactly."""

from __future__ import annotations

import numpy as np
import pytest
from test_render import RES, SPP, inputs, scene  # noqa: F401

from garmentnet.synth.render import mitsuba as R
from garmentnet.synth.render.appearance import (
    PLAIN,
    TEXTURE_KINDS,
    garment_texture,
    sample_appearance,
    template_uv,
)

COLOR = np.array([0.5, 0.1, 0.1], np.float32)


def test_textures_are_a_function_of_their_draws():
    for kind in range(len(TEXTURE_KINDS)):
        a, b = garment_texture(COLOR, kind, 7), garment_texture(COLOR, kind, 7)
        assert a.shape == (256, 256, 3) and a.dtype == np.float32
        assert np.array_equal(a, b) and 0 <= a.min() and a.max() <= 1
    plain, stripes = garment_texture(COLOR, 0, 7), garment_texture(COLOR, 1, 7)
    assert np.abs(plain - COLOR).max() < 0.1  # the colour, with only the weave and shading
    assert np.abs(stripes - COLOR).max(-1).mean() > 0.1  # bands of a second colour
    printed = garment_texture(COLOR, 2, 7)
    chest = np.abs(printed - plain)[140:200, 100:156].max(-1)
    assert (chest > 0.1).mean() > 0.02 and (np.abs(printed - plain)[:100].max(-1) < 1e-6).all()


def test_sample_appearance():
    rng = np.random.default_rng(0)
    draws = np.stack([sample_appearance(rng, 2) for _ in range(200)])
    assert draws.shape == (200, 2, 4) and draws.dtype == np.int32
    assert np.array_equal(draws[:, 0], draws[:, 1])  # the views share garment, person, light
    assert set(draws[:, 0, 0]) == set(range(len(TEXTURE_KINDS)))
    assert 0.2 < draws[:, 0, 3].mean() < 0.5  # some indoor
    assert np.array_equal(sample_appearance(rng, 2, randomize=False), np.stack([PLAIN] * 2))


def test_uv_map(scene):  # noqa: F811
    uv = template_uv(scene["gv"])
    assert uv.shape == (len(scene["gv"]), 2) and uv.min() >= 0 and uv.max() <= 1
    front = scene["gv"][:, 1] < np.median(scene["gv"][:, 1])  # the body faces -y
    assert abs(np.median(uv[front, 0]) - 0.5) < 0.1  # the chest's centre line at u = 0.5


@pytest.mark.parametrize("draw", [[3, 11, 4, 0], [1, 5, 0, 1]], ids=["printed-dark-skin", "indoor"])
def test_randomized_render(scene, inputs, draw):  # noqa: F811
    cams, light = inputs
    uv = template_uv(scene["gv"])
    args = (scene["gv"], scene["gf"], scene["bv"], scene["bf"], cams, light, COLOR)
    kw = dict(resolution=RES, spp=SPP, variant="scalar_rgb", seed=1, uv=uv)
    plain, plain_mask = R.render_views(*args, **kw, appearance=PLAIN)
    rgb, mask = R.render_views(*args, **kw, appearance=np.array(draw, np.int32))
    again, _ = R.render_views(*args, **kw, appearance=np.array(draw, np.int32))
    assert np.array_equal(mask, plain_mask)  # the garment's pixels do not depend on its looks
    assert np.abs(rgb - again).max() < 1e-3  # the recorded draws re-render the sample
    assert np.abs(rgb - plain)[mask].mean() > 0.03
    assert np.isfinite(rgb).all() and 0.05 < rgb[mask].mean() < 0.95  # lit, not black or blown
