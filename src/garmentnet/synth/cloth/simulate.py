"""Newton cloth simulation of a garment on an animated body (dataset generator item 4).

The body is one triangle-mesh collider (``add_shape_mesh(body=-1)``) whose Warp mesh points are
rewritten every substep from the skinned body frames, linearly interpolated, with per-vertex
velocities set from the frame difference and the BVH refitted. Newton's per-particle soft contact
queries that Warp mesh live (closest point + sign + ``mesh_eval_velocity``), so a kinematic
deforming collider costs one refit per substep and no model rebuild. Per-bone rigid pieces were
not needed: the skinned mesh is the exact surface the paper's Eq. 5 test measures against.

Building a Newton model and colouring its graph is slow (seconds), so :class:`ClothSim` is built
once per (template, body topology) and reused across sequences via :meth:`ClothSim.run`.

Solver: VBD, in world coordinates, with gravity. It converges through substeps far more than
through iterations (support from the shoulders travels a few edge rings per iteration), so the
generator runs many substeps of one iteration; ``bench/bench_cloth_physics.py`` measures the
choice and ``tests/synth/test_physics.py`` checks the solver against free fall, a hanging strip,
friction on a slope and a drape.

Each simulated frame is judged by :func:`~garmentnet.synth.cloth.quality.frame_quality`
(non-finite, stretched or inside the body).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from garmentnet.geometry.mesh import unique_edges
from garmentnet.synth.cloth.params import (
    ClothParams,
    SimError,
    check_solver,
    cloth_params,
)
from garmentnet.synth.cloth.proxy import ClothProxy, keep_outside, proxy_params
from garmentnet.synth.cloth.quality import frame_quality

__all__ = [
    "ClothParams",
    "ClothSim",
    "SimError",
    "SimResult",
    "check_solver",
    "cloth_params",
    "default_device",
    "simulate",
]


@dataclass
class SimResult:
    """Simulated garment: ``vertices`` (T, n, 3) float32 world metres (the template's vertices,
    carried on the proxy when one was simulated); ``valid`` (T,) bool; ``reasons`` one ``None``
    or a one-line reason per frame; ``seconds`` timing per stage; ``sim_vertices`` the proxy's
    own frames, where the next simulation of the same cloth starts from."""

    vertices: np.ndarray
    valid: np.ndarray
    reasons: list[str | None]
    seconds: dict[str, float] = field(default_factory=dict)
    sim_vertices: np.ndarray | None = None  # (T, k, 3) the simulated proxy (None: no proxy)
    pushed_out: int = 0  # frames whose carried template was pushed out of the body


def default_device() -> str:
    """``cuda`` when Warp sees a GPU, else ``cpu``."""
    from garmentnet.synth.warp_init import init_warp

    wp = init_warp()

    return "cuda" if wp.get_cuda_device_count() > 0 else "cpu"


def _check_array(name: str, a: np.ndarray, shape: tuple) -> np.ndarray:
    a = np.asarray(a)
    if a.ndim != len(shape) or any(
        s is not None and s != d for s, d in zip(shape, a.shape, strict=True)
    ):
        raise SimError(f"{name}: expected shape {shape} (None = any), got {a.shape}")
    if np.issubdtype(a.dtype, np.floating) and not np.isfinite(a).all():
        raise SimError(f"{name}: contains NaN or inf")
    return a


class ClothSim:
    """One finalized Newton model: a garment (rest shape ``rest_vertices``) and a collider mesh.

    Args:
        rest_vertices: (n, 3) garment rest shape (defines edge lengths / bending angles).
        faces: (m, 3) garment triangles.
        body_vertices: (nb, 3) initial collider surface (the body's first pose; a plane or a
            sphere in the physics tests), or ``None`` for cloth with nothing to touch.
        body_faces: (mb, 3) collider triangles, outward winding (``None`` with no collider).
        solver: ``"vbd"`` (:data:`garmentnet.synth.cloth.params.SOLVERS`).
        substeps, iterations: per 30-fps frame / per substep.
        pinned: indices of garment vertices held where they start (zero mass).
    """

    def __init__(
        self,
        rest_vertices: np.ndarray,
        faces: np.ndarray,
        body_vertices: np.ndarray | None,
        body_faces: np.ndarray | None,
        *,
        fps: float = 30.0,
        substeps: int = 5,
        iterations: int = 5,
        solver: str = "vbd",
        device: str | None = None,
        params: ClothParams | None = None,
        pinned: np.ndarray | None = None,
    ):
        from garmentnet.synth.warp_init import init_warp

        wp = init_warp()
        import newton

        rest = _check_array("rest_vertices", rest_vertices, (None, 3)).astype(np.float32)
        faces = _check_array("faces", faces, (None, 3)).astype(np.int32)
        check_solver(solver, substeps, iterations, fps)
        self.p = params or ClothParams()
        self.n = len(rest)
        self.faces = faces
        self.fps, self.substeps, self.iterations, self.solver_name = (
            fps,
            substeps,
            iterations,
            solver,
        )
        self.device = device or default_device()
        t0 = time.perf_counter()
        with wp.ScopedDevice(self.device):
            b = newton.ModelBuilder(up_axis=newton.Axis.Z, gravity=(0.0, 0.0, 0.0))
            self._add_cloth(b, rest, faces, solver)
            for i in np.asarray([] if pinned is None else pinned, dtype=np.int64).reshape(-1):
                b.particle_mass[int(i)] = 0.0
            self.body_mesh = None
            if body_vertices is not None:
                bv = _check_array("body_vertices", body_vertices, (None, 3)).astype(np.float32)
                bf = _check_array("body_faces", body_faces, (None, 3)).astype(np.int32)
                self.body_mesh = newton.Mesh(bv, bf.reshape(-1), compute_inertia=False)
                # the body's own material: VBD averages it with soft_contact_* (ke, kd arithmetic, mu
                # geometric), and ShapeConfig's defaults (ke 2.5e3, kd 100, mu 1) would halve the
                # contact stiffness and add 50 N·s/m of normal damping that acts as extra friction
                cfg = newton.ModelBuilder.ShapeConfig(
                    ke=self.p.contact_ke, kd=self.p.contact_kd, mu=self.p.contact_mu, density=0.0
                )
                b.add_shape_mesh(body=-1, mesh=self.body_mesh, cfg=cfg)
            self.nb = 0 if body_vertices is None else len(body_vertices)
            if solver == "vbd":
                b.color(include_bending=True)
            self.model = m = b.finalize()
            m.soft_contact_ke, m.soft_contact_kd = self.p.contact_ke, self.p.contact_kd
            m.soft_contact_mu = self.p.contact_mu
            self.solver = self._make_solver(m, solver)
            self.pipeline = self.contacts = None
            if self.body_mesh is not None:
                # The mesh's precomputed local AABB culls contacts; the body moves far from its
                # first pose (arms raised, walking), so widen it once instead of per substep.
                big = wp.array(np.full((m.shape_count, 3), 10.0, np.float32), dtype=wp.vec3)
                m.shape_collision_aabb_lower.assign(wp.array(-big.numpy(), dtype=wp.vec3))
                m.shape_collision_aabb_upper.assign(big)
                self.pipeline = newton.CollisionPipeline(m, soft_contact_gap=self.p.contact_gap)
                self.contacts = self.pipeline.contacts()
            self.state0, self.state1 = m.state(), m.state()
            self.control = m.control()
        self.build_seconds = time.perf_counter() - t0

    def _add_cloth(self, b, rest: np.ndarray, faces: np.ndarray, solver: str) -> None:
        import warp as wp

        p = self.p
        b.add_cloth_mesh(
            pos=wp.vec3(0.0, 0.0, 0.0),
            rot=wp.quat_identity(),
            vel=wp.vec3(0.0, 0.0, 0.0),
            vertices=[wp.vec3(*v) for v in rest],
            indices=faces.reshape(-1).tolist(),
            density=p.density,
            scale=1.0,
            particle_radius=p.particle_radius,
            tri_ke=p.tri_ke,
            tri_ka=p.tri_ka,
            tri_kd=p.tri_kd,
            edge_ke=p.edge_ke,
            edge_kd=p.edge_kd,
        )

    def _make_solver(self, m, solver: str):
        import newton

        return newton.solvers.SolverVBD(m, iterations=self.iterations)

    def run(
        self,
        start: np.ndarray,
        body_frames: np.ndarray | None = None,
        *,
        gravity_scale: np.ndarray | None = None,
        frames: int | None = None,
    ) -> tuple[np.ndarray, float]:
        """Simulate from garment positions ``start`` (n, 3) through ``body_frames`` (T, nb, 3).

        Frame 0 is the body the cloth starts on; output frame t is the cloth after advancing the
        body from frame t-1 to t (frame 0 is ``start`` itself). With no collider, pass
        ``frames=T`` instead. ``gravity_scale`` (T,) optionally scales gravity while advancing
        into frame t (the template settle grows the body without gravity). Returns
        ((T, n, 3) float32, s/frame).
        """
        import warp as wp

        start = _check_array("start", start, (self.n, 3)).astype(np.float32)
        if self.body_mesh is not None:
            body_frames = _check_array("body_frames", body_frames, (None, self.nb, 3))
            body_frames = body_frames.astype(np.float32)
            frames = len(body_frames)
        if frames is None or frames < 1:
            raise SimError("run: give body_frames (with a collider) or frames >= 1")
        if gravity_scale is not None:
            gravity_scale = _check_array("gravity_scale", gravity_scale, (frames,))
        gravity = np.asarray(self.p.gravity)
        current_g = None
        dt = 1.0 / self.fps / self.substeps
        out = np.empty((frames, self.n, 3), np.float32)
        out[0] = start
        with wp.ScopedDevice(self.device):
            self.state0.particle_q.assign(start)
            self.state0.particle_qd.zero_()
            if self.body_mesh is not None:
                self._set_body(body_frames[0], np.zeros_like(body_frames[0]))
            t0 = time.perf_counter()
            for t in range(1, frames):
                g = 1.0 if gravity_scale is None else float(gravity_scale[t])
                if g != current_g:
                    self.model.set_gravity(tuple(float(x) for x in gravity * g))
                    current_g = g
                if self.body_mesh is not None:
                    prev, cur = body_frames[t - 1], body_frames[t]
                    vel = (cur - prev) * self.fps
                for k in range(1, self.substeps + 1):
                    if self.body_mesh is not None:
                        a = k / self.substeps
                        self._set_body((1 - a) * prev + a * cur, vel)
                        self.pipeline.collide(self.state0, self.contacts)
                    self.state0.clear_forces()
                    self.solver.step(self.state0, self.state1, self.control, self.contacts, dt)
                    self.state0, self.state1 = self.state1, self.state0
                out[t] = self.state0.particle_q.numpy()
            per_frame = (time.perf_counter() - t0) / max(frames - 1, 1)
        return out, per_frame

    def _set_body(self, points: np.ndarray, velocities: np.ndarray) -> None:
        wmesh = self.body_mesh.mesh
        wmesh.points.assign(points)
        wmesh.velocities.assign(velocities)
        wmesh.refit()


_SIM_CACHE: dict[tuple, ClothSim] = {}


def _cached_sim(tv, tf, body0, body_faces, **kw) -> ClothSim:
    """The :class:`ClothSim` for this rest shape, body topology and settings, built once: the
    model depends on the rest shape only, so every sequence of a dataset reuses it."""
    key = (
        tv.tobytes().__hash__(),
        tf.tobytes().__hash__(),
        np.asarray(body_faces).tobytes().__hash__(),
        body0.shape[0],
        *sorted(kw.items(), key=lambda item: item[0]),
    )
    sim = _SIM_CACHE.get(key)
    if sim is None:
        sim = ClothSim(tv, tf, body0, body_faces, **kw)
        _SIM_CACHE.clear()  # one model at a time: they hold device memory
        _SIM_CACHE[key] = sim
    return sim


def _judge(verts, sim_verts, tf, sv, sf, frames, body_faces, judge_from, max_inside, max_stretch):
    """One reason (or None) per frame; frames before ``judge_from`` are not judged."""
    # stretch is judged on the mesh the solver integrated (a proxy's carried template adds its
    # offsets' turns to its short collar edges), what is inside the body on the template itself
    edges = unique_edges(sf)
    rest = np.linalg.norm(sv[edges[:, 0]] - sv[edges[:, 1]], axis=1)
    limits = dict(max_inside_fraction=max_inside, max_mean_stretch=max_stretch[0],
                  max_edge_stretch=max_stretch[1])  # fmt: skip
    return [None] * judge_from + [
        frame_quality(
            verts[t], tf, rest, edges, frames[t], body_faces, stretched=sim_verts[t], **limits
        )  # fmt: skip
        for t in range(judge_from, len(frames))
    ]


def simulate(
    template,
    body_faces: np.ndarray,
    body_frames: np.ndarray,
    *,
    fps: float = 30.0,
    substeps: int = 5,
    iterations: int = 5,
    solver: str = "vbd",
    device: str | None = None,
    max_inside_fraction: float = 0.01,
    push_out: tuple[float, float] = (0.15, 0.04),
    max_stretch: tuple[float, float] = (1.1, 2.0),
    params: ClothParams | None = None,
    start: np.ndarray | None = None,
    proxy: ClothProxy | None = None,
    judge_from: int = 0,
) -> SimResult:
    """Simulate ``template`` (a GarmentTemplate, settled on the rest body) through ``body_frames``.

    Args:
        template: has ``vertices`` (n, 3) — the rest shape — and ``faces`` (m, 3).
        start: (n, 3) where the cloth starts, a rigid motion of the rest shape placed on
            ``body_frames[0]`` (default: the rest shape itself). The Newton model depends on the
            rest shape only, so sequences that place the same template differently share one.
        body_faces: (mb, 3) body triangles.
        body_frames: (T, nb, 3) skinned body per 30-fps frame; frame 0 must be the body the
            template was settled on (the caller's lead-in starts at rest).
        push_out: (fraction, depth m): proxy frames this little inside are pushed out (keep_outside).
        max_stretch: (mean, max) edge-length ratio to the template beyond which a frame is bad.
        params: material, contact and gravity (:class:`ClothParams`; defaults: woven cotton).
        proxy: simulate this coarse copy of the template instead and carry the template's
            vertices on it (:mod:`garmentnet.synth.cloth.proxy`); ``start`` is then (k, 3) proxy
            positions, and frames are judged on the carried template.
        judge_from: the first frame to check (and push out of the body); earlier ones, a lead-in
            nobody records, are returned as simulated with ``valid`` True and no reason.

    The cloth is simulated in world coordinates with gravity: the body carries it by contact
    and friction alone, so a jump lifts it and lets it fall back (no body-following frame and
    no fictitious forces to add).

    Returns:
        :class:`SimResult`; bad frames are flagged in ``valid``/``reasons``, never raised.
    """
    tv = _check_array("template.vertices", template.vertices, (None, 3))
    tf = _check_array("template.faces", template.faces, (None, 3))
    frames = _check_array("body_frames", body_frames, (None, None, 3))
    if proxy is not None and proxy.num_template_vertices != len(tv):
        raise SimError(
            f"proxy: embeds {proxy.num_template_vertices} vertices, the template has {len(tv)}"
        )
    sv, sf = (tv, tf) if proxy is None else (proxy.vertices, proxy.faces)
    if proxy is not None:
        params = proxy_params(params, len(tv), len(sv))
    if start is not None:
        start = _check_array("start", start, sv.shape)
    if len(frames) < 2:
        raise SimError(f"body_frames: need at least 2 frames, got {len(frames)}")
    t0 = time.perf_counter()
    sim = _cached_sim(sv, sf, frames[0], body_faces, fps=fps, substeps=substeps,
                      iterations=iterations, solver=solver, device=device, params=params)  # fmt: skip
    t1 = time.perf_counter()
    sim_verts, per_frame = sim.run(start if start is not None else sv, frames)
    verts = sim_verts if proxy is None else proxy.carry(sim_verts)
    pushed = 0
    if proxy is not None:
        pushed = keep_outside(verts[judge_from:], tf, frames[judge_from:], body_faces, *push_out)
    t2 = time.perf_counter()
    reasons = _judge(verts, sim_verts, tf, sv, sf, frames, body_faces, judge_from,
                     max_inside_fraction, max_stretch)  # fmt: skip
    seconds = {
        "build": t1 - t0,
        "simulate": t2 - t1,
        "per_frame": per_frame,
        "check": time.perf_counter() - t2,
    }
    valid = np.array([r is None for r in reasons])
    return SimResult(
        verts, valid, reasons, seconds, None if proxy is None else sim_verts, pushed_out=pushed
    )
