"""The generator: body -> motion -> cloth simulation -> rendering -> dataset shards.

One *sequence* (a body playing one chunk of one motion) is one shard: simulated with gravity from
the garment hanging on the body at rest (:meth:`Generator.rest_start`, once per body), recorded at
30 fps, each valid frame rendered from a front and a back camera. Shards are
planned deterministically from the config, so a job that dies is resumed by re-running the same
command (complete shards are kept), and the plan can be split over several processes or cluster
jobs (``jobs``/``job``), whose shards one manifest then lists.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np

from garmentnet.data.preprocess import crop_resize
from garmentnet.data.writer import DatasetWriter
from garmentnet.errors import UserError
from garmentnet.geometry.proximity import closest_vertices
from garmentnet.geometry.transforms import apply_transform as apply
from garmentnet.geometry.transforms import rigid_fit
from garmentnet.synth import motion as motion_lib
from garmentnet.synth.body import anny as body_lib
from garmentnet.synth.body.mesh import load_body_mesh
from garmentnet.synth.cloth.proxy import make_proxy
from garmentnet.synth.cloth.simulate import check_solver, cloth_params, simulate
from garmentnet.synth.garment.template import GarmentTemplate, load_template
from garmentnet.synth.motion.files import load_motions
from garmentnet.synth.options import GeneratorOptions
from garmentnet.synth.render import mitsuba as render_lib
from garmentnet.synth.render.appearance import sample_appearance, template_uv
from garmentnet.synth.render.draws import sample_light
from garmentnet.synth.render.turns import render_turn

log = logging.getLogger(__name__)
MIN_MASK_FRACTION = 0.02  # of the rendered frame: below this the garment is out of view
SKY_STREAM = 104729  # the seed stream of a body's sky turbidity, apart from the sequences' own


@dataclass(frozen=True)
class SequencePlan:
    """One unit of work: body ``body_id`` plays frames [start, stop) of motion ``motion_id``."""

    sequence: int
    body_id: int
    motion_id: int
    start: int
    stop: int

    @property
    def shard_id(self) -> str:
        return f"b{self.body_id:02d}_m{self.motion_id:02d}_f{self.start:05d}"


def rest_root(body: body_lib.Body, motion: motion_lib.Motion) -> np.ndarray:
    """rest-frame-from-root transform of ``body`` in its rest pose (first lead-in frame)."""
    seq = body.animate(_slice(motion, 0, 1), lead_in=1)
    placement = rigid_fit(body.rest_vertices.astype(np.float64), seq.vertices[0].astype(np.float64))
    return np.linalg.inv(placement) @ seq.root[0]


def _slice(motion: motion_lib.Motion, start: int, stop: int) -> motion_lib.Motion:
    from dataclasses import replace

    return replace(
        motion,
        rotations=motion.rotations[start:stop],
        root_translation=motion.root_translation[start:stop],
    )


def plan_sequences(
    num_bodies: int,
    motions: list,
    *,
    max_frames,
    chunk_frames,
    per_body: int | None = None,
    seed: int = 0,
) -> list[SequencePlan]:
    """The dataset's sequences, in a fixed order (a job takes every ``jobs``-th).

    ``per_body=None``: every motion on every body, its first ``max_frames`` frames cut into
    ``chunk_frames``-frame sequences. ``per_body=K``: body ``b`` plays K clips, taken in turn from
    a seeded shuffle of the motions so the clips spread evenly over the bodies, each from a
    seeded start frame (two bodies playing one clip see different parts of it): many short
    (body, clip window) sequences, each its own lead-in, none overlapping another of its body.
    """
    if num_bodies < 0 or (per_body is not None and per_body < 1):
        raise UserError(f"body.num_bodies={num_bodies}, motion.per_body={per_body}: "
                             "need bodies >= 0 and clips per body >= 1")  # fmt: skip
    rng = np.random.default_rng([int(seed), 7919])
    order = rng.permutation(len(motions)) if per_body is not None else None
    plans = []
    for b in range(num_bodies):
        if per_body is None:
            picks = [(m, 0) for m in range(len(motions))]
        else:
            picks = []
            for k in range(per_body):
                m = int(order[(b * per_body + k) % len(motions)])
                length = motions[m].num_frames if max_frames is None else max_frames
                spare = max(0, motions[m].num_frames - length)
                picks.append((m, int(rng.integers(spare + 1))))
        for m, first in picks:
            available = motions[m].num_frames - first
            total = available if max_frames is None else min(available, max_frames)
            chunk = chunk_frames or total
            for start in range(first, first + total, chunk):
                stop = min(first + total, start + chunk)
                if stop - start >= 2:
                    plans.append(SequencePlan(len(plans), b, m, start, stop))
    return plans


class _Bodies:
    """The dataset's bodies, each built on first use: a job of a split plan builds only the
    bodies its sequences play (an anny body takes seconds to build)."""

    def __init__(self, phenotypes: list, build, built: dict | None = None):
        self.phenotypes, self._build, self._built = list(phenotypes), build, dict(built or {})

    def __len__(self) -> int:
        return len(self.phenotypes)

    def __getitem__(self, i: int):
        if i not in self._built:
            self._built[i] = self._build(self.phenotypes[i])
        return self._built[i]


class Generator:
    """Holds what every sequence of one dataset shares: bodies, motions, the settled template.

    ``cfg``: the typed settings (:class:`~garmentnet.synth.options.GeneratorOptions`, made by
    :func:`garmentnet.tasks.generate.generate`), ``cfg.sim`` the garment's own simulation
    settings merged over ``conf/sim``."""

    def __init__(self, cfg: GeneratorOptions):
        self.cfg = cfg
        self.sim = cfg.sim
        # bad cloth settings fail here, before a body is built or a shard is written
        check_solver(self.sim.solver, self.sim.substeps, self.sim.iterations, cfg.motion.fps)
        self.cloth = cloth_params(cfg.garment.material, self.sim.contact, self.sim.gravity)
        gender = cfg.body.gender
        # the plan first: a size that plans no sequence fails before any body is built
        self.motions = load_motions(cfg.motion)
        num_bodies = 1 if cfg.body.mesh is not None else cfg.body.num_bodies
        self.plans = plan_sequences(
            num_bodies,
            self.motions,
            max_frames=cfg.motion.max_frames,
            chunk_frames=cfg.motion.chunk_frames,
            per_body=cfg.motion.per_body,
            seed=cfg.seed,
        )
        if not self.plans:
            raise UserError(
                f"size: plans 0 sequences ({num_bodies} bodies x {len(self.motions)} motions, "
                f"motion.max_frames={cfg.motion.max_frames}: a sequence needs >= 2 frames)"
            )
        self.reference_body = body_lib.make_body(body_lib.reference_phenotype(gender))
        self.template: GarmentTemplate = load_template(cfg.garment.template, self.reference_body)
        # the cloth is simulated on a coarse copy and the template carried on it (sim.cloth_vertices)
        target = self.sim.cloth_vertices
        self.proxy = (
            make_proxy(self.template.vertices, self.template.faces, int(target))
            if target is not None and int(target) < len(self.template.vertices)
            else None
        )
        # the garment's texture coordinates (render.randomize: textured garments)
        self.uv = template_uv(self.template.vertices) if cfg.render.randomize else None
        if cfg.body.mesh is not None:
            self.bodies = _Bodies(
                [None], lambda _: load_body_mesh(cfg.body.mesh, cfg.body.skeleton)
            )
        else:
            phenotypes = body_lib.sample_phenotypes(num_bodies, gender=gender, seed=cfg.seed)
            # body 0 is the reference body: built once
            first_is_ref = bool(phenotypes) and phenotypes[0] == body_lib.reference_phenotype(
                gender
            )
            built = {0: self.reference_body} if first_is_ref else None
            self.bodies = _Bodies(phenotypes, body_lib.make_body, built)
        self._rest_starts: dict[int, np.ndarray] = {}
        # the GfG reference: the template hanging on the reference body at rest (body 0 is the
        # reference body unless a user body replaces the sampled ones), in its root frame
        self.ref_root = rest_root(self.reference_body, self.motions[0])
        inv = np.linalg.inv(self.ref_root)
        hung = self.carry(self.rest_start(0)) if cfg.body.mesh is None else self.template.vertices
        self.dataset_template = {
            "vertices": apply(inv, hung.astype(np.float64)).astype(np.float32),
            "faces": self.template.faces,
            "body_vertices": apply(
                inv, self.reference_body.rest_vertices.astype(np.float64)
            ).astype(np.float32),
            "body_faces": self.reference_body.faces,
        }

    def writer(self, out_dir, config: dict) -> DatasetWriter:
        return DatasetWriter(
            out_dir,
            garment=self.cfg.garment.name,
            template=self.dataset_template,
            config=config,
            fps=self.cfg.motion.fps,
            extra={
                "motions": [m.name for m in self.motions],
                "bodies": [dict(p or {}) for p in self.bodies.phenotypes],
                "num_sequences": len(self.plans),
            },
        )

    def _simulate(self, body_id: int, frames: np.ndarray, start: np.ndarray, judge_from: int = 0):
        sim = self.sim
        return simulate(
            self.template,
            self.bodies[body_id].faces,
            frames,
            fps=self.cfg.motion.fps,
            substeps=sim.substeps,
            iterations=sim.iterations,
            solver=sim.solver,
            device=sim.device,
            max_inside_fraction=sim.max_inside_fraction,
            push_out=(sim.push_out_fraction, sim.push_out_depth),
            params=self.cloth,
            start=start,
            proxy=self.proxy,
            judge_from=judge_from,
        )

    def carry(self, simulated: np.ndarray) -> np.ndarray:
        """Template vertices (..., n, 3) from simulated cloth (the proxy's, or the template's)."""
        return simulated if self.proxy is None else self.proxy.carry(simulated)

    def rest_start(self, body_id: int) -> np.ndarray:
        """The simulated cloth ((k, 3) proxy or (n, 3) template vertices) hanging on body
        ``body_id`` in its rest pose (rest coordinates).

        The template, settled on the reference body without gravity, follows the body morphing
        from the reference shape into this one (``sim.morph_frames``) with gravity on, then hangs
        ``sim.settle_frames`` more. Gravity is along z and a sequence only yaws and moves the rest
        pose, so every sequence of the body starts from this one result, placed rigidly: the
        morph is simulated once per body, not once per sequence.
        """
        if body_id not in self._rest_starts:
            sim = self.sim
            ref = self.reference_body.rest_vertices.astype(np.float64)
            rest = self.bodies[body_id].rest_vertices.astype(np.float64)
            w = np.linspace(0.0, 1.0, sim.morph_frames + 1)[:, None, None]
            hold = np.repeat(rest[None], sim.settle_frames, axis=0)
            frames = np.concatenate([(1 - w) * ref + w * rest, hold]).astype(np.float32)
            cloth = self.template if self.proxy is None else self.proxy
            result = self._simulate(body_id, frames, cloth.vertices, judge_from=len(frames))
            simulated = result.vertices if result.sim_vertices is None else result.sim_vertices
            self._rest_starts[body_id] = simulated[-1]
        return self._rest_starts[body_id]

    def body_frames(self, plan: SequencePlan) -> tuple[np.ndarray, np.ndarray, int, np.ndarray]:
        """World body vertices for the sequence's simulation (lead-in + settle + motion), the
        garment's start positions, the index of the first recorded frame, and the world-from-root
        transforms ``(T, 4, 4)`` of the recorded frames."""
        sim = self.sim
        body = self.bodies[plan.body_id]
        motion = _slice(self.motions[plan.motion_id], plan.start, plan.stop)
        seq = body.animate(motion, lead_in=sim.lead_in_frames)
        # where the lead-in puts the rest pose in the world; the hanging garment follows it there
        placement = rigid_fit(
            body.rest_vertices.astype(np.float64), seq.vertices[0].astype(np.float64)
        )
        first = sim.lead_in_frames
        settle = np.repeat(seq.vertices[first : first + 1], sim.settle_frames, axis=0)
        frames = np.concatenate([seq.vertices[:first], settle, seq.vertices[first:]], axis=0)
        start = apply(placement, self.rest_start(plan.body_id).astype(np.float64))
        return (
            frames.astype(np.float32),
            start.astype(np.float32),
            first + sim.settle_frames,
            seq.root[first:],
        )

    def run_sequence(self, plan: SequencePlan, rng: np.random.Generator) -> tuple[dict, dict]:
        """Simulate and render one sequence; returns (arrays for the shard, meta)."""
        timings: dict[str, float] = {}
        t0 = time.perf_counter()
        self.rest_start(plan.body_id)  # simulated once per body; it counts as simulation
        t_rest = time.perf_counter() - t0
        t0 = time.perf_counter()
        frames, garment_start, record_from, roots = self.body_frames(plan)
        timings["body"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        result = self._simulate(plan.body_id, frames, garment_start, judge_from=record_from)
        timings["simulate"] = time.perf_counter() - t0 + t_rest
        with render_turn(self.cfg.render.exclusive) as timings["render_wait"]:
            t0 = time.perf_counter()
            samples, rejected = self._render_sequence(plan, result, frames, roots, record_from, rng)
            timings["render"] = time.perf_counter() - t0
        arrays = {k: np.stack([s[k] for s in samples]) for k in samples[0]} if samples else {}
        meta = {
            "timings": timings,
            "rejected": rejected,
            "plan": plan.__dict__,
            "num_frames_simulated": len(frames),
            "frames_pushed_out": int(result.pushed_out),
        }
        return arrays, meta

    def _render_sequence(self, plan, result, frames, roots, record_from, rng):
        """The samples of a simulated sequence's valid recorded frames, and the rejects' count
        by reason."""
        rejected: dict[str, int] = {}
        samples = []
        body_faces = self.bodies[plan.body_id].faces
        # one sky per body, the sun drawn per render: Mitsuba's sunsky emitter recomputes its sky
        # for every new turbidity (2.5-3 s on the 2-core CPU, against ~0.6 s for a render), and a
        # job plays its bodies' sequences one body after the other (tasks.generate._my_plans)
        sky_rng = np.random.default_rng([int(self.cfg.seed), plan.body_id, SKY_STREAM])
        turbidity = float(sample_light(sky_rng)[3])
        for i in range(record_from, len(frames)):
            t = i - record_from
            if not result.valid[i]:
                reason = (result.reasons[i] or "invalid").split(":")[0].strip()
                rejected[reason] = rejected.get(reason, 0) + 1
                continue
            # render.draws renders of one simulated frame (a camera, sun and colour draw each, as
            # the paper rendered under several lighting conditions): the simulation is the cost
            for _ in range(int(self.cfg.render.draws)):
                sample = self.render_frame(
                    result.vertices[i], frames[i], body_faces, roots[t], rng, turbidity
                )
                if sample is None:
                    rejected["garment_out_of_view"] = rejected.get("garment_out_of_view", 0) + 1
                    continue
                sample.update(sequence=plan.sequence, frame=plan.start + t,
                              body_id=plan.body_id, motion_id=plan.motion_id)  # fmt: skip
                samples.append(sample)
        return samples, rejected

    def render_frame(self, garment_w, body_w, body_faces, root, rng, turbidity=None) -> dict | None:
        r = self.cfg.render
        cam = self.cfg.garment.camera
        draw = render_lib.sample_draw(
            rng,
            root,
            yaw_deg=r.yaw_deg,
            pitch_deg=r.pitch_deg,
            distance=cam.distance,
            fov_deg=cam.fov_deg,
            target_offset=tuple(cam.target_offset),
            turbidity=turbidity,
        )
        cameras = draw["camera"]
        appearance = sample_appearance(rng, len(cameras), r.randomize)
        rgb, mask = render_lib.render_views(
            garment_w,
            self.template.faces,
            body_w,
            body_faces,
            cameras,
            draw["light"][0],
            draw["color"][0],
            resolution=r.resolution,
            spp=r.spp,
            variant=r.variant,
            seed=int(rng.integers(2**31)),
            uv=self.uv,
            appearance=appearance[0],
        )
        if (mask.reshape(len(mask), -1).mean(1) < MIN_MASK_FRACTION).any():
            return None
        crops = [
            crop_resize(rgb[v], mask[v], size=r.image_size, pad=r.pad) for v in range(len(rgb))
        ]
        inv = np.linalg.inv(root.astype(np.float64))
        garment = apply(inv, garment_w.astype(np.float64)).astype(np.float32)
        body = apply(inv, body_w.astype(np.float64)).astype(np.float32)
        closest, _ = closest_vertices(garment, body)
        return {
            "images": np.stack([c[0] for c in crops]),
            "masks": np.stack([c[1] for c in crops]),
            "garment": garment,
            "body_vertices": body,
            "body_closest": closest.astype(np.int32),
            **draw,
            "root": root.astype(np.float32),
            "appearance": appearance,
        }
