"""Re-rendering a dataset: the same simulated frames with new looks, recorded, valid."""

from __future__ import annotations

import numpy as np

from garmentnet.data.format import open_dataset, validate
from garmentnet.synth.render.appearance import PLAIN
from garmentnet.synth.rerender import rerender


def test_rerender_keeps_the_cloth_and_changes_the_looks(tiny_dataset, tmp_path):
    src = open_dataset(tiny_dataset)
    plain = open_dataset(rerender(tiny_dataset, tmp_path / "plain", randomize=False, spp=4))
    looks = open_dataset(rerender(tiny_dataset, tmp_path / "looks", seed=1, spp=4))
    for ds in (plain, looks):
        validate(ds.root)
        assert len(ds) == len(src)
        for name in ("garment", "body_vertices", "camera", "sequence", "frame", "color"):
            assert np.array_equal(np.asarray(ds.arrays[name][:]), np.asarray(src.arrays[name][:]))
    a = np.asarray(looks.arrays["appearance"][:])
    assert a.shape == (len(src), 2, 4)
    assert (np.asarray(plain.arrays["appearance"][:]) == PLAIN).all()
    assert len(np.unique(a[:, 0, 1])) == len(src)  # a texture seed per sample
    masks_plain, masks_looks = (np.asarray(d.arrays["masks"][:]) > 0 for d in (plain, looks))
    assert (masks_plain == masks_looks).mean() > 0.99  # the same garment pixels
    diff = np.abs(
        np.asarray(plain.arrays["images"][:], float) - np.asarray(looks.arrays["images"][:], float)
    )
    assert diff[masks_plain].mean() > 10  # other looks


def test_rerender_draws_add_renders_of_each_frame(tiny_dataset, tmp_path):
    src = open_dataset(tiny_dataset)
    out = open_dataset(rerender(tiny_dataset, tmp_path / "d2", seed=2, spp=4, draws=2))
    validate(out.root)
    assert len(out) == 2 * len(src)
    assert out.manifest["config"]["render"]["draws"] == 2
    for name in ("garment", "body_vertices", "sequence", "frame", "root"):
        a, b = np.asarray(out.arrays[name][:]), np.asarray(src.arrays[name][:])
        assert np.array_equal(a[0::2], b) and np.array_equal(a[1::2], b)
    cams = np.asarray(out.arrays["camera"][:])
    assert np.array_equal(cams[0::2], np.asarray(src.arrays["camera"][:]))  # the first draw: SRC's
    assert not np.allclose(cams[1::2], cams[0::2])  # the second: a new camera on the pelvis normal
    # the new camera still looks at the garment: as much of the image is cloth as in the first draw
    fill = (np.asarray(out.arrays["masks"][:]) > 0).mean(axis=(2, 3))
    assert np.allclose(fill[1::2], fill[0::2], atol=0.25)


def test_rerender_refuses_zero_draws(tiny_dataset, tmp_path):
    import pytest

    from garmentnet.synth.rerender import RerenderError

    with pytest.raises(RerenderError, match="draws"):
        rerender(tiny_dataset, tmp_path / "d0", draws=0)
    assert not (tmp_path / "d0").exists()
