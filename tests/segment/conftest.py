"""The segmentation tests' scene files (see segment_scene.py for the renders)."""

from __future__ import annotations

import numpy as np
import pytest

anny = pytest.importorskip("anny")
trimesh = pytest.importorskip("trimesh")


@pytest.fixture(scope="module")
def scene_dir(tmp_path_factory):
    """PLY files of the anny rest body and a garment-like mesh on it."""
    from garmentnet.geometry.proximity import body_vertex_normals

    model = anny.Anny(rig="cmu_mb")
    bv = model(phenotype_kwargs={"gender": 0.0, "age": 0.7})["vertices"][0].detach().numpy()
    bv = bv.astype(np.float64)
    bf = model.get_triangular_faces().numpy().astype(np.int64)
    x, z = np.abs(bv[:, 0]), bv[:, 2]
    # torso from the hips to the neck, plus the upper arms (short sleeves)
    keep = (z > 0.0) & (z < 0.56) & ((x < 0.19) | (z > 0.36))
    shirt = trimesh.Trimesh(bv + 0.008 * body_vertex_normals(bv, bf), bf[keep[bf].all(1)])
    shirt = max(shirt.split(only_watertight=False), key=lambda c: len(c.faces))
    out = tmp_path_factory.mktemp("segment_scene")
    trimesh.Trimesh(bv, bf, process=False).export(out / "body.ply")
    shirt.export(out / "garment.ply")
    # trousers: the hips and legs, offset like the shirt (the hands hang beside them, outside)
    legs = (z < 0.03) & (z > -0.86) & (x < 0.2)
    pants = trimesh.Trimesh(bv + 0.008 * body_vertex_normals(bv, bf), bf[legs[bf].all(1)])
    pants = max(pants.split(only_watertight=False), key=lambda c: len(c.faces))
    pants.export(out / "trousers.ply")
    return out
