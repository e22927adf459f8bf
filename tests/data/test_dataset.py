"""Splits and samples: shapes, views, inputs, anchors; lazy reads equal in-memory ones."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from garmentnet.data.dataset import GarmentDataset, make_split
from garmentnet.data.format import DatasetError, open_dataset


@pytest.fixture(scope="module")
def ds(tiny_dataset):
    return open_dataset(tiny_dataset)


def test_random_split_is_seeded_and_90_10():
    seq = np.repeat(np.arange(10), 10)
    train, test = make_split(seq, "random", test_fraction=0.1, seed=1)
    assert len(test) == 10 and len(train) == 90
    assert not set(train) & set(test)
    again = make_split(seq, "random", test_fraction=0.1, seed=1)
    np.testing.assert_array_equal(again[1], test)
    assert not np.array_equal(make_split(seq, "random", test_fraction=0.1, seed=2)[1], test)


def test_random_split_keeps_a_frames_renders_together():
    seq = np.repeat(np.arange(10), 30)
    group = np.repeat(np.arange(100), 3)  # 100 simulated frames rendered three times each
    train, test = make_split(seq, "random", seed=3, group=group)
    assert not set(group[train]) & set(group[test])
    assert len(test) == pytest.approx(30, abs=3) and len(train) + len(test) == 300
    # one render per frame: exactly the per-sample split
    flat = make_split(seq, "random", seed=3, group=np.arange(300))
    plain = make_split(seq, "random", seed=3)
    assert all(np.array_equal(a, b) for a, b in zip(flat, plain, strict=True))


def test_sequence_split_keeps_sequences_whole():
    seq = np.repeat(np.arange(7), [5, 9, 3, 8, 8, 4, 6])
    train, test = make_split(seq, "sequence", test_fraction=0.2, seed=0)
    assert not set(seq[train]) & set(seq[test])
    assert len(train) + len(test) == len(seq)
    assert len(test) >= 0.2 * len(seq)
    with pytest.raises(DatasetError, match="sequence"):
        make_split(np.zeros(5, int), "sequence")


def test_sequence_split_on_tiny(ds):
    seq = np.asarray(ds.arrays["sequence"])
    train, test = make_split(seq, "sequence", seed=0)
    assert len(train) and len(test)
    assert not set(seq[train]) & set(seq[test])


@pytest.mark.parametrize(
    ("views", "inp", "rep"),
    [
        ("front", "rgb", "gfg"),
        ("front+back", "silhouette", "gfb"),
        ("front+back", "rgb", "gfg"),
        ("front", "rgb", "gfb_fixed"),
        ("front", "rgb", "gfb_blend"),
    ],
)
def test_samples(ds, views, inp, rep):
    idx = np.arange(3)
    d = GarmentDataset(ds, idx, representation=rep, input=inp, views=views, in_memory=True)
    s = d[1]
    nviews = 2 if views == "front+back" else 1
    n = len(ds.template["vertices"])
    assert s["images"].shape == (nviews, 3, 64, 64) and s["images"].dtype == torch.float32
    assert 0.0 <= float(s["images"].min()) and float(s["images"].max()) <= 1.0
    assert s["vertices"].shape == (n, 3) and s["anchor"].shape == (n, 3)
    np.testing.assert_allclose(s["vertices"].numpy(), ds.arrays["garment"][1], atol=0)
    if inp == "silhouette":  # the mask, three identical channels, values 0/1
        m = ds.arrays["masks"][1][0] / 255.0
        np.testing.assert_allclose(s["images"][0, 0].numpy(), m)
        assert torch.equal(s["images"][:, 0], s["images"][:, 2])
    else:
        np.testing.assert_allclose(
            s["images"][0].permute(1, 2, 0).numpy() * 255, ds.arrays["images"][1][0], atol=1e-3
        )
    if views == "front+back":
        assert not torch.equal(s["images"][0], s["images"][1])
    if rep == "gfg":
        np.testing.assert_array_equal(s["anchor"].numpy(), ds.template["vertices"])
    elif rep == "gfb_fixed":  # this frame's body at the template's closest reference-body vertex
        np.testing.assert_array_equal(
            s["anchor"].numpy(), ds.arrays["body_vertices"][1][d.fixed_closest]
        )
    elif rep == "gfb_blend":  # this frame's body through the reference body's blend weights
        np.testing.assert_allclose(
            s["anchor"].numpy(), d.blend @ ds.arrays["body_vertices"][1], atol=1e-6
        )
    else:
        body, closest = ds.arrays["body_vertices"][1], ds.arrays["body_closest"][1]
        np.testing.assert_array_equal(s["anchor"].numpy(), body[closest])
    # lazily read samples are the same
    lazy = GarmentDataset(ds, idx, representation=rep, input=inp, views=views, in_memory=False)[1]
    for k in ("images", "vertices", "anchor"):
        assert torch.equal(lazy[k], s[k])
    assert lazy["index"] == s["index"] == 1
    # offsets for statistics: vertices - anchor
    blocks = np.concatenate(list(d.offsets_blocks(block_size=2)))
    np.testing.assert_allclose(blocks[1], (s["vertices"] - s["anchor"]).numpy(), atol=1e-7)


def test_bad_axis_values(ds):
    with pytest.raises(ValueError, match="input"):
        GarmentDataset(ds, np.arange(2), input="depth")
    with pytest.raises(ValueError, match="views"):
        GarmentDataset(ds, np.arange(2), views="left")
