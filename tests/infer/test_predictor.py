"""The inference building blocks in-process: network input, GfB decoding on a body, dressing a
body (phenotype, pose, user mesh) without interpenetration, smoothing, the preview rasterizer.

(Named test_predictor.py, not test_predict.py: pytest's default import mode needs unique test
file basenames, and tests/tasks/test_predict.py exists.)
"""

from __future__ import annotations

import numpy as np
import pytest
import torch
from omegaconf import OmegaConf

from garmentnet.data.format import faces_hash, open_dataset
from garmentnet.data.representation import Normalizer
from garmentnet.errors import GarmentnetError, UserError
from garmentnet.geometry.proximity import inside_body
from garmentnet.infer.dress_body import TargetBody, body_requested, gfb_vertices, load_body
from garmentnet.infer.predictor import Predictor
from garmentnet.infer.preview import panel, preview_sheet, rasterize, render_mesh
from garmentnet.infer.video import smooth_trajectories

BODY_KEYS = dict(gender=None, age=None, muscle=None, weight=None, height=None, proportions=None,
                 mesh=None, motion=None, frame=0)  # fmt: skip


def body_cfg(**kw):
    return OmegaConf.create(BODY_KEYS | kw)


@pytest.fixture(scope="module")
def ds(tiny_dataset):
    return open_dataset(tiny_dataset)


def make_predictor(ds, *, representation="gfg", input="rgb", views="front", std=0.01):  # noqa: A002
    """A predictor around a fresh (untrained) module tied to the dataset's template."""
    from garmentnet.module import GarmentModule

    t = ds.template
    n, m = len(t["vertices"]), len(t["faces"])
    num_views = 2 if views == "front+back" else 1
    model = {
        "_target_": "garmentnet.models.SqueezeNetRegressor",
        "in_channels": 3,
        "head": "pooled",
    }
    if num_views == 2:
        model = {
            "_target_": "garmentnet.models.LateFusionRegressor",
            "pooling": "max",
            "head": "pooled",
        }
    loss = {"_target_": "garmentnet.losses.CompositeLoss", "terms": {"mse": {
        "module": {"_target_": "garmentnet.losses.VertexMSE"}, "weight": 1.0,
        "inputs": {"pred": "pred_normalized", "target": "target_normalized"}}}}  # fmt: skip
    module = GarmentModule(
        model, loss, num_vertices=n, num_faces=m, faces_hash=faces_hash(t["faces"]),
        garment="tshirt", representation=representation, input=input, views=views,
        num_views=num_views,
    )  # fmt: skip
    norm = Normalizer(n)
    norm.std.fill_(std)
    if representation == "gfb":  # mean offsets: garment minus closest body vertex, ~1-3 cm out
        g = np.asarray(ds.arrays["garment"][:])
        b = np.asarray(ds.arrays["body_vertices"][:])
        c = np.asarray(ds.arrays["body_closest"][:]).astype(np.int64)
        off = g - np.take_along_axis(b, c[..., None], axis=1)
        norm.mean.copy_(torch.from_numpy(off.mean(0).ravel()).float())
    module.set_targets(t, norm)
    torch.manual_seed(0)
    return Predictor(module.eval())


def test_network_input_matches_training(ds):
    """The tensor fed at inference is the dataset's (rgb / 255; silhouette = mask x 3)."""
    from garmentnet.data.dataset import GarmentDataset

    imgs = np.asarray(ds.arrays["images"].take(np.array([0])))[:, :1]
    masks = np.asarray(ds.arrays["masks"].take(np.array([0])))[:, :1]
    for kind in ("rgb", "silhouette"):
        p = make_predictor(ds, input=kind)
        ref = GarmentDataset(ds, np.array([0]), input=kind)[0]["images"]
        assert torch.equal(p.to_tensor(imgs, masks)[0], ref), kind


def test_prepare_is_the_generators_crop_resize(ds):
    from garmentnet.data.preprocess import crop_resize

    rng = np.random.default_rng(0)
    photo = rng.integers(0, 255, (120, 90, 3), dtype=np.uint8)
    mask = np.zeros((120, 90), bool)
    mask[30:100, 20:70] = True
    p = make_predictor(ds)
    x, crops, cmasks = p.prepare([photo], [mask])
    ref, ref_mask = crop_resize(photo, mask, size=64, pad=5)
    assert x.shape == (1, 1, 3, 64, 64) and np.array_equal(crops[0], ref)
    assert np.array_equal(cmasks[0], ref_mask)
    with pytest.raises(UserError, match="1 view"):
        p.prepare([photo, photo], [mask, mask])


