"""The shipped CMU motion library: its files agree, its clips load and play on the reference bodies."""

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from conftest import compose_generate
from garmentnet.synth.body.anny import make_body, reference_phenotype
from garmentnet.synth.motion import (
    CMU_MB_JOINTS,
    CMU_MB_PARENTS,
    Motion,
    MotionError,
    cmu,
    load_motions,
    motion_from_spec,
)
from garmentnet.synth.motion.retarget import foot_heights, standing_frames, to_anny_pose
from garmentnet.synth.options import MotionOptions

REPO = Path(__file__).resolve().parents[2]
# what the library must cover (cmu_data/SOURCES.md)
CATEGORIES = {"walk", "run", "jump", "turn", "dance", "fight", "reach", "sport", "everyday", "sit"}


def _one_line(excinfo, *words):
    msg = str(excinfo.value)
    assert "\n" not in msg and msg.strip()
    for w in words:
        assert w in msg, msg


@pytest.fixture(scope="module")
def index():
    return [cmu.cmu_clip_info(i) for i in cmu.cmu_clips()]


@pytest.fixture(scope="module")
def npz():
    with np.load(cmu.library_files()["npz"].open("rb")) as f:
        return {k: f[k] for k in f.files}


def test_library_size_clips_subjects_and_categories(index):
    files = cmu.library_files()
    size = sum(files[k].stat().st_size for k in ("npz", "tsv", "sources"))
    assert size <= 20 * 2**20
    assert len(index) >= 60
    assert len({i.subject for i in index}) >= 8
    assert set(cmu.CMU_CATEGORIES) == CATEGORIES
    assert "01_01" not in cmu.CMU_CLIPS  # the readers' held-out trial (tests/fixtures/cmu)
    for category in CATEGORIES:
        assert cmu.cmu_clips(category), category
    assert sum(len(cmu.cmu_clips(c)) for c in CATEGORIES) == len(index)


def test_the_index_is_complete_and_consistent(index):
    for info in index:
        assert re.fullmatch(r"\d{2,3}_\d{2}", info.id), info.id
        assert (info.subject, info.trial) == tuple(int(x) for x in info.id.split("_"))
        assert info.description and info.category in CATEGORIES
        assert 2 <= info.frames and info.seconds == pytest.approx(info.frames / 30, abs=0.006)
        assert info.seconds <= 20
        assert info.stop_s - info.start_s == pytest.approx(info.frames / 30, abs=1e-3)
        assert info.source_repo.count("/") == 1 and re.fullmatch(r"[0-9a-f]{40}", info.commit)
        assert info.path.endswith(f"{info.id}.bvh") and re.fullmatch(r"[0-9a-f]{40}", info.blob)


def test_the_npz_and_the_tsv_agree(index, npz):
    assert tuple(npz["ids"]) == tuple(i.id for i in index)
    assert tuple(npz["joint_names"]) == CMU_MB_JOINTS
    assert tuple(npz["parents"]) == CMU_MB_PARENTS
    assert float(npz["fps"]) == 30.0
    assert npz["start"][0] == 0 and np.diff(npz["start"]).tolist() == [i.frames for i in index]
    q = npz["quaternions"]
    assert q.dtype == np.float16 and q.shape == (npz["start"][-1], len(CMU_MB_JOINTS), 4)
    np.testing.assert_allclose(np.linalg.norm(q.astype(np.float64), axis=-1), 1.0, atol=2e-3)
    root = npz["root_translation"]
    assert root.dtype == np.float32 and root.shape == (len(q), 3) and np.isfinite(root).all()
    assert npz["offsets"].shape == (len(index), len(CMU_MB_JOINTS), 3)
    leg = np.linalg.norm(npz["offsets"][:, CMU_MB_JOINTS.index("LeftLeg")], axis=-1)
    assert ((0.3 < leg) & (leg < 0.55)).all()  # every subject's femur is an adult's, in metres


def test_sources_name_every_repository_and_cmu_terms(index):
    text = " ".join(cmu.library_files()["sources"].read_text(encoding="utf-8").split())
    assert "This data is free for use in research and commercial projects worldwide" in text
    ack = "The data used in this project was obtained from mocap.cs.cmu.edu"
    assert ack in text and "NSF EIA-0196217" in text
    for info in index:
        assert info.source_repo in text and info.commit in text


def test_a_clip_is_a_motion_named_by_its_id():
    m = cmu.cmu_clip("07_01")
    assert isinstance(m, Motion) and m.name == "cmu:07_01" and m.fps == 30.0
    assert m.joint_names == CMU_MB_JOINTS and m.num_frames == cmu.cmu_clip_info("07_01").frames
    rot = m.rotations
    np.testing.assert_allclose(rot @ np.swapaxes(rot, -1, -2),
                               np.broadcast_to(np.eye(3), rot.shape), atol=1e-9)  # fmt: skip
    np.testing.assert_array_equal(cmu.cmu_clip("cmu:07_01").rotations, rot)
    fast = cmu.cmu_clip("07_01", fps=60)
    assert fast.fps == 60 and fast.num_frames == 2 * m.num_frames - 1
    np.testing.assert_allclose(fast.rotations[::2], rot, atol=1e-9)
    spec = motion_from_spec("cmu:07_01", 30)
    np.testing.assert_array_equal(spec.root_translation, m.root_translation)


