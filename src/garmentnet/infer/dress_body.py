"""Dress a chosen body with a GfB prediction (DeepGarment's garment-from-body use, Sec. 4.6).

A GfB network predicts each garment vertex as an offset from *its closest body vertex* of the
frame (``garment = body[closest] + offset``; :mod:`garmentnet.data.representation`). At inference
the closest vertex is unknown — it depends on the garment being reconstructed — so
:func:`gfb_vertices` finds it from a first estimate and iterates once:

1. ``closest₀`` = the template-based correspondence: the *reference* body's vertex closest to each
   template vertex (the template is the garment dressed on that body). Every anny body shares
   the reference's topology, so this index carries over to any shape and pose (a geometric search
   on the target body instead would snap posed sleeves onto the torso);
2. ``garment₀ = body[closest₀] + offset``;
3. ``closest₁`` = the body vertex closest to ``garment₀``; ``garment = body[closest₁] + offset``.

Measured with the ground-truth offsets of generated datasets (T-shirt 30 frames / dress 18
frames, walking): step 1 alone gives the true closest vertex for 90 % / 88 % of the garment
vertices (14.2 / 11.0 mm mean error; the rest are vertices whose closest body vertex switched
limbs, e.g. under the arms), and one re-search (step 3) 90 % / 89 % at 16.4 / 12.5 mm — a
geometric start (the target body's vertex closest to each template vertex) only 76 % at 17 /
13.5 mm. ``iterations`` (``body.closest_iterations``) chooses how many re-searches are run.

Then :func:`garmentnet.geometry.interpenetration.resolve` (Alg. 1) pushes out what is inside.

The body (:func:`load_body`) is an anny body from phenotype values (missing values: the garment's
reference adult — male for the T-shirt, female for the dress), in its rest pose or a frame of a
motion (built-in name or a .bvh/.asf file), or a user mesh of anny's topology (OBJ, metres, z up).
Everything is computed in the dataset's frame (the body's root joint at the origin, facing −y,
z up): an anny body is moved there exactly (``inv(root) @ v``), a user mesh by a rigid fit of its
pelvis vertices onto the reference body's; results go back to the mesh's own frame on export
(:attr:`TargetBody.to_output`), so the garment overlays the user's mesh.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from garmentnet.errors import UserError
from garmentnet.geometry.transforms import apply_transform, rigid_fit

__all__ = [
    "PHENOTYPE_KEYS",
    "TargetBody",
    "body_requested",
    "gfb_vertices",
    "load_body",
    "reference_body",
    "reference_gender",
]

PHENOTYPE_KEYS = ("gender", "age", "muscle", "weight", "height", "proportions")
_REFERENCE_GENDER = {"dress": "female"}  # conf/garment/*.yaml: the body each template is fitted on
_PELVIS_BONES = ("Hips", "LHipJoint", "RHipJoint", "LowerBack")  # rigid with the root joint


def reference_gender(garment: str) -> str:
    """The reference body's gender a garment's template was fitted on (dress: female, else male)."""
    return _REFERENCE_GENDER.get(str(garment), "male")


@dataclasses.dataclass
class TargetBody:
    """Body frames in the dataset's root frame: ``vertices (T, nb, 3)`` float64, ``faces (mb, 3)``;
    ``to_output (4, 4)`` maps that frame to the frame outputs are written in; ``source`` says
    what it is (for the JSON)."""

    vertices: np.ndarray
    faces: np.ndarray
    to_output: np.ndarray
    source: dict
    reference_vertices: np.ndarray | None = None  # the template's body (root frame), same topology
    iterations: int = 1  # GfB closest-vertex re-searches after the first estimate
    _trees: dict = dataclasses.field(default_factory=dict, repr=False)

    @property
    def num_frames(self) -> int:
        return int(self.vertices.shape[0])

    def frame(self, t: int) -> np.ndarray:
        return self.vertices[min(t, self.num_frames - 1)]

    def tree(self, t: int) -> cKDTree:
        """KD-tree of frame t's vertices (built once per frame)."""
        t = min(t, self.num_frames - 1)
        if t not in self._trees:
            self._trees[t] = cKDTree(self.vertices[t])
        return self._trees[t]

    def template_closest(self, t: int, template: np.ndarray) -> np.ndarray:
        """The GfB first estimate of each template vertex's body vertex (cached): the reference
        body's closest vertex (the same for every frame), or without a reference body frame t's
        closest vertex to the template."""
        if self.reference_vertices is not None:
            if "reference" not in self._trees:
                tree = cKDTree(np.asarray(self.reference_vertices, np.float64))
                self._trees["reference"] = tree.query(np.asarray(template, np.float64), k=1)[1]
            return self._trees["reference"]
        t = min(t, self.num_frames - 1)
        key = ("template", t)
        if key not in self._trees:
            self._trees[key] = self.tree(t).query(np.asarray(template, np.float64), k=1)[1]
        return self._trees[key]

    def template_blend(self, t: int, template: np.ndarray):
        """``gfb_blend``'s anchor weights ``(n, nb)`` (cached): from the reference body (the same
        for every frame, as in training), or without one from frame t's body."""
        from garmentnet.data.representation import blend_weights

        key = (
            "blend"
            if self.reference_vertices is not None
            else ("blend", min(t, self.num_frames - 1))
        )
        if key not in self._trees:
            ref = self.reference_vertices if self.reference_vertices is not None else self.frame(t)
            self._trees[key] = blend_weights(template, ref)
        return self._trees[key]

    def prepare(self, template: np.ndarray, representation: str = "gfb") -> TargetBody:
        """Build every frame's KD-tree and template correspondence (or anchor blend) now, outside
        the timed mesh assembly: they depend on the body, not on the photo."""
        for t in range(self.num_frames):
            if representation == "gfb_blend":
                self.template_blend(t, template)
            else:
                self.template_closest(t, template)
        return self

    def output(self, points: np.ndarray) -> np.ndarray:
        """Points (…, 3) from the root frame into the output frame."""
        m = self.to_output
        if np.allclose(m, np.eye(4)):
            return points
        return points @ m[:3, :3].T + m[:3, 3]


