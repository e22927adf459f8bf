"""Fit a garment mesh onto a body's rest pose: align, then settle on a growing body (``garment.py``).

1. **Align** (:func:`align_to_body`, tops with a neck, a hem and two sleeves such as the T-shirt;
   anything else is taken as already placed on the body):
   a scale and a translation put the garment's shoulders on the body's shoulders, centred on the
   torso, with the scale chosen so every horizontal slice of the garment's torso is a few per cent
   longer (convex-hull perimeter) than the body slice it wraps (width and depth may scale a little
   more than height, the asset being flatter than a body); then each sleeve is
   rotated about the body's shoulder joint onto the arm direction measured from the rest skeleton
   (``LeftArm -> LeftForeArm``), with weights that blend smoothly from the torso across the armpit.
2. **Settle** (:func:`settle`): the aligned garment is both the cloth's rest shape and its start.
   The collider starts as a *shrunken* body (:func:`shrink_body`: each vertex pulled toward its
   skinning bones' segments, so the garment starts outside it) and grows back to the full body
   over ``grow_frames``, then holds; the cloth is pushed out continuously by contact and relaxes
   toward its own edge lengths, so there is no rest shape inside the body pulling cloth through it.
   Gravity is off by default (see :func:`settle` for the measured reason). A final :func:`push_out` moves the few vertices still inside by at most a few millimetres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components
from scipy.sparse.linalg import factorized
from scipy.spatial import ConvexHull, cKDTree

from garmentnet.geometry.proximity import body_vertex_normals

__all__ = [
    "FitReport",
    "SkinnedBody",
    "align_to_body",
    "boundary_loops",
    "fit_to_body",
    "grow_frames",
    "push_out",
    "settle",
    "shrink_body",
]

_TORSO_BONES = (
    "Hips",
    "LHipJoint",
    "RHipJoint",
    "LowerBack",
    "Spine",
    "Spine1",
    "Neck",
    "Neck1",
    "LeftShoulder",
    "RightShoulder",
    "LeftUpLeg",
    "RightUpLeg",
)


@dataclass(frozen=True)
class SkinnedBody:
    """What fitting needs of a body: rest surface, skeleton and skinning (see ``synth.body.Body``)."""

    vertices: np.ndarray  # (nb, 3) float64
    faces: np.ndarray  # (mb, 3) int64
    joints: np.ndarray  # (J, 3) rest joint positions
    bone_names: tuple
    parents: tuple
    skin_indices: np.ndarray  # (nb, K)
    skin_weights: np.ndarray  # (nb, K)

    @classmethod
    def from_body(cls, body) -> SkinnedBody:
        return cls(
            np.asarray(body.rest_vertices, np.float64),
            np.asarray(body.faces, np.int64),
            np.asarray(body.rest_joints, np.float64),
            tuple(body.bone_names),
            tuple(body.parents),
            np.asarray(body.skin_indices),
            np.asarray(body.skin_weights, np.float64),
        )

    def joint(self, name: str) -> np.ndarray:
        return self.joints[self.bone_names.index(name)]

    def dominant_bone(self) -> np.ndarray:
        return self.skin_indices[np.arange(len(self.vertices)), self.skin_weights.argmax(1)]


@dataclass
class FitReport:
    """Diagnostics of one fit (fractions of garment vertices by the Eq. 5 test)."""

    scale: float = 1.0
    sleeve_degrees: tuple = ()
    inside_aligned: float = float("nan")  # against the full body, after alignment
    inside_shrunk: float = float("nan")  # against the shrunken start body
    inside_settled: float = float("nan")  # after settling, before the final push-out
    inside_final: float = float("nan")
    edge_ratio_mean: float = float("nan")  # settled / rest edge lengths
    edge_ratio_max: float = float("nan")
    seconds_per_frame: float = float("nan")


def _smoothstep(t: np.ndarray) -> np.ndarray:
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


class _Inside:
    """Eq. 5 inside test against one fixed body, with the KD-tree and normals built once."""

    def __init__(self, body_v: np.ndarray, body_f: np.ndarray):
        self.v, self.n, self.tree = body_v, body_vertex_normals(body_v, body_f), cKDTree(body_v)

    def __call__(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        dist, idx = self.tree.query(x)
        return np.einsum("ij,ij->i", self.n[idx], x - self.v[idx]) < 0.0, idx, dist


def boundary_loops(faces: np.ndarray) -> list[np.ndarray]:
    """Vertex indices of each boundary loop (edges used by one face), largest first."""
    f = np.asarray(faces, np.int64)
    e = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    uniq, count = np.unique(e, axis=0, return_counts=True)
    be = uniq[count == 1]
    if len(be) == 0:
        return []
    verts, inv = np.unique(be.ravel(), return_inverse=True)
    inv = inv.reshape(-1, 2)
    g = sp.coo_matrix((np.ones(len(inv)), (inv[:, 0], inv[:, 1])), shape=(len(verts),) * 2)
    k, label = connected_components(g, directed=False)
    loops = [verts[label == i] for i in range(k)]
    return sorted(loops, key=len, reverse=True)


def _perimeter(p2: np.ndarray) -> float:
    if len(p2) < 3:
        return 0.0
    try:
        return float(ConvexHull(p2).area)  # in 2D, "area" is the hull's perimeter
    except Exception:  # degenerate (collinear) slice
        return 0.0


def _bone_segments(joints: np.ndarray, parents: tuple) -> tuple[np.ndarray, np.ndarray]:
    """(a, b) (J, 3): each bone from its joint to the mean of its children's (a point for leaves)."""
    a = np.asarray(joints, np.float64)
    b = a.copy()
    for j in range(len(a)):
        kids = [c for c, p in enumerate(parents) if p == j]
        if kids:
            b[j] = a[kids].mean(0)
    return a, b


