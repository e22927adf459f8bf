"""A pretrained person model beside the parser: MediaPipe's BlazePose landmark network.

The parser (``parser_net``) is trained from scratch on ~1000 photos; it confuses a bare arm
or a face with a dress of their colour and takes patches of pavement for cloth. BlazePose's
full landmark model [Bazarevsky et al. 2020] was trained by Google on far more people, and
gives for a crop of one person 33 body landmarks and a person mask. ``segment_person`` uses
two of its answers as sure background for the garment: where the person mask is low (not the
person), and the head (a disc around the face landmarks).

The weights: ``pose_landmark_full.tflite`` (6.4 MB, Apache-2.0) inside the ``mediapipe``
0.10.14 wheel on PyPI; mediapipe itself is not installed (it pins protobuf < 5 and OpenCV
contrib), so ``make install`` runs ``python -m garmentnet.segment.pose --install``, which
downloads the wheel once, checks the file's sha256 and keeps it in ``$GARMENTNET_CACHE/pose``
(``~/.cache/garmentnet/pose``). Nothing is downloaded at run time; without the file the parser
works alone, with a warning. The network runs in LiteRT (``ai-edge-litert``), one thread.

    estimator = load_pose()                  # None when the model is not installed
    pose = estimator(photo, box)             # photo (H, W, 3) uint8, box (y0, y1, x0, x1)
    pose.points (33, 2) px, pose.visibility (33,), pose.person (H, W) float32 in [0, 1]
"""

from __future__ import annotations

import functools
import hashlib
import logging
import os
import subprocess
import sys
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

__all__ = ["POSE_CHANNELS", "Pose", "PoseEstimator", "install_model", "load_pose", "model_path"]

log = logging.getLogger(__name__)

WHEEL = "mediapipe==0.10.14"
MEMBER = "mediapipe/modules/pose_landmark/pose_landmark_full.tflite"
SHA256 = "e9a5c5cb17f736fafd4c2ec1da3b3d331d6edbe8a0d32395855aeb2cdfd64b9f"
SIDE = 256  # the network's input (SIDE × SIDE RGB in [0, 1])
MARGIN = 1.2  # the crop: the person's box, its longer side × MARGIN, centred (as BlazePose's ROI)
FACE = slice(0, 11)  # nose, eyes, ears, mouth
SHOULDERS = (11, 12)
HIPS = (23, 24)
# the limbs drawn into the parser's pose channels (landmark chains, BlazePose's numbering)
ARMS = ((11, 13, 15), (12, 14, 16))  # shoulder, elbow, wrist
LEGS = ((23, 25, 27), (24, 26, 28))  # hip, knee, ankle
POSE_CHANNELS = ("person", "torso", "arms", "legs", "head")


def model_path() -> Path:
    root = Path(os.environ.get("GARMENTNET_CACHE", Path.home() / ".cache" / "garmentnet"))
    return root / "pose" / Path(MEMBER).name


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def install_model(dest: Path | None = None) -> Path:
    """Fetch the landmark model out of the mediapipe wheel (once; checked by sha256)."""
    dest = dest or model_path()
    if dest.is_file() and _sha256(dest) == SHA256:
        return dest
    dest.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "pip", "download", "-q", "--no-deps", "--only-binary", ":all:",
               "--python-version", "3.11", "--platform", "manylinux2014_x86_64", "-d", tmp, WHEEL]  # fmt: skip
        subprocess.run(cmd, check=True)
        wheel = next(Path(tmp).glob("mediapipe-*.whl"))
        with zipfile.ZipFile(wheel) as zf:
            data = zf.read(MEMBER)
    if hashlib.sha256(data).hexdigest() != SHA256:
        raise RuntimeError(f"{WHEEL}: {MEMBER} differs from the recorded sha256")
    part = dest.with_suffix(".part")
    part.write_bytes(data)
    part.replace(dest)  # never a half-written model
    return dest