def test_gfb_decoding_on_a_body(ds):
    """GfB decoding: body[closest] + offset, the closest vertex found from a first estimate and
    re-searched. With the right first estimate it is exact; the template-based estimate (the
    reference body's correspondence) is exact for the template on its own body, moved anywhere."""
    t = ds.template
    g = np.asarray(ds.arrays["garment"].take(np.array([0])))[0].astype(np.float64)
    b = np.asarray(ds.arrays["body_vertices"].take(np.array([0])))[0].astype(np.float64)
    c = np.asarray(ds.arrays["body_closest"].take(np.array([0])))[0].astype(np.int64)
    rec, idx = gfb_vertices(g - b[c], t["vertices"], b, closest0=c)
    assert np.array_equal(idx, c) and np.abs(rec - g).max() < 1e-9

    ref = t["body_vertices"].astype(np.float64)
    body = TargetBody(ref[None] + [0.1, -0.2, 0.3], t["body_faces"], np.eye(4), {},
                      reference_vertices=ref)  # fmt: skip
    c0 = body.template_closest(0, t["vertices"])
    offsets = t["vertices"] - ref[c0]
    for iterations in (0, 1):
        rec, _ = gfb_vertices(offsets, t["vertices"], body.frame(0), body.tree(0), closest0=c0,
                              iterations=iterations)  # fmt: skip
        assert np.abs(rec - (t["vertices"] + [0.1, -0.2, 0.3])).max() < 1e-6


def test_gfb_blend_decoding_follows_the_body(ds):
    """gfb_blend: offsets + the reference blend of the target body's vertices. The template's own
    blend offsets on its body moved anywhere rebuild the template moved there, through both the
    predictor's decoding and run() with a TargetBody (whose blend comes from the reference)."""
    from garmentnet.data.representation import anchors, blend_weights

    t = ds.template
    ref = t["body_vertices"].astype(np.float64)
    w = blend_weights(t["vertices"], ref)
    offsets = t["vertices"] - anchors("gfb_blend", body_vertices=ref, blend=w)
    p = make_predictor(ds, representation="gfb_blend")
    moved = ref + [0.1, -0.2, 0.3]
    rec = p.vertices(offsets, body=moved, blend=w)
    assert np.abs(rec - (t["vertices"] + [0.1, -0.2, 0.3])).max() < 1e-6
    # without given weights they are found on the body itself (a mesh of another topology)
    assert np.abs(p.vertices(offsets, body=ref) - t["vertices"]).max() < 1e-6
    body = TargetBody(moved[None], t["body_faces"], np.eye(4), {}, reference_vertices=ref)
    assert body.template_blend(0, t["vertices"]) is body.prepare(
        t["vertices"], "gfb_blend"
    ).template_blend(0, t["vertices"])
    np.testing.assert_allclose(body.template_blend(0, t["vertices"]).toarray()[:5], w.toarray()[:5])
    img = np.asarray(ds.arrays["images"].take(np.array([0])))[0, 0]
    mask = np.asarray(ds.arrays["masks"].take(np.array([0])))[0, 0] > 0
    res = p.run([[img]], [[mask]], body=body, resolve=False)
    assert res.vertices.shape == (1, *t["vertices"].shape)
    # an untrained net adds small noise (std 1 cm) to the mean offset (zero): near the blend anchors
    anchor = anchors("gfb_blend", body_vertices=moved, blend=w)
    assert np.linalg.norm(res.vertices[0] - anchor, axis=-1).mean() < 0.1


def test_run_gfb_on_a_dataset_body_leaves_nothing_inside(ds):
    p = make_predictor(ds, representation="gfb", std=0.02)
    img = np.asarray(ds.arrays["images"].take(np.array([0])))[0, 0]
    mask = np.asarray(ds.arrays["masks"].take(np.array([0])))[0, 0] > 0
    bv = np.asarray(ds.arrays["body_vertices"].take(np.array([0])))[0].astype(np.float64)
    bf = ds.template["body_faces"].astype(np.int64)
    body = TargetBody(bv[None], bf, np.eye(4), {"kind": "dataset"},
                      reference_vertices=ds.template["body_vertices"])  # fmt: skip
    raw = p.run([[img]], [[mask]], body=body, resolve=False)
    before = inside_body(raw.vertices[0], bv, bf).sum()
    res = p.run([[img]], [[mask]], body=body)
    assert before > 0  # an untrained net with 2 cm noise: some vertices inside
    assert res.interpenetration[0]["penetrating_after"] == 0
    assert inside_body(res.vertices[0], bv, bf).sum() == 0
    assert set(res.timings_ms) >= {"preprocessing", "network", "mesh_assembly", "interpenetration"}
    with pytest.raises(UserError, match="needs a body"):
        p.run([[img]], [[mask]])


def test_gfg_run_batches_frames(ds):
    p = make_predictor(ds)
    imgs = np.asarray(ds.arrays["images"][:])[:, 0]
    masks = np.asarray(ds.arrays["masks"][:])[:, 0] > 0
    res = p.run([[i] for i in imgs], [[m] for m in masks], smooth=1.0)
    assert res.vertices.shape == (len(imgs), *ds.template["vertices"].shape)
    assert np.isfinite(res.vertices).all() and res.body_vertices is None


def test_body_requested():
    assert not body_requested(body_cfg())
    assert body_requested(body_cfg(weight=0.3)) and body_requested(body_cfg(mesh="b.obj"))