def body_requested(body_spec) -> bool:
    """True when the user asked for a body (a phenotype value, a mesh or a motion)."""
    if body_spec is None:
        return False
    return any(body_spec.get(k) is not None for k in (*PHENOTYPE_KEYS, "mesh", "motion"))


def gfb_vertices(
    offsets: np.ndarray,
    template: np.ndarray,
    body: np.ndarray,
    tree: cKDTree | None = None,
    *,
    iterations: int = 1,
    closest0: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """GfB decoding on a body: ``offsets (n, 3)``, ``template (n, 3)``, ``body (nb, 3)`` (same
    frame) -> (garment vertices (n, 3) float64, closest body vertex per garment vertex (n,)).

    The closest vertex starts from the template (``closest0``, when already known) and is
    re-found ``iterations`` times from the current estimate (see the module docstring)."""
    from garmentnet.data.representation import anchors, from_offsets

    tree = cKDTree(body) if tree is None else tree
    offsets = np.asarray(offsets, np.float64)
    idx = closest0 if closest0 is not None else tree.query(np.asarray(template, np.float64), k=1)[1]
    garment = from_offsets(offsets, anchors("gfb", body_vertices=body, body_closest=idx))
    for _ in range(int(iterations)):
        _, idx = tree.query(garment, k=1)
        garment = from_offsets(offsets, anchors("gfb", body_vertices=body, body_closest=idx))
    return garment, idx.astype(np.int64)


def _phenotype(body_spec, garment: str) -> dict:
    from garmentnet.synth.body.anny import reference_phenotype

    gender = body_spec.get("gender")
    if isinstance(gender, str) and gender not in ("male", "female"):
        raise UserError(f"body.gender={gender!r}: use male, female or a number in [0, 1]")
    phen = reference_phenotype(reference_gender(garment) if gender is None else gender)
    for key in PHENOTYPE_KEYS[1:]:
        value = body_spec.get(key)
        if value is None:
            continue
        if isinstance(value, bool) or not isinstance(value, int | float) or not 0 <= value <= 1:
            raise UserError(f"body.{key}={value!r}: must be a number in [0, 1]")
        phen[key] = float(value)
    return phen


def _motion(spec: str, fps: float):
    from garmentnet.synth.motion.files import motion_from_spec

    return motion_from_spec(spec, fps, what="body.motion")


def reference_body(garment: str) -> np.ndarray:
    """The template's body: the garment's reference adult at rest, in the root frame (nb, 3)
    (exactly the dataset's ``template.npz`` ``body_vertices``)."""
    from garmentnet.synth.body.anny import make_body, reference_phenotype

    ref = make_body(reference_phenotype(reference_gender(garment)))
    return ref.rest_vertices.astype(np.float64) - ref.rest_root


def _anny_body(body_spec, garment: str, num_frames: int, fps: float):
    from garmentnet.synth.body.anny import make_body

    phen = _phenotype(body_spec, garment)
    body = make_body(phen)
    source = {"kind": "anny", "phenotype": phen, "pose": "rest"}
    if body_spec.get("motion") is None:
        verts = (body.rest_vertices.astype(np.float64) - body.rest_root)[None]
        return verts, body.faces.astype(np.int64), source
    frame = body_spec.get("frame", 0) or 0
    if not isinstance(frame, int) or frame < 0:
        raise UserError(f"body.frame={frame!r}: must be a non-negative integer")
    motion = _motion(str(body_spec.get("motion")), fps)
    if frame >= motion.num_frames:
        raise UserError(
            f"body.frame={frame}: motion {motion.name!r} has {motion.num_frames} frames"
        )
    stop = min(motion.num_frames, frame + max(1, num_frames))
    seq = body.animate(motion.clip(frame, stop))
    verts = apply_transform(
        np.linalg.inv(seq.root.astype(np.float64)), seq.vertices.astype(np.float64)
    )
    source.update(pose=f"{motion.name} frames {frame}..{stop - 1}")
    return verts, body.faces.astype(np.int64), source


def _mesh_body(path: Path, garment: str):
    import trimesh

    from garmentnet.synth.body.anny import NUM_ANNY_VERTICES, make_body, reference_phenotype

    if not path.is_file():
        raise UserError(f"body.mesh={path}: no such file")
    try:
        mesh = trimesh.load(path, process=False, force="mesh")
        verts = np.asarray(mesh.vertices, np.float64)
        faces = np.asarray(mesh.faces, np.int64)
    except Exception as e:  # trimesh raises many types for unreadable files
        raise UserError(f"body.mesh={path}: not a readable mesh ({type(e).__name__})") from None
    if len(verts) != NUM_ANNY_VERTICES:
        raise UserError(
            f"body.mesh={path}: {len(verts)} vertices, but anny's topology has {NUM_ANNY_VERTICES}"
            " (export the mesh without merging or reordering vertices)"
        )
    if not np.isfinite(verts).all() or len(faces) == 0:
        raise UserError(f"body.mesh={path}: non-finite vertices or no faces")
    height = float(np.ptp(verts[:, 2]))
    if not 0.4 <= height <= 3.0:
        raise UserError(f"body.mesh={path}: {height:.3g} units tall along z; expected metres, z up")
    ref = make_body(reference_phenotype(reference_gender(garment)))
    main = ref.skin_indices[np.arange(ref.num_vertices), ref.skin_weights.argmax(1)]
    pelvis = np.flatnonzero(np.isin(main, [ref.bone_names.index(b) for b in _PELVIS_BONES]))
    ref_root = ref.rest_vertices.astype(np.float64) - ref.rest_root
    to_root = rigid_fit(verts[pelvis], ref_root[pelvis])
    source = {"kind": "mesh", "path": str(path), "pose": "as in the mesh"}
    return apply_transform(to_root, verts)[None], faces, np.linalg.inv(to_root), source, ref_root


def load_body(body_spec, *, garment: str, num_frames: int = 1, fps: float = 30.0) -> TargetBody:
    """The body to dress from the ``body`` config (see the module docstring).

    ``num_frames`` > 1 with ``body.motion`` gives one body per video frame (consecutive motion
    frames from ``body.frame``); otherwise one body for every frame."""
    if body_spec.get("mesh") is not None:
        if body_spec.get("motion") is not None or any(
            body_spec.get(k) is not None for k in PHENOTYPE_KEYS
        ):
            raise UserError(
                "body.mesh is a finished body: it takes no phenotype values nor body.motion"
            )
        verts, faces, to_output, source, ref = _mesh_body(
            Path(str(body_spec.get("mesh"))).expanduser(), garment
        )
    else:
        verts, faces, source = _anny_body(body_spec, garment, num_frames, fps)
        to_output, ref = np.eye(4), reference_body(garment)
    iterations = body_spec.get("closest_iterations", 0)  # conf/predict.yaml's default
    if isinstance(iterations, bool) or not isinstance(iterations, int) or iterations < 0:
        raise UserError(f"body.closest_iterations={iterations!r}: a non-negative integer")
    return TargetBody(
        verts, faces, to_output, source, reference_vertices=ref, iterations=iterations
    )
