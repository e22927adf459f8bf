"""gfg / gfb offsets and their inverse; the target normalizer."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from garmentnet.data.format import open_dataset
from garmentnet.data.representation import (
    Normalizer,
    anchors,
    blend_weights,
    fixed_closest,
    from_offsets,
    to_offsets,
)
from garmentnet.geometry.mesh import uniform_laplacian


@pytest.fixture(scope="module")
def sample(tiny_dataset):
    ds = open_dataset(tiny_dataset)
    idx = np.arange(min(4, len(ds)))
    return {
        "template": ds.template["vertices"],
        "garment": ds.arrays["garment"].take(idx),
        "body": ds.arrays["body_vertices"].take(idx),
        "closest": ds.arrays["body_closest"].take(idx),
    }


def test_gfg_round_trip(sample):
    a = anchors("gfg", template_vertices=sample["template"])
    off = to_offsets(sample["garment"], a)
    assert off.shape == sample["garment"].shape
    np.testing.assert_allclose(from_offsets(off, a), sample["garment"], atol=1e-6)
    np.testing.assert_allclose(off[0], sample["garment"][0] - sample["template"], atol=1e-7)


def test_gfb_anchor_is_the_closest_body_vertex(sample):
    a = anchors("gfb", body_vertices=sample["body"], body_closest=sample["closest"])
    b, n = sample["closest"].shape
    assert a.shape == (b, n, 3)
    i, j = 1 % b, n // 2
    np.testing.assert_array_equal(a[i, j], sample["body"][i, sample["closest"][i, j]])
    off = to_offsets(sample["garment"], a)
    np.testing.assert_allclose(from_offsets(off, a), sample["garment"], atol=1e-6)
    # torch in, torch out, same values; unbatched too
    at = anchors(
        "gfb",
        body_vertices=torch.from_numpy(sample["body"]),
        body_closest=torch.from_numpy(sample["closest"]),
    )
    np.testing.assert_array_equal(at.numpy(), a)
    np.testing.assert_array_equal(
        anchors("gfb", body_vertices=sample["body"][0], body_closest=sample["closest"][0]), a[0]
    )
    # gfb offsets are short: the garment sits on the body
    assert np.linalg.norm(off, axis=-1).mean() < 0.3


def test_gfb_fixed_anchor_is_one_body_vertex_per_garment_vertex_in_every_frame(
    sample, tiny_dataset
):
    template = open_dataset(tiny_dataset).template
    closest = fixed_closest(template)
    n = len(template["vertices"])
    assert closest.shape == (n,)
    # on the reference body at rest it is the closest vertex of each template vertex
    v, body = template["vertices"][:50], template["body_vertices"]
    nearest = np.linalg.norm(v[:, None] - body[None], axis=-1).min(axis=1)
    np.testing.assert_allclose(np.linalg.norm(v - body[closest[:50]], axis=-1), nearest, rtol=1e-5)
    a = anchors("gfb_fixed", body_vertices=sample["body"], body_closest=closest)
    assert a.shape == (len(sample["body"]), n, 3)
    np.testing.assert_array_equal(a[1], sample["body"][1][closest])
    at = anchors("gfb_fixed", body_vertices=torch.from_numpy(sample["body"]), body_closest=closest)
    np.testing.assert_array_equal(at.numpy(), a)
    # the paper's per-frame anchor switches vertex between frames; the fixed one never does, so
    # the offsets of two template neighbours differ by no more than the garment's own edge
    off = to_offsets(sample["garment"], a)
    e = template["faces"][:, :2]
    jump_fixed = np.linalg.norm(off[:, e[:, 0]] - off[:, e[:, 1]], axis=-1).max()
    paper = anchors("gfb", body_vertices=sample["body"], body_closest=sample["closest"])
    off_paper = to_offsets(sample["garment"], paper)
    jump_paper = np.linalg.norm(off_paper[:, e[:, 0]] - off_paper[:, e[:, 1]], axis=-1).max()
    assert jump_fixed < jump_paper


def test_gfb_blend_anchors_move_with_the_body_and_keep_neighbours_together(sample, tiny_dataset):
    template = open_dataset(tiny_dataset).template
    v, ref = template["vertices"], template["body_vertices"]
    w = blend_weights(v, ref)
    assert w.shape == (len(v), len(ref))
    np.testing.assert_allclose(np.asarray(w.sum(1)).ravel(), 1.0, rtol=1e-6)
    assert (w.getnnz(axis=1) == 64).all() and w.data.min() >= 0.0
    # the nearest body vertex weighs most; on the reference body the anchor stays near the
    # closest vertex (within the 6 cm blend), not somewhere across the body
    closest = fixed_closest(template)
    assert (np.asarray(w.argmax(axis=1)).ravel() == closest).mean() > 0.95
    a0 = anchors("gfb_blend", body_vertices=ref, blend=w)
    assert np.linalg.norm(a0 - ref[closest], axis=-1).max() < 0.06
    # batched numpy, torch and unbatched give the same anchors; the round trip is exact
    a = anchors("gfb_blend", body_vertices=sample["body"], blend=w)
    assert a.shape == (len(sample["body"]), len(v), 3) and a.dtype == sample["body"].dtype
    at = anchors("gfb_blend", body_vertices=torch.from_numpy(sample["body"]), blend=w)
    np.testing.assert_allclose(at.numpy(), a, atol=1e-6)
    np.testing.assert_allclose(
        anchors("gfb_blend", body_vertices=sample["body"][1], blend=w), a[1], atol=1e-7
    )
    off = to_offsets(sample["garment"], a)
    np.testing.assert_allclose(from_offsets(off, a), sample["garment"], atol=1e-6)
    # one anchor per vertex jumps between body parts (armpit, shoulder) and steps from body
    # vertex to body vertex; the blended anchor field is smooth over the garment (its uniform
    # Laplacian, the gap between a vertex's anchor and its neighbours' mean, is far smaller)
    lap = uniform_laplacian(template["faces"], len(v))
    fixed = anchors("gfb_fixed", body_vertices=sample["body"], body_closest=closest)
    rough = {
        k: np.linalg.norm(lap @ x[1], axis=-1).mean() for k, x in (("fixed", fixed), ("blend", a))
    }
    assert rough["blend"] < 0.5 * rough["fixed"]
    with pytest.raises(ValueError, match="blend"):
        anchors("gfb_blend", body_vertices=ref)


def test_unknown_representation():
    with pytest.raises(ValueError, match="representation"):
        anchors("gfx", template_vertices=np.zeros((3, 3)))


@pytest.mark.parametrize("mode", ["axis", "coordinate", "none"])
def test_normalizer(mode):
    rng = np.random.default_rng(0)
    n = 50
    scale = np.array([0.01, 0.02, 0.05])
    x = (rng.normal(size=(200, n, 3)) * scale + 0.1).astype(np.float32)
    norm = Normalizer(n, mode).fit([x[:120], x[120:]])  # blocks
    z = norm.normalize(torch.from_numpy(x))
    assert z.shape == (200, 3 * n)
    assert abs(float(z.mean())) < 1e-4
    if mode != "none":
        per_axis = z.reshape(200, n, 3).std(dim=(0, 1), unbiased=False)
        torch.testing.assert_close(per_axis, torch.ones(3), atol=0.02, rtol=0)
    else:
        torch.testing.assert_close(norm.std, torch.ones(3 * n))
    if mode == "axis":  # one std per axis, shared by every vertex
        assert torch.allclose(norm.std.reshape(n, 3), norm.std.reshape(n, 3)[:1].expand(n, 3))
    back = norm.denormalize(z)
    torch.testing.assert_close(back, torch.from_numpy(x), atol=1e-6, rtol=1e-5)
    # buffers travel in a state dict
    other = Normalizer(n, mode)
    other.load_state_dict(norm.state_dict())
    torch.testing.assert_close(other.normalize(torch.from_numpy(x)), z)
