"""The simulated cloth proxy: a decimated template and the template's vertices carried on it."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from garmentnet.synth.cloth.physics_scenes import grid
from garmentnet.synth.cloth.proxy import make_proxy
from garmentnet.synth.cloth.simulate import SimError


@pytest.fixture(scope="module")
def sheet():
    """A 1 m cloth of 41 x 41 vertices with a bump, so the decimation flattens something."""
    v, f = grid(40, 40, 0.025)
    v = v - v.mean(axis=0)
    v[:, 2] = 0.05 * np.exp(-(v[:, 0] ** 2 + v[:, 1] ** 2) / 0.05)
    return v, f


def test_proxy_is_smaller_and_exact_at_rest(sheet):
    v, f = sheet
    proxy = make_proxy(v, f, 400)
    assert 300 <= len(proxy.vertices) <= 450 and proxy.faces.max() < len(proxy.vertices)
    assert proxy.num_template_vertices == len(v)
    np.testing.assert_allclose(proxy.carry(proxy.vertices), v, atol=1e-5)
    assert np.abs(proxy.offset).max() > 1e-4  # the bump is flattened somewhere, and restored


def test_proxy_is_deterministic(sheet):
    a, b = make_proxy(*sheet, 400), make_proxy(*sheet, 400)
    np.testing.assert_array_equal(a.faces, b.faces)
    np.testing.assert_array_equal(a.barycentric, b.barycentric)


def test_carried_vertices_follow_a_rigid_motion_exactly(sheet):
    v, f = sheet
    proxy = make_proxy(v, f, 400)
    rot = Rotation.from_euler("xyz", [30, -50, 110], degrees=True).as_matrix()
    shift = np.array([0.3, -1.0, 2.0])
    moved = proxy.vertices.astype(np.float64) @ rot.T + shift
    np.testing.assert_allclose(proxy.carry(moved), v @ rot.T + shift, atol=1e-5)
    frames = np.stack([proxy.vertices, moved])  # leading axes are kept
    assert proxy.carry(frames).shape == (2, len(v), 3)


def test_carried_vertices_stretch_with_the_proxy(sheet):
    v, f = sheet
    proxy = make_proxy(v, f, 400)
    stretched = proxy.vertices * np.array([1.1, 1.0, 1.0])
    carried = proxy.carry(stretched)
    inner = np.abs(v[:, 0]) < 0.4
    np.testing.assert_allclose(carried[inner, 0], 1.1 * v[inner, 0], atol=2e-3)


@pytest.mark.parametrize("target", [2, 41 * 41, 10**6])
def test_bad_proxy_size_is_one_line(sheet, target):
    with pytest.raises(SimError, match="sim.cloth_vertices"):
        make_proxy(*sheet, target)


def test_carry_refuses_frames_of_another_mesh(sheet):
    proxy = make_proxy(*sheet, 400)
    with pytest.raises(SimError, match="proxy frames"):
        proxy.carry(np.zeros((len(proxy.vertices) + 1, 3)))


def test_proxy_contact_scales_with_its_particle_mass():
    from garmentnet.synth.cloth.params import ClothParams
    from garmentnet.synth.cloth.proxy import proxy_params

    p = ClothParams()
    q = proxy_params(p, 6400, 1600)
    assert q.contact_ke == pytest.approx(4 * p.contact_ke)
    assert q.contact_kd == pytest.approx(4 * p.contact_kd)
    assert (q.density, q.tri_ke, q.particle_radius) == (p.density, p.tri_ke, p.particle_radius)


def test_shallow_penetration_is_pushed_out_and_deep_left_to_be_rejected():
    import trimesh

    from garmentnet.geometry.proximity import inside_body
    from garmentnet.synth.cloth.proxy import keep_outside

    ball = trimesh.creation.icosphere(subdivisions=4, radius=0.2)
    bv, bf = np.asarray(ball.vertices), np.asarray(ball.faces)
    cloth = trimesh.creation.icosphere(subdivisions=4, radius=0.21)
    cv, cf = np.asarray(cloth.vertices), np.asarray(cloth.faces)
    shallow = cv.copy()
    dent = shallow[:, 2] > 0.2  # a cap of the cloth sunk 5 mm into the ball
    shallow[dent] *= 0.19 / 0.21
    deep = cv * (0.19 / 0.21)  # the whole cloth inside
    sunk = cv.copy()
    sunk[dent] *= 0.12 / 0.21  # the same cap 7 cm deep
    frames = np.stack([shallow, deep, sunk])
    bodies = np.stack([bv, bv, bv])
    assert 0 < inside_body(shallow, bv, bf).mean() < 0.15
    changed = keep_outside(frames, cf, bodies, bf, max_fraction=0.15, max_depth=0.04)
    assert changed == 1
    assert inside_body(frames[0], bv, bf).mean() == 0
    np.testing.assert_array_equal(frames[1], deep)  # left as simulated: too much inside
    np.testing.assert_array_equal(frames[2], sunk)  # and too deep