def test_unknown_clip_and_bad_ids_are_one_line():
    with pytest.raises(MotionError) as exc:
        cmu.cmu_clip("99_99")
    _one_line(exc, "99_99", "unknown CMU clip")
    with pytest.raises(MotionError) as exc:
        motion_from_spec("cmu:01_01", 30)  # held out of the library
    _one_line(exc, "cmu:01_01")
    with pytest.raises(MotionError) as exc:
        cmu.cmu_clip(1601)  # Hydra and YAML read an unquoted 16_01 as a number
    _one_line(exc, "1601", "quote")
    with pytest.raises(MotionError) as exc:
        cmu.cmu_clips(["walk", "swim"])
    _one_line(exc, "swim")


def test_load_motions_from_the_library():
    every = load_motions(MotionOptions(source="cmu", names=None))
    assert [m.name for m in every] == [f"cmu:{i}" for i in cmu.CMU_CLIPS]
    assert len(load_motions(MotionOptions(source="cmu", names=()))) == len(cmu.CMU_CLIPS)
    two = load_motions(MotionOptions(source="cmu", names=("09_01", "cmu:05_02"), fps=15))
    assert [m.name for m in two] == ["cmu:09_01", "cmu:05_02"] and two[0].fps == 15
    runs = load_motions(MotionOptions(source="cmu", names=None, categories=("run",)))
    assert [m.name for m in runs] == [f"cmu:{i}" for i in cmu.cmu_clips("run")]
    # the built-in library is still source null with built-in names
    assert [m.name for m in load_motions(MotionOptions(names=("walk",)))] == ["walk"]


@pytest.mark.parametrize(
    "options, words",
    [
        (dict(source="cmu", names=("07_01", "99_99")), ["99_99"]),
        (dict(source="cmu", names=("walk", "run")), ["built-in", "motion.names=null"]),
        (dict(source="cmu", names=("07_01",), categories=("walk",)), ["not both"]),
        (dict(source=None, names=("walk",), categories=("walk",)), ["motion.source=cmu"]),
    ],
)
def test_bad_library_settings_are_one_line(options, words):
    with pytest.raises(MotionError) as exc:
        load_motions(MotionOptions(**options))
    _one_line(exc, *words)


def test_the_cmu_motion_config():
    cfg = compose_generate(["motion=cmu", "size=paper"])
    assert cfg.motion.source == "cmu" and cfg.motion.names is None
    picked = compose_generate(["motion=cmu", "size=tiny", "motion.names=[09_01,'07_01']"])
    assert list(picked.motion.names) == ["09_01", "07_01"]


def test_generate_with_an_unknown_clip_is_one_line_and_writes_nothing(tmp_path):
    out = tmp_path / "out"
    done = subprocess.run(
        [sys.executable, str(REPO / "generate.py"), "progress=false", "size=tiny", "motion=cmu",
         "motion.names=['99_99']", f"out_dir={out}"],
        cwd=REPO, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert done.returncode != 0 and "Traceback" not in done.stderr, done.stderr[-2000:]
    assert "99_99" in done.stderr.strip().splitlines()[-1]
    assert not out.exists()


@pytest.fixture(scope="module")
def bodies():
    return {g: make_body(reference_phenotype(g)) for g in ("male", "female")}


@pytest.mark.slow
@pytest.mark.parametrize("gender", ["male", "female"])
def test_every_clip_plays_on_the_reference_body(bodies, gender):
    """Each clip retargeted onto the reference body, as the generator does (``to_anny_pose``).

    Bounds, measured over the 70 clips of subjects 1-9 on both bodies (worst case in brackets):
    the joints of every frame move under 20 m/s (14.5: a dancer's foot; a capture glitch such as
    the all-zero frame of 07_12 moved the hips at 66 m/s) and the root under 12 m/s (4.1: the
    runs). The retargeting puts the lowest foot point on z = 0 on standing frames and smooths that
    over 50 ms, so on standing frames the median foot height is within 4 cm of the ground (3.3 cm:
    a dance clip on its toes; 1 mm typically), the clip's floor (10th percentile) within 3 cm
    (1.5), no foot point sinks 10 cm below it (6.9: a run's landing between standing frames) and
    no vertex 10 cm below it on every 10th frame (4.3). No NaN anywhere. The two sitting clips
    stay well inside every bound (joints 5.2 m/s, root 1.5, median 4 mm, floor 2 mm, lowest foot
    point 1.4 cm under it) and need no case of their own: 143_18 keeps its feet on the floor while
    seated, so its seated frames stand; 141_17 sits on a high stool with its feet 10 cm or more
    above the clip's floor, past the 8 cm a standing frame allows, so the ground correction
    bridges its seated frames as it bridges a jump, and these checks leave them out.
    """
    body = bodies[gender]
    for clip_id in cmu.cmu_clips():
        motion = cmu.cmu_clip(clip_id)
        pose = to_anny_pose(motion, body)
        with torch.no_grad():
            transforms, poses = body.bone_transforms(pose)
            vertices = body.skin(transforms[::10]).numpy()
        joints = poses[:, :, :3, 3].numpy()
        assert np.isfinite(joints).all() and np.isfinite(vertices).all(), clip_id
        speed = np.linalg.norm(np.diff(joints, axis=0), axis=-1) * motion.fps
        assert speed.max() < 20 and speed[:, 0].max() < 12, (clip_id, speed.max())
        heights = foot_heights(body, pose[::2])  # every other frame: half the cost
        standing = standing_frames(heights, motion.fps / 2)
        assert np.median(np.abs(heights[standing])) < 0.04, clip_id
        assert abs(np.percentile(heights, 10)) < 0.03, clip_id
        assert heights.min() > -0.1 and vertices[..., 2].min() > -0.1, clip_id