@pytest.fixture(scope="module")
def anny_body():
    pytest.importorskip("anny")
    from garmentnet.synth.body.anny import make_body, reference_phenotype

    return make_body(reference_phenotype("male") | {"weight": 0.8, "height": 0.5})


def test_body_from_phenotype_rest_and_pose(anny_body):
    body = load_body(body_cfg(weight=0.8, height=0.5), garment="tshirt")
    expected = anny_body.rest_vertices - anny_body.rest_root  # the dataset's root frame
    assert body.vertices.shape == (1, 13718, 3)
    assert np.abs(body.vertices[0] - expected).max() < 1e-5
    assert body.source["phenotype"]["gender"] == 0.0  # T-shirt: the male reference adult
    assert load_body(body_cfg(), garment="dress").source["phenotype"]["gender"] == 1.0
    posed = load_body(body_cfg(weight=0.8, height=0.5, motion="walk", frame=5), garment="tshirt",
                      num_frames=3)  # fmt: skip
    assert posed.vertices.shape == (3, 13718, 3)
    assert np.abs(posed.vertices[0] - expected).max() > 0.02  # walking, not the A-pose
    assert np.linalg.norm(posed.vertices[0].mean(0) - expected.mean(0)) < 0.15  # root frame
    with pytest.raises(UserError, match="body.weight"):
        load_body(body_cfg(weight=1.5), garment="tshirt")
    with pytest.raises(GarmentnetError, match="body.motion"):
        load_body(body_cfg(motion="moonwalk"), garment="tshirt")


def test_body_from_a_user_mesh(anny_body, tmp_path):
    import trimesh

    # the body as a user would export it: world frame (standing on the ground), turned 20°
    a = np.radians(20)
    rot = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    world = anny_body.rest_vertices.astype(np.float64) @ rot.T + [0.3, -0.2, 0.0]
    trimesh.Trimesh(world, anny_body.faces, process=False).export(tmp_path / "body.obj")
    body = load_body(body_cfg(mesh=str(tmp_path / "body.obj")), garment="tshirt")
    root = anny_body.rest_vertices - anny_body.rest_root
    assert np.abs(body.vertices[0] - root).mean() < 0.01  # pelvis fit: about the root frame
    assert np.abs(body.output(body.vertices[0]) - world).max() < 1e-4  # and back to the file's
    trimesh.Trimesh(world[:100], process=False).export(tmp_path / "few.obj")
    with pytest.raises(UserError, match="13718"):
        load_body(body_cfg(mesh=str(tmp_path / "few.obj")), garment="tshirt")
    with pytest.raises(UserError, match="no phenotype"):
        load_body(body_cfg(mesh=str(tmp_path / "body.obj"), weight=0.2), garment="tshirt")


def test_smooth_trajectories():
    rng = np.random.default_rng(0)
    still = np.repeat(rng.normal(size=(1, 50, 3)), 8, axis=0)
    assert np.allclose(smooth_trajectories(still, 2.0), still)  # a still garment stays still
    noisy = still + rng.normal(scale=0.01, size=still.shape)
    assert np.abs(smooth_trajectories(noisy, 2.0) - still).std() < 0.6 * np.abs(noisy - still).std()
    assert smooth_trajectories(noisy, 0) is noisy


def test_rasterizer_nearest_face_wins():
    # two squares (2 triangles each): red at depth 1 over [10, 30]², blue at depth 2 over [20, 40]²
    def square(x0, x1):
        return np.array([[x0, x0], [x1, x0], [x1, x1], [x0, x1]], float)

    xy = np.concatenate([square(10, 30), square(20, 40)])
    depth = np.array([1.0] * 4 + [2.0] * 4)
    faces = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
    colors = np.array([[255, 0, 0]] * 2 + [[0, 0, 255]] * 2, np.uint8)
    img, cov = rasterize(xy, depth, faces, colors, (50, 50))
    assert cov.sum() == 400 + 400 - 100
    assert (img[25, 25] == (255, 0, 0)).all() and (img[35, 35] == (0, 0, 255)).all()
    assert (img[5, 5] == 255).all()


def test_preview_sheet(ds):
    t = ds.template
    img = np.asarray(ds.arrays["images"].take(np.array([0])))[0, 0]
    mask = np.asarray(ds.arrays["masks"].take(np.array([0])))[0, 0] > 0
    sheet = preview_sheet([img], [mask], [img], t["vertices"], t["faces"],
                          body=(t["body_vertices"], t["body_faces"]), size=128)  # fmt: skip
    assert sheet.shape == (128, 5 * 128 + 4 * 4, 3) and sheet.dtype == np.uint8
    front = render_mesh([(t["vertices"], t["faces"], (70, 120, 200))], view="front", size=96)
    assert 0.2 < (front != 255).any(axis=2).mean() < 0.9  # the shirt fills the framed square
    assert panel(np.zeros((10, 40), bool), 64).shape == (64, 64, 3)
