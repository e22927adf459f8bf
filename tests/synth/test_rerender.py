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
