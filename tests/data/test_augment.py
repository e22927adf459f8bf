"""Mask-aware on-device augmentation: background exactly zero, shapes kept, off by default."""

from __future__ import annotations

import torch

from garmentnet.data.augment import DeviceAugment, make_augment


def _batch():
    torch.manual_seed(0)
    masks = torch.zeros(6, 2, 64, 64, dtype=torch.bool)
    masks[:, :, 16:48, 20:44] = True
    images = torch.rand(6, 2, 3, 64, 64).clamp_min(0.05) * masks[:, :, None]
    return images, masks


def test_background_stays_zero_and_garment_changes():
    images, masks = _batch()
    aug = DeviceAugment(p_color=1.0, p_affine=1.0, degrees=5, translate=0.05)
    out = aug(images, masks)
    assert out.shape == images.shape and out.dtype == images.dtype
    assert out.min() >= 0 and out.max() <= 1
    # wherever the (warped) garment is absent, every channel is exactly zero
    fg = out.amax(2) > 0
    assert torch.equal(out * fg[:, :, None], out)
    assert (out[~fg[:, :, None].expand_as(out)] == 0).all()
    assert not torch.allclose(out, images)
    # the affine jitter is small: most of the silhouette overlaps the original
    overlap = (fg & masks).sum() / masks.sum()
    assert overlap > 0.7


def test_mask_inferred_and_colour_off_for_silhouettes():
    images, masks = _batch()
    sil = masks[:, :, None].float().expand(-1, -1, 3, -1, -1)
    aug = make_augment(True, input="silhouette")
    assert not aug.color
    out = aug(sil)
    assert set(torch.unique(out).tolist()) <= {0.0, 1.0}


def test_make_augment_off_by_default():
    assert (
        make_augment(False) is None and make_augment(None) is None and make_augment("false") is None
    )
    assert isinstance(make_augment({"degrees": 0, "translate": 0, "scale": (1, 1)}), DeviceAugment)
    assert make_augment({"degrees": 0, "translate": 0, "scale": (1, 1)}).affine is False


def test_augment_brings_the_on_device_batches_it_runs_on():
    from garmentnet.data.datamodule import GarmentDataModule

    assert GarmentDataModule(root="unused", augment=True).on_device
    assert not GarmentDataModule(root="unused").on_device


def test_camera_degradations_blur_noise_jpeg_inside_the_mask():
    images, masks = _batch()
    smooth = torch.full_like(images, 0.5) * masks[:, :, None]  # a flat garment: blur keeps it,
    aug = DeviceAugment(color=False, degrees=0, translate=0, scale=(1, 1), p_degrade=1.0)
    out = aug(smooth, masks)  # noise and JPEG do not
    assert out.shape == smooth.shape and 0 <= out.min() and out.max() <= 1
    assert (out[~masks[:, :, None].expand_as(out)] == 0).all()  # background exactly zero
    inside = out[masks[:, :, None].expand_as(out)]
    assert 0.001 < inside.std() < 0.1 and abs(inside.mean() - 0.5) < 0.05
    off = DeviceAugment(color=False, degrees=0, translate=0, scale=(1, 1), p_degrade=0.0)
    assert torch.equal(off(smooth, masks), smooth)


def test_mirror_flip_flips_images_and_mirrors_labels_together(tiny_dataset):
    import numpy as np

    from garmentnet.data.augment import MirrorFlip
    from garmentnet.data.format import open_dataset
    from garmentnet.geometry.mirror import mirror_map, reflect

    ds = open_dataset(tiny_dataset)
    t = ds.template
    p, _ = mirror_map(t["vertices"], t["faces"])
    images = torch.rand(4, 2, 3, 64, 64)
    verts = torch.as_tensor(np.asarray(ds.arrays["garment"][:4]), dtype=torch.float32)
    anchor = torch.as_tensor(t["vertices"], dtype=torch.float32).expand(4, -1, -1)
    none = MirrorFlip(p, p=0.0)(images, verts, anchor)
    assert all(torch.equal(a, b) for a, b in zip(none, (images, verts, anchor), strict=True))
    img, v, a = MirrorFlip(p, p=1.0)(images, verts, anchor)
    assert torch.equal(img, images.flip(-1))  # every view, left-right (the width axis)
    want = np.stack([p @ reflect(x) for x in verts.double().numpy()])
    np.testing.assert_allclose(v.numpy(), want, atol=1e-5)
    # the offsets mirror with the labels: (v' - a') = P reflect(v - a), whatever the anchor
    np.testing.assert_allclose(
        (v - a).numpy(), np.stack([p @ reflect(x) for x in (verts - anchor).double().numpy()]),
        atol=1e-5,
    )  # fmt: skip
    torch.manual_seed(1)
    img, v, _ = MirrorFlip(p, p=0.5)(images, verts, anchor)
    flipped = [bool(torch.equal(img[i], images[i].flip(-1))) for i in range(4)]
    kept = [bool(torch.equal(img[i], images[i])) for i in range(4)]
    assert all(f != k for f, k in zip(flipped, kept, strict=True))  # each sample one or the other
    for i in range(4):  # a sample's label is mirrored exactly when its image is
        assert torch.equal(v[i], verts[i]) == kept[i]


def test_mirror_brings_the_on_device_batches_it_runs_on():
    from garmentnet.data.datamodule import GarmentDataModule

    assert GarmentDataModule(root="unused", mirror=True).on_device
