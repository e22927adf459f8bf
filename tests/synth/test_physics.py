"""The cloth solver against physics: free fall, a hanging strip, friction on a slope, a drape.

Real Newton VBD runs of :class:`ClothSim` on small meshes, with the settings the generator uses
(many substeps of one iteration; ``conf/sim/vbd.yaml``), so what the dataset's cloth does is what
these tests check.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from garmentnet.synth.simulate import ClothParams, ClothSim, SimError, unique_edges

G = 9.81
FPS = 30.0


def grid(nx: int, ny: int, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """A flat (nx+1) x (ny+1) vertex grid in the z = 0 plane: (V, 3) vertices, (F, 3) faces."""
    x, y = np.meshgrid(np.arange(nx + 1) * spacing, np.arange(ny + 1) * spacing, indexing="ij")
    v = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)
    i = np.arange(nx)[:, None] * (ny + 1) + np.arange(ny)[None, :]
    a, b, c, d = i, i + ny + 1, i + ny + 2, i + 1
    faces = np.concatenate([np.stack([a, b, c], -1), np.stack([a, c, d], -1)]).reshape(-1, 3)
    return v, faces


def sim(v, f, collider=None, *, substeps=40, iterations=1, pinned=None, **params) -> ClothSim:
    cv, cf = collider if collider is not None else (None, None)
    return ClothSim(
        v, f, cv, cf, substeps=substeps, iterations=iterations, device="cpu",
        params=ClothParams(**params), pinned=pinned,
    )  # fmt: skip


def test_free_fall_accelerates_at_g():
    v, f = grid(8, 8, 0.05)
    out, _ = sim(v, f).run(v, frames=31)  # 1 s
    drop = v[:, 2].mean() - out[:, :, 2].mean(axis=1)
    t = np.arange(31) / FPS
    assert drop[-1] == pytest.approx(0.5 * G, rel=0.03)
    # and it is uniform acceleration, not a terminal velocity: a quadratic fit gives g
    accel = 2 * np.polyfit(t, drop, 2)[0]
    assert accel == pytest.approx(G, rel=0.03)
    assert np.ptp(out[-1, :, 2]) < 1e-3  # the patch falls flat, as one piece


@pytest.mark.slow
def test_hanging_strip_stretches_as_its_elastic_law_predicts():
    # a 0.1 x 0.5 m strip pinned along its top edge; Poisson ratio 0 (tri_ka = 0) so the pinned
    # edge does not constrain lateral contraction, and E = 2 mu in uniaxial tension
    width, length, h = 0.1, 0.5, 0.02
    v, f = grid(int(width / h), int(length / h), h)
    v = np.stack([v[:, 0], np.zeros(len(v)), -v[:, 1]], axis=1)  # hangs in the x-z plane
    rho, mu = 0.2, 5.0
    params = dict(density=rho, tri_ke=mu, tri_ka=0.0, tri_kd=0.02, edge_ke=1e-6, edge_kd=0.0)
    assert ClothParams(**params).youngs_modulus() == pytest.approx(2 * mu)
    top = np.flatnonzero(v[:, 2] == 0.0)
    # 20 x 10: a converged solve. The generator's 40 x 1 leaves this soft strip 2.6x too long
    # (each step starts from the inertial guess and one sweep does not undo all of g dt^2), a
    # bias that stays small only for stiff cloth: bench/bench_cloth_physics.py measures both.
    out, _ = sim(v, f, substeps=20, iterations=10, pinned=top, **params).run(v, frames=150)
    k = 2 * mu
    rows = np.round(-v[:, 2] / h).astype(int)
    z = np.array([out[-1][rows == r, 2].mean() for r in range(rows.max() + 1)])
    strain = -np.diff(z) / h - 1  # per row interval, top first
    s = (np.arange(len(strain)) + 0.5) * h  # interval midpoints below the pin
    predicted = rho * G * (length - s) / k  # tension = weight of the strip below
    assert rho * G * length / k == pytest.approx(0.098, abs=0.01)  # soft: ~10 % at the top
    assert strain[0] == pytest.approx(predicted[0], rel=0.25)
    assert strain.mean() == pytest.approx(rho * G * length / (2 * k), rel=0.25)
    assert np.corrcoef(strain, predicted)[0, 1] > 0.95  # linear in the weight below
    speed = np.linalg.norm(np.diff(out, axis=0), axis=2) * FPS
    kinetic = (speed**2).mean(axis=1)
    assert kinetic[-30:].max() < 1e-2 * kinetic[:30].max()  # it comes to rest (damped)


def plane(angle_deg: float, size: float = 3.0) -> tuple[np.ndarray, np.ndarray]:
    """A square plane through the origin tilted about the x axis (falls towards -y)."""
    a = np.radians(angle_deg)
    u = np.array([1.0, 0.0, 0.0])
    w = np.array([0.0, np.cos(a), np.sin(a)])  # up the slope
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * size / 2
    verts = np.array([cu * u + cw * w for cu, cw in corners])
    return verts, np.array([[0, 1, 2], [0, 2, 3]])  # u x w: the slope's upward normal


@pytest.mark.slow
@pytest.mark.parametrize("angle", [15.0, 40.0])
def test_friction_sticks_below_the_friction_angle_and_slides_above(angle):
    mu = 0.5  # friction angle atan(0.5) = 26.6 deg
    collider = plane(angle)
    a = np.radians(angle)
    # the T-shirt's vertex mass (26 mg: 0.16 kg/m² on a 1.27 cm grid) and the generator's contact
    v, f = grid(14, 14, 0.0127)
    v -= v.mean(axis=0)
    # lay the patch on the slope, 8 mm (the contact offset) above it
    rot = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    normal = rot @ np.array([0.0, 0.0, 1.0])
    v = v @ rot.T + normal * ClothParams().particle_radius
    out, _ = sim(v, f, collider, contact_mu=mu, density=0.16).run(
        v, np.repeat(collider[0][None], 31, 0)
    )
    down = np.array([0.0, -np.cos(a), -np.sin(a)])  # down the slope
    travel = (out[-1] - out[0]).mean(axis=0) @ down
    if np.tan(a) < mu:
        assert abs(travel) < 0.02, f"{angle} deg: slid {travel:.3f} m with tan < mu"
    else:
        expected = 0.5 * G * (np.sin(a) - mu * np.cos(a))  # over 1 s
        assert travel == pytest.approx(expected, rel=0.25)
    assert np.linalg.norm(out[-1] - out[0], axis=1).std() < 0.01  # it moved as one piece


@pytest.mark.slow
def test_drape_over_a_sphere_settles_outside_it_unstretched():
    radius = 0.15
    ball = trimesh.creation.icosphere(subdivisions=3, radius=radius)
    v, f = grid(20, 20, 0.025)  # 0.5 m square
    v -= v.mean(axis=0)
    v[:, 2] = radius + 0.02
    knit = dict(density=0.16, tri_ke=3e3, tri_ka=3e3)  # conf/garment/material/cotton_jersey
    out, _ = sim(v, f, (ball.vertices, ball.faces), **knit).run(
        v,
        np.repeat(np.asarray(ball.vertices)[None], 76, 0),  # 2.5 s
    )
    final = out[-1]
    assert np.linalg.norm(final, axis=1).min() > radius  # no vertex inside the sphere
    assert final[:, 2].min() < -0.05  # it draped: the corners hang below the equator
    e = unique_edges(f)
    ratio = np.linalg.norm(np.subtract(*final[e.T]), axis=1) / np.linalg.norm(
        np.subtract(*v[e.T]), axis=1
    )
    assert ratio.mean() < 1.03
    speed = np.linalg.norm(out[-1] - out[-2], axis=1).max() * FPS
    assert speed < 0.05  # settled


@pytest.mark.parametrize(
    "params, match",
    [
        (dict(density=0.0), "density"),
        (dict(tri_ke=-1.0), "tri_ke"),
        (dict(contact_mu=float("nan")), "contact_mu"),
        (dict(gravity=(0.0, float("nan"), -9.81)), "gravity"),
        (dict(gravity=(0.0, -9.81)), "gravity"),
    ],
)
def test_bad_cloth_parameters_are_one_clear_line(params, match):
    with pytest.raises(SimError, match=match) as err:
        ClothParams(**params)
    assert "\n" not in str(err.value)


def test_unknown_solver_is_refused():
    v, f = grid(1, 1, 0.1)
    with pytest.raises(SimError, match="sim.solver='xpbd'"):
        ClothSim(v, f, None, None, solver="xpbd", device="cpu")
