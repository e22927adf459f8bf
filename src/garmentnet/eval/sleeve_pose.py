"""Does the shipped T-shirt model follow the arms in real photos? Sleeve angles by arm pose.

    python -m garmentnet.eval.sleeve_pose --ccp datasets/ccp --extra datasets/real_photos \
        --out docs/real_photos/sleeve_pose.json --doc docs/real_photos.md

The photos: every CCP photo with a T-shirt (CCP's "t-shirt" label the larger of t-shirt and
dress, ≥ 3 % of the photo). The shipped model never saw any of them (it is trained on generated
data only); the parser trained on most (``segment/ccp_eval.tsv``'s 48 and the 40 validation
photos excepted), so the photos are also reconstructed from CCP's own T-shirt label, a mask no
segmenter drew. With ``--extra``, the photos of ``eval/real_photos_extra.tsv`` (people in
T-shirts from other public repositories, many with their arms away) join, segment=auto only. Each photo's arms are read off the pose model's landmarks (``segment.pose``):
the upper arm's angle away from the torso (shoulder → elbow against shoulder → hip, the mean of
both arms), into three groups:

- **hanging**: both arms under 20° from the torso;
- **away**: 25–65° (an A-pose, hands on the hips, arms held out and down), the arms within 30°
  of each other;
- **T-pose**: over 65°.

Photos between the groups, with an elbow the model hardly sees, or arms far apart are left out.
The sleeve angle of each predicted T-shirt (``eval.sleeves``: below the shoulder line; arms
hanging ~50–70°, held out ~0°) is averaged per group; the difference between the hanging and
away groups comes with a bootstrap 95 % interval over the photos.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

__all__ = ["arm_angle", "group_of", "main", "summary_text"]

HANGING_MAX, AWAY, TPOSE_MIN = 20.0, (25.0, 65.0), 65.0
ARMS_APART_MAX = 30.0  # an "away" photo's arms within 30° of each other
VISIBLE = 0.5  # landmark visibility below which an arm is not read


def arm_angle(points: np.ndarray, visibility: np.ndarray) -> list[float | None]:
    """Per arm (left, right) the upper arm's angle from the torso in degrees, None where the
    shoulder, elbow or hip is hardly visible. points (33, 2), visibility (33,)."""
    from garmentnet.segment.pose import ARMS, HIPS

    out = []
    for (shoulder, elbow, _), hip in zip(ARMS, HIPS, strict=True):
        if visibility[[shoulder, elbow, hip]].min() < VISIBLE:
            out.append(None)
            continue
        arm, torso = points[elbow] - points[shoulder], points[hip] - points[shoulder]
        cos = arm @ torso / max(np.linalg.norm(arm) * np.linalg.norm(torso), 1e-6)
        out.append(float(np.degrees(np.arccos(np.clip(cos, -1, 1)))))
    return out


def group_of(angles: list[float | None]) -> str | None:
    """hanging | away | tpose | None (between the groups, an arm unseen, arms far apart)."""
    if any(a is None for a in angles):
        return None
    mean = float(np.mean(angles))
    if max(angles) < HANGING_MAX:
        return "hanging"
    if mean > TPOSE_MIN:
        return "tpose"
    if AWAY[0] <= mean <= AWAY[1] and abs(angles[0] - angles[1]) <= ARMS_APART_MAX:
        return "away"
    return None


def measure(root, extra=None, ckpt=None) -> list[dict]:
    """A row per grouped T-shirt photo: id, arm angles, group, and the predicted sleeve angle
    from segment=auto's mask and (CCP) from CCP's label; ``extra``: the folder of
    ``scripts/fetch_real_photos.sh``, whose photos (``eval/real_photos_extra.tsv``) join with
    segment=auto's mask only, grouped by the same landmarks (their listed pose kept beside);
    ``ckpt``: the T-shirt checkpoint to predict with (default: the shipped model)."""
    from tqdm import tqdm

    from garmentnet.eval.garment_kind import true_garment
    from garmentnet.eval.real_photos import extra_photos
    from garmentnet.eval.sleeves import mean_sleeve_angle, sleeve_loops
    from garmentnet.infer.predictor import Predictor
    from garmentnet.infer.weights import shipped
    from garmentnet.segment import SegmentationError, segment_person
    from garmentnet.segment.ccp import annotated_ids, read_labels, read_photo, target_mask
    from garmentnet.segment.pose import load_pose

    estimator, predictor = (
        load_pose(),
        Predictor.load(ckpt or shipped("tshirt"), garment="tshirt", threads=1),
    )
    if estimator is None:
        raise FileNotFoundError("the pose model is not installed: make install")
    loops = sleeve_loops(predictor.template_vertices, predictor.faces)

    def photos():  # (id, source, photo, person box, CCP's T-shirt mask or None, listed pose)
        for i in annotated_ids(root):
            labels = read_labels(root, i)
            if true_garment(labels) == "tshirt":
                ys, xs = np.nonzero(labels != 0)
                box = (ys.min(), ys.max() + 1, xs.min(), xs.max() + 1)
                yield i, "ccp", read_photo(root, i), box, target_mask(labels, "tshirt"), ""
        for e in extra_photos(extra) if extra else []:
            h, w = e["photo"].shape[:2]
            yield e["name"], "extra", e["photo"], (0, h, 0, w), None, e["pose"]

    rows = []
    for i, source, photo, box, label, listed in tqdm(list(photos()), desc="photos", unit="photo"):
        pose = estimator(photo, box)
        angles = arm_angle(pose.points, pose.visibility)
        group = group_of(angles)
        if group is None:
            continue
        row = {"id": i, "source": source, "group": group, "listed_pose": listed,
               "arms": [round(a, 1) for a in angles], "label": None, "auto": None}  # fmt: skip
        masks = {} if label is None else {"label": label}
        try:
            masks["auto"] = segment_person(photo, "tshirt", what=str(i))[0]
        except SegmentationError:
            pass
        for name, mask in masks.items():
            verts = predictor.run([[photo]], [[mask]]).vertices[0]
            row[name] = round(float(mean_sleeve_angle(verts, loops)), 2)
        rows.append(row)
    return rows


def summarize(rows: list[dict]) -> dict:
    """Per mask source: per group the photos and mean sleeve angle; the hanging − away
    difference with its bootstrap interval."""
    out = {}
    for source in ("auto", "label"):
        per = {g: [r[source] for r in rows if r["group"] == g and r.get(source) is not None]
               for g in ("hanging", "away", "tpose")}  # fmt: skip
        groups = {g: {"photos": len(v), "mean_sleeve_angle": round(float(np.mean(v)), 2) if v else None}
                  for g, v in per.items()}  # fmt: skip
        diff = None
        if per["hanging"] and per["away"]:
            rng = np.random.default_rng(0)  # each group resampled with replacement
            h, a = np.asarray(per["hanging"]), np.asarray(per["away"])
            boots = [
                rng.choice(h, len(h)).mean() - rng.choice(a, len(a)).mean() for _ in range(4000)
            ]
            diff = {"mean": round(float(h.mean() - a.mean()), 2),
                    "ci95": [round(float(np.percentile(boots, q)), 2) for q in (2.5, 97.5)]}  # fmt: skip
        out[source] = {"groups": groups, "hanging_minus_away": diff}
    return out


def summary_text(summary: dict) -> str:
    """The docs' table of :func:`summarize`."""
    lines = ["| mask | arms hanging | arms away | T-pose | hanging − away (95 % interval) |",
             "|---|---|---|---|---|"]  # fmt: skip
    names = {"auto": "`segment=auto`", "label": "CCP's T-shirt label"}
    for source, s in summary.items():
        cells = []
        for g in ("hanging", "away", "tpose"):
            q = s["groups"][g]
            angle = "–" if q["mean_sleeve_angle"] is None else f"{q['mean_sleeve_angle']:.1f}°"
            cells.append(f"{angle} ({q['photos']} photos)")
        d = s["hanging_minus_away"]
        diff = (
            "–" if d is None else f"{d['mean']:.1f}° ({d['ci95'][0]:.1f}° to {d['ci95'][1]:.1f}°)"
        )
        lines.append(f"| {names[source]} | {' | '.join(cells)} | {diff} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    from garmentnet.doc_blocks import publish
    from garmentnet.errors import GarmentnetError

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ccp", required=True, help="the CCP folder (scripts/fetch_ccp.sh)")
    ap.add_argument("--out", type=Path, required=True, help="the JSON to write")
    ap.add_argument("--extra", type=Path, help="the folder of scripts/fetch_real_photos.sh")
    ap.add_argument("--doc", type=Path, help="a page with a sleeve_pose block for the table")
    ap.add_argument("--ckpt", type=Path, help="a T-shirt checkpoint (default: the shipped model)")
    args = ap.parse_args(argv)
    try:
        rows = measure(args.ccp, args.extra, args.ckpt)
    except (GarmentnetError, FileNotFoundError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    summary = summarize(rows)
    model = str(args.ckpt) if args.ckpt else "shipped"
    publish({"summary": summary, "rows": rows, "model": model}, args.out, summary_text(summary), doc=args.doc,
            name="sleeve_pose", writer="python -m garmentnet.eval.sleeve_pose")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