def shrink_body(body: SkinnedBody, factor: float = 0.65) -> np.ndarray:
    """(nb, 3) body with every vertex pulled toward its skeleton: ``c + factor (v - c)``, where ``c``
    is the skinning-weighted mean of the closest points on the vertex's bones' segments."""
    a, b = _bone_segments(body.joints, body.parents)
    v = body.vertices
    c = np.zeros_like(v)
    for k in range(body.skin_indices.shape[1]):
        j = body.skin_indices[:, k]
        ab = b[j] - a[j]
        t = np.einsum("ij,ij->i", v - a[j], ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-12)
        c += body.skin_weights[:, k, None] * (a[j] + np.clip(t, 0.0, 1.0)[:, None] * ab)
    c /= np.maximum(body.skin_weights.sum(1, keepdims=True), 1e-12)
    return c + factor * (v - c)


def grow_frames(start: np.ndarray, end: np.ndarray, grow: int, hold: int) -> np.ndarray:
    """(1 + grow + hold, nb, 3) float32: ``start``, a smoothstep morph to ``end``, then ``end``."""
    w = _smoothstep(np.arange(grow + 1) / max(grow, 1))[:, None, None]
    morph = (1.0 - w) * start[None] + w * end[None]
    return np.concatenate([morph, np.repeat(end[None], hold, axis=0)]).astype(np.float32)