@dataclass
class Pose:
    points: np.ndarray  # (33, 2) float32 x, y in photo pixels
    visibility: np.ndarray  # (33,) float32 in [0, 1]
    person: np.ndarray  # (H, W) float32 in [0, 1]: the person mask
    presence: float

    def head(self, shape: tuple[int, int], scale: float = 0.6) -> np.ndarray:
        """(H, W) bool: a disc on the face landmarks' centre whose radius is ``scale`` × the
        distance from it to the shoulders' midpoint (the chin lies about halfway)."""
        centre = self.points[FACE].mean(0)
        neck = self.points[list(SHOULDERS)].mean(0)
        radius = scale * float(np.linalg.norm(neck - centre))
        disc = np.zeros(shape, np.uint8)
        cv2.circle(disc, (int(round(centre[0])), int(round(centre[1]))), int(round(radius)), 1, -1)
        return disc.astype(bool)

    def maps(self, shape: tuple[int, int]) -> np.ndarray:
        """(len(POSE_CHANNELS), H, W) float32 in [0, 1]: what the pose-conditioned parser reads
        beside the photo: the person mask, the torso (the shoulder-hip quadrilateral), the arms
        and legs as thick polylines and the head disc. A limb's value is its landmarks' least
        visibility (a hidden arm is drawn faintly, not where the model merely guesses it); the
        thickness scales with the shoulders' width, so the maps follow the person's size."""
        h, w = shape
        out = np.zeros((len(POSE_CHANNELS), h, w), np.float32)
        out[0] = cv2.resize(self.person, (w, h), interpolation=cv2.INTER_LINEAR)
        sy, sx = h / self.person.shape[0], w / self.person.shape[1]
        pts = self.points * np.float32([sx, sy])
        shoulder = float(np.linalg.norm(pts[SHOULDERS[0]] - pts[SHOULDERS[1]]))
        quad = pts[[SHOULDERS[0], SHOULDERS[1], HIPS[1], HIPS[0]]]
        cv2.fillPoly(
            out[1],
            [np.round(quad).astype(np.int32)],
            float(self.visibility[[11, 12, 23, 24]].min()),
        )
        for channel, chains, width in ((2, ARMS, 0.25), (3, LEGS, 0.35)):
            thick = max(1, int(round(width * shoulder)))
            for chain in chains:
                for a, b in zip(chain[:-1], chain[1:], strict=True):
                    value = float(min(self.visibility[a], self.visibility[b]))
                    pa, pb = (tuple(int(round(c)) for c in pts[i]) for i in (a, b))
                    cv2.line(out[channel], pa, pb, value, thick)
        head = self.head(self.person.shape)
        out[4] = cv2.resize(head.astype(np.float32), (w, h), interpolation=cv2.INTER_LINEAR)
        return out


class PoseEstimator:
    """BlazePose's landmark network on a square crop around a person's box."""

    def __init__(self, path: Path, threads: int = 1):
        from ai_edge_litert.interpreter import Interpreter

        self.interpreter = Interpreter(model_path=str(path), num_threads=threads)
        self.interpreter.allocate_tensors()
        self.input = self.interpreter.get_input_details()[0]["index"]
        # outputs by name: Identity (1, 195) 39 landmarks × (x, y, z, visibility, presence) in
        # crop pixels; Identity_1 (1, 1) pose presence; Identity_2 (1, 256, 256, 1) mask logits
        self.outputs = {d["name"]: d["index"] for d in self.interpreter.get_output_details()}

    def __call__(self, photo: np.ndarray, box: tuple[int, int, int, int]) -> Pose:
        h, w = photo.shape[:2]
        y0, y1, x0, x1 = box
        scale = SIDE / (MARGIN * max(y1 - y0, x1 - x0, 1))
        warp = np.float32([[scale, 0, SIDE / 2 - scale * (x0 + x1) / 2],
                           [0, scale, SIDE / 2 - scale * (y0 + y1) / 2]])  # fmt: skip
        crop = cv2.warpAffine(photo, warp, (SIDE, SIDE), flags=cv2.INTER_AREA, borderValue=0)
        self.interpreter.set_tensor(self.input, crop[None].astype(np.float32) / 255.0)
        self.interpreter.invoke()
        out = {k: self.interpreter.get_tensor(i) for k, i in self.outputs.items()}
        marks = out["Identity"].reshape(39, 5)[:33]
        points = (marks[:, :2] - warp[:, 2]) / scale
        logits = out["Identity_2"][0, :, :, 0].astype(np.float32)
        person = cv2.warpAffine(_sigmoid(logits), warp, (w, h),
                                flags=cv2.WARP_INVERSE_MAP | cv2.INTER_LINEAR)  # fmt: skip
        return Pose(
            points.astype(np.float32),
            _sigmoid(marks[:, 3]).astype(np.float32),
            person,
            float(out["Identity_1"].reshape(-1)[0]),
        )


def _sigmoid(x: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-np.clip(x, -30, 30)))


@functools.lru_cache(maxsize=1)
def load_pose() -> PoseEstimator | None:
    """The estimator, or None (with one warning) when the model or LiteRT is not installed."""
    path = model_path()
    try:
        if not path.is_file():
            raise FileNotFoundError(f"{path} is missing")
        return PoseEstimator(path)
    except (ImportError, FileNotFoundError, ValueError, RuntimeError) as err:
        log.warning(
            "the pose model is not available (%s): the parser works alone; "
            "`python -m garmentnet.segment.pose --install` fetches it",
            err,
        )
        return None


if __name__ == "__main__":
    if sys.argv[1:] != ["--install"]:
        raise SystemExit("usage: python -m garmentnet.segment.pose --install")
    try:
        print(install_model())
    except (OSError, RuntimeError, StopIteration, subprocess.CalledProcessError) as err:
        raise SystemExit(f"{WHEEL}: the pose model could not be installed ({err})") from None