def _rotation(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """(n, 3, 3) Rodrigues rotations about one unit ``axis`` by per-point ``angle`` (n,)."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    return np.eye(3)[None] + s * k[None] + (1.0 - c) * (k @ k)[None]


def _slices(x: np.ndarray, zs: np.ndarray, h: float = 0.006) -> tuple[np.ndarray, np.ndarray]:
    """Convex-hull perimeter and mid-depth (y) of horizontal slices of a point set."""
    per, mid = np.zeros(len(zs)), np.full(len(zs), np.nan)
    for i, z in enumerate(zs):
        s = x[np.abs(x[:, 2] - z) < h]
        per[i] = _perimeter(s[:, :2])
        if len(s):
            mid[i] = 0.5 * (s[:, 1].min() + s[:, 1].max())
    return per, mid


def align_to_body(
    v: np.ndarray,
    faces: np.ndarray,
    body: SkinnedBody,
    *,
    ease: float = 1.04,
    scale_range: tuple[float, float] = (0.9, 1.25),
    centre: float = 0.5,
) -> tuple[np.ndarray, float, tuple]:
    """Align a top with a neck, a hem and sleeves to ``body``. Returns (aligned (n, 3), scale,
    sleeve rotation angles in degrees).

    ``ease``: garment / body slice perimeter at the tightest torso slice (width and depth get 2 %
    more); ``centre``: the fraction of each cuff's offset from the arm's axis removed after the
    rotation (0.5: the shrunken start body is then clear of the sleeves on the reference bodies).
    A garment whose boundary loops are not neck + hem + two sleeves is returned as is (it is
    taken to be placed on the body already; the settle still pushes it out of the body).
    """
    v = np.asarray(v, np.float64)
    loops = boundary_loops(faces)
    if len(loops) < 2:
        return v.copy(), 1.0, ()
    centres = np.array([v[lp].mean(0) for lp in loops])
    neck = int(np.argmax(centres[:, 2]))
    hem = int(np.argmin(centres[:, 2]))
    cx = float(centres[neck, 0])
    cuffs = [
        i for i in range(len(loops)) if i not in (neck, hem) and abs(centres[i, 0] - cx) > 0.08
    ]
    if neck == hem or len(cuffs) != 2 or len(loops) != 4:
        return v.copy(), 1.0, ()  # not a T-shirt-like top: the caller placed it on the body

    bv = body.vertices
    torso_ids = [body.bone_names.index(n) for n in _TORSO_BONES if n in body.bone_names]
    torso = bv[np.isin(body.dominant_bone(), torso_ids)]

    # shoulder height at 10-14 cm from the centre line, on the garment and on the body
    def shoulder_top(x, centre_x):
        d = np.abs(x[:, 0] - centre_x)
        sel = (d > 0.10) & (d < 0.14)
        return float(x[sel, 2].max()) if sel.any() else float(x[:, 2].max())

    g_sh, b_sh = shoulder_top(v, cx), shoulder_top(torso, 0.0)
    # the torso band: below the lowest cuff point (armpits) and above the hem
    hem_top = float(v[loops[hem], 2].max())
    band_top = min([float(v[loops[c], 2].min()) for c in cuffs], default=g_sh - 0.25) - 0.01
    gz = np.linspace(hem_top + 0.015, band_top, 12)
    g_per, g_mid = _slices(v, gz)
    ok = g_per > 0
    s = 1.0
    for _ in range(4):  # the body slice a garment slice wraps depends on the scale: iterate
        bz = b_sh + s * (gz - g_sh)
        b_per, _ = _slices(torso, bz)
        s = float(np.clip(ease * np.max(b_per[ok] / g_per[ok]), *scale_range))
    bz = b_sh + s * (gz - g_sh)
    # depth and width may need more than the perimeter's ease (the asset is flatter than a body)
    sxy = []
    for k in (0, 1):
        need = []
        for zg, zb in zip(gz, bz, strict=True):
            gs, bs = v[np.abs(v[:, 2] - zg) < 0.006], torso[np.abs(torso[:, 2] - zb) < 0.006]
            if len(gs) > 2 and len(bs) > 2:
                need.append(np.ptp(bs[:, k]) / max(np.ptp(gs[:, k]), 1e-6))
        sxy.append(float(np.clip(max(need, default=0.0) * (ease + 0.02), s, scale_range[1])))
    _, b_mid = _slices(torso, bz)
    good = ok & np.isfinite(b_mid) & np.isfinite(g_mid)
    dy0 = float(np.median(b_mid[good] - sxy[1] * g_mid[good])) if good.any() else 0.0
    gap = 0.005  # the garment's shoulder sits a few millimetres above the body's
    x = np.empty_like(v)
    x[:, 0] = sxy[0] * (v[:, 0] - cx)
    x[:, 1] = sxy[1] * v[:, 1] + dy0
    s_z = s
    x[:, 2] = b_sh + gap + s * (v[:, 2] - g_sh)
    # depth offset: the fewest torso vertices inside the body, nearest the slice estimate
    inside = _Inside(bv, body.faces)
    sel = x[:, 2] < b_sh - 0.1
    best = min(
        (inside(x[sel] + [0.0, dy, 0.0])[0].mean() + 0.2 * abs(dy), dy)
        for dy in np.arange(-0.04, 0.0401, 0.005)
    )
    x[:, 1] += best[1]
    s = float(np.cbrt(sxy[0] * sxy[1] * s))

    # sleeves: rotate about the shoulder joint onto the arm, blended across the armpit
    degrees = []
    armpit = b_sh + gap + s_z * (band_top - g_sh)  # just below the sleeves, aligned
    under = x[(x[:, 2] < armpit) & (x[:, 2] > armpit - 0.08)]
    half = float(np.percentile(np.abs(under[:, 0]), 99)) if len(under) else 0.15
    neck_c = x[loops[neck]].mean(0)
    for c in cuffs:
        pts = x[loops[c]]
        cc = pts.mean(0)
        side = 1.0 if cc[0] > 0 else -1.0
        arms = [
            (a, a.replace("Arm", "ForeArm"))
            for a in ("LeftArm", "RightArm")
            if a in body.bone_names and a.replace("Arm", "ForeArm") in body.bone_names
        ]
        arms = [(body.joint(a), body.joint(b)) for a, b in arms if body.joint(a)[0] * side > 0]
        if not arms:
            continue
        j0, j1 = arms[0]  # the arm on the cuff's side (anny's Left* is +x)
        n = np.linalg.svd(pts - cc)[2][2]
        n = n if n @ (cc - neck_c) > 0 else -n  # the sleeve's axis, pointing out of the cuff
        d = (j1 - j0) / np.linalg.norm(j1 - j0)
        axis = np.cross(n, d)
        sin, cos = np.linalg.norm(axis), float(np.clip(n @ d, -1.0, 1.0))
        angle = float(np.arctan2(sin, cos))
        if sin < 1e-8:
            continue
        axis /= sin
        u = side * x[:, 0]
        w = _smoothstep((u - (half - 0.01)) / 0.05) * (side * x[:, 0] > 0)
        rot = _rotation(axis, angle * w)
        y = j0 + np.einsum("nij,nj->ni", rot, x - j0)
        # move the cuff part of the way onto the arm's axis (a sleeve hangs from the shoulder top)
        c_new = y[loops[c]].mean(0)
        on_axis = j0 + d * ((c_new - j0) @ d)
        y += centre * w[:, None] * (on_axis - c_new)[None]
        x = y
        degrees.append(float(np.rad2deg(angle)))
    return x, s, tuple(degrees)


def _laplacian(n: int, faces: np.ndarray) -> sp.csr_matrix:
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    a = sp.coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n)).tocsr()
    a = ((a + a.T) > 0).astype(np.float64)
    return sp.diags(np.asarray(a.sum(1)).ravel()) - a


def push_out(
    x: np.ndarray,
    faces: np.ndarray,
    inside: _Inside,
    *,
    offset: float = 0.003,
    stiffness: float = 2.0,
    rounds: int = 20,
) -> np.ndarray:
    """Move inside vertices out along the body normal, spreading the move smoothly (n, 3)."""
    lap = _laplacian(len(x), faces)
    x = np.array(x, np.float64)
    for _ in range(rounds):
        ins, idx, _ = inside(x)
        if not ins.any():
            break
        target = inside.v[idx[ins]] + inside.n[idx[ins]] * offset - x[ins]
        w = sp.diags(ins.astype(np.float64) + 1e-3)  # pinned where inside, loosely elsewhere
        rhs = np.zeros_like(x)
        rhs[ins] = target
        solve = factorized((w + stiffness * lap).tocsc())
        x += np.stack([solve(rhs[:, k]) for k in range(3)], axis=1)
    return x


def _edge_ratio(x: np.ndarray, rest: np.ndarray, faces: np.ndarray) -> np.ndarray:
    e = np.unique(
        np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1),
        axis=0,
    )
    return np.linalg.norm(x[e[:, 0]] - x[e[:, 1]], axis=1) / np.linalg.norm(
        rest[e[:, 0]] - rest[e[:, 1]], axis=1
    )


def settle(
    rest: np.ndarray,
    faces: np.ndarray,
    body: SkinnedBody,
    *,
    grow: int = 16,
    hold: int = 4,
    shrink: float = 0.65,
    gravity: float = 0.0,
    device: str | None = None,
    params=None,
    report: FitReport | None = None,
) -> np.ndarray:
    """Settle ``rest`` (n, 3) on ``body`` growing from a shrunken copy; returns (n, 3) float32.

    ``gravity`` scales gravity during the hold frames (0 by default: with VBD at 5 substeps x 5
    iterations on the CPU, a 6436-vertex shirt does not carry its own weight — support propagates
    a few rings per iteration and the loose torso falls ~6 cm in 10 frames, stretching 15 %).
    """
    from garmentnet.synth.simulate import ClothParams, ClothSim

    report = report if report is not None else FitReport()
    small = shrink_body(body, shrink)
    report.inside_shrunk = float(_Inside(small, body.faces)(rest)[0].mean())
    frames = grow_frames(small, body.vertices, grow, hold)
    p = params or ClothParams(gravity=-9.81)  # scaled per frame by gravity_scale below
    sim = ClothSim(
        rest, faces, small, body.faces, substeps=5, iterations=5, device=device, params=p
    )
    g = np.r_[np.zeros(grow + 1), np.full(hold, gravity)]  # the body grows without gravity
    out, report.seconds_per_frame = sim.run(rest, frames, gravity_scale=g)
    final = out[-1].astype(np.float64)
    if not np.isfinite(final).all():
        raise RuntimeError("settling diverged (non-finite cloth positions)")
    inside = _Inside(body.vertices, body.faces)
    report.inside_settled = float(inside(final)[0].mean())
    if report.inside_settled > 0:
        pushed = push_out(final, faces, inside, rounds=5)
        if inside(pushed)[0].mean() < report.inside_settled:  # the spread push can catch others
            final = pushed
    report.inside_final = float(inside(final)[0].mean())
    r = _edge_ratio(final, rest, faces)
    report.edge_ratio_mean, report.edge_ratio_max = float(r.mean()), float(r.max())
    return final.astype(np.float32)


def fit_to_body(
    v: np.ndarray,
    faces: np.ndarray,
    body: SkinnedBody,
    *,
    align: bool = True,
    grow: int = 16,
    hold: int = 4,
    device: str | None = None,
    report: FitReport | None = None,
) -> np.ndarray:
    """Align (optionally) and settle ``v`` on ``body``; returns the settled (n, 3) float32."""
    report = report if report is not None else FitReport()
    if align:
        rest, report.scale, report.sleeve_degrees = align_to_body(v, faces, body)
    else:
        rest = np.asarray(v, np.float64)
    report.inside_aligned = float(_Inside(body.vertices, body.faces)(rest)[0].mean())
    return settle(rest, faces, body, grow=grow, hold=hold, device=device, report=report)
