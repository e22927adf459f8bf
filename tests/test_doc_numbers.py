"""Generated numbers only: every figure the docs quote from a measurement is written by the run that
measured it, and still equals what its JSON says.

Blocks (``<!-- NAME:begin (written by WRITER) -->``) are rebuilt from their JSON through
``garmentnet.doc_registry`` and compared with the page, so a figure typed over in a block, a
block with no registry entry, or a JSON rerun without its page fails here. Outside the blocks,
a scan finds numbers that look measured (a time, a size, a ratio, a percentage) in the pages
that quote benchmarks; each must be in :data:`ALLOWED`, which says why it is no measurement of
this code, or where it comes from when no JSON in ``bench/results/`` backs it.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import NamedTuple

import pytest

from garmentnet.doc_blocks import read_doc_blocks
from garmentnet.doc_registry import BLOCKS, rebuild, stale_blocks

REPO = Path(__file__).resolve().parents[1]
PAGES = sorted([REPO / "README.md", *(REPO / "docs").rglob("*.md")])
SCANNED = [
    "docs/performance.md",
    "docs/generator.md",
    "docs/app.md",
    "docs/real_photos.md",
    "README.md",
]
# docs/results.md is generated whole: tests/eval/test_results_page.py rebuilds it from its CSVs

# a number (1,234.5 or 10 167), a range (6–8), a list (1.7/2.0, 217.1 / 839.6) and a unit of
# time, size, throughput or share, or a ratio (2.62×, 4x); "30 × 1" (a setting) and "2.1 s.e."
# (standard errors) are not figures
_NUM = r"\d+(?:[.,]\d+)*(?: \d{3}(?!\d))*"
_RANGE = rf"{_NUM}(?:\s?[–-]\s?{_NUM})?"
_LIST = rf"{_RANGE}(?:\s?/\s?{_RANGE})*"
_UNIT = (r"(?:minutes?|min|seconds?|hours?|ms|s/sample|s/frame|s|h|mm²|mm|cm|MB/s|MB|MiB|GB|"
         r"GFLOP/s|samples/s|samples per|%)")  # fmt: skip
FIGURE = re.compile(rf"(?<![\w.·/-]){_LIST}(?:\s?{_UNIT}(?![\w²/]|\.\w)|[×x](?!\w))")


class Allowed(NamedTuple):
    """Figures a page may state outside a block: in the section whose heading starts with
    ``section``, these ``figures`` (as :data:`FIGURE` reads them), for the reason ``why``."""

    page: str
    section: str
    figures: tuple[str, ...]
    why: str


PERF, GEN, REAL = "docs/performance.md", "docs/generator.md", "docs/real_photos.md"
UNBACKED = "UNBACKED (no JSON records it; the text says how it was measured): "


def _allow(page: str, section: str, figures: str, why: str) -> Allowed:
    return Allowed(page, section, tuple(figures.split("; ")), why)


# fmt: off
ALLOWED = [
    _allow("README.md", "Development", "5 s", "the CMU fixture's length, a property of the data"),
    _allow(GEN, "What happens to one sequence", "4 %; 35 %; 1.4×; 4×; 15 %; 4 cm; 2 mm; 1 %",
           "settings: the template fit, the dress's flare, the proxy's particle mass (the "
           "template's ~4×), sim.push_out_*, the paper's Eq. 5 limit"),
    _allow(GEN, "What happens to one sequence", "2.5–3 s",
           UNBACKED + "sunsky's sky recomputation, timed by hand"),
    _allow(GEN, "The shipped CMU motion library", "2.7 MB; 469 s; 1.2 s",
           "properties of the shipped clips (cmu_data/), not of the code"),
    _allow(GEN, "Throughput", "4x", "the speed-up the issue asked of the proxy"),
    _allow(GEN, "Cloth with weight", "3 %; 1 s; 25 %; 10 %; 3 s",
           "the physics tests' tolerances and the measurement's definitions"),
    _allow(GEN, "Cloth with weight",
           "2.46 s; 1.90 s; 0.23 s; 1.45 s; 1.70×; 0.64 samples/s; 1.58×; 1463 samples per; 2.62×",
           "history, cited: bench/results/generate.json at commit e5e6633, before the proxy"),
    _allow(GEN, "Known limitations", "1 %", "the paper's Eq. 5 limit of the frame checks"),
    _allow(PERF, "The options", "8 min", "bench/gpu.sh's time limit, a setting"),
    _allow(PERF, "The compact full-space head", "660 MB", "the paper's model size"),
    _allow(PERF, "The compact full-space head", "25.0 MB; 1 MB; 636.7 MB; 45.8 MB; 66 MB",
           "sizes that follow from the parameter count in fp32 (train.json records them; "
           "45.8 MB at the commit cited); 66 MB is the issue's limit"),
    _allow(PERF, "The compact full-space head", "10×", "settings of models/compact.py"),
    _allow(PERF, "The compact full-space head", "99.9 %",
           UNBACKED + "the demo set's PCA variance, computed once"),
    _allow(PERF, "Why batch-1 inference", "17 GFLOP/s; 3.5 ms; 2.1 ms; 7.2 ms; 1.7/2.0 ms; 3.0 ms",
           UNBACKED + "the ad hoc timings the text dates"),
    _allow(PERF, "Why batch-1 inference", "0.01 mm; 637 MB",
           "export_onnx's tolerance (a setting); the flatten head's size (its parameters)"),
    _allow(PERF, "Why batch-1 inference",
           "50.8 ms; 35.7 ms; 135 samples/s; 9.7 ms; 1.00×; 255 samples/s; 6.30 ms",
           "history, cited: predict.json at commits c175ce5 and a583834, train.json at "
           "8b71e09 and 89620ca"),
    _allow(PERF, "GPU", "50 s", UNBACKED + "bench/gpu.sh --quick on the CPU fallback; its "
           "bench/results/gpu_check.json was not kept"),
    _allow(PERF, "GPU", "15 000 samples/s; 1 ms", "the H100 targets, not measured"),
    _allow(PERF, "Generation", "2.46 s/sample; 1.45 s/sample; 1.70×; 0.64 samples/s; 1.58×; 2.62×",
           "history, cited: generate.json at commit e5e6633"),
    _allow(PERF, "Generation", "9 ms; 17-19 ms", UNBACKED + "a profile of one VBD step"),
    _allow(PERF, "What the data buys a model", "1.69 s; 0.99 s; 0.50 s; 0.19 s; 0.12 s",
           UNBACKED + "the one timing by hand the text dates"),
    _allow(PERF, "What the data buys a model", "1/30 s", "the frame spacing at 30 fps"),
    _allow(PERF, "The compact head's learning rate", "3 h", "the reproduction's time budget"),
    _allow(PERF, "`evaluate.py`'s timing", "365–378 ms", "the figure issue 12 reported"),
    _allow(PERF, "Segmentation of a photo",
           "217.1 / 839.6 ms; 485.9 / 760.5 ms; 97.9 / 439.1 ms; 78.3 / 462.4 ms; 439–840 ms",
           "history, cited: segment.json at commits ba186fd and ab744fa"),
    _allow(PERF, "Segmentation of a photo", "100–140 ms; 313–317 ms; 30 ms; 25–42 ms",
           UNBACKED + "timings by hand in one process, described in the text"),
    _allow(PERF, "Segmentation of a photo", "1 s", "issue 13's target"),
    _allow(REAL, "How a photo is segmented", "0.7 MB; 6.4 MB",
           "the shipped parser's and the pose model's file sizes, properties of the files"),
    _allow(REAL, "How a photo is segmented", "30 ms", UNBACKED + "the pose model's time by hand"),
    _allow(REAL, "Segmentation on CCP's held-out photos", "100 min",
           "an estimate of a parser retraining, from the training runs' logs"),
    _allow(REAL, "Segmentation on CCP's held-out photos", "1 s", "issue 13's target"),
    _allow(REAL, "Segmentation on CCP's held-out photos",
           "349 ms; 292 ms; 647 ms; 0.54×; 100–140 ms; 177–218 ms; 313–317 ms",
           "history, dated in the text (2026-12-17, the earlier parser); the current timings "
           "are bench_segment's block in docs/performance.md"),
    _allow(REAL, "Meshes from real photos", "13 s", UNBACKED + "one clip's run, described"),
    _allow(REAL, "Renders closer to photos", "1 %; 1–4 %", "the refinement's settings"),
    _allow(REAL, "Renders closer to photos", "17 min; 64 min; 93 mm²; 88 mm²",
           UNBACKED + "an earlier experiment the text describes, its runs not kept"),
    _allow(REAL, "Where it still fails", "14 %; 6 %; 4 %; 2 %",
           "shares of the trousers in three masks, from docs/real_photos/segmentation.csv, and "
           "the 2 % threshold of its trousers column"),
    _allow(REAL, "Where it still fails", "1.1 MB; 3.2 min; 2.4 h",
           UNBACKED + "a wider parser's size and an epoch's time, measured once, and the "
           "estimate from them"),
]
# fmt: on


def figures_outside_blocks(doc: str) -> dict[str, set[str]]:
    """The measured-looking figures of a page's text outside its blocks and code, by section
    (the heading above them)."""
    for block in read_doc_blocks(doc).values():
        start, end = block.span
        doc = doc[:start] + re.sub(r"[^\n]", " ", doc[start:end]) + doc[end:]
    found: dict[str, set[str]] = {}
    section, fenced = "", False
    for line in doc.splitlines():
        if line.startswith("```"):
            fenced = not fenced
        elif not fenced and re.match(r"#{1,6} ", line):
            section = line.lstrip("#").strip()
        elif not fenced:
            figures = {" ".join(m[0].split()) for m in FIGURE.finditer(line)}
            found.setdefault(section, set()).update(figures)
    return {k: v for k, v in found.items() if v}


def _allowed(page: str, section: str) -> set[str]:
    here = [a for a in ALLOWED if a.page == page and section.startswith(a.section)]
    return {figure for a in here for figure in a.figures}


def test_every_block_of_the_docs_is_registered():
    unknown = [
        f"{page.relative_to(REPO)}: {name}"
        for page in PAGES
        for name in read_doc_blocks(page.read_text())
        if name not in BLOCKS
    ]
    assert not unknown, f"blocks with no entry in garmentnet.doc_registry.BLOCKS: {unknown}"


@pytest.mark.parametrize("name", sorted(BLOCKS))
def test_the_block_on_its_page_is_what_its_json_rebuilds(name):
    block = BLOCKS[name]
    found = read_doc_blocks((REPO / block.page).read_text()).get(name)
    assert found is not None, (
        f"{block.page} has no {name} block (registered, writer {block.writer})"
    )
    assert found.writer == block.writer, f"{name}: the page says written by {found.writer}"
    assert (REPO / block.source).is_file(), f"{name}: no {block.source} (run {block.writer})"
    assert found.text == rebuild(name), (
        f"{block.page}: block {name} differs from what {block.source} rebuilds: a figure edited "
        f"by hand, or the JSON rerun without its page (rerun {block.writer})"
    )


def test_a_figure_edited_in_a_block_is_reported(tmp_path):
    page = tmp_path / "generator.md"
    doc = (REPO / "docs/generator.md").read_text()
    start, end = read_doc_blocks(doc)["bench_render_turns"].span
    digit = start + re.search(r"\d\.\d\dx", doc[start:end]).start()  # the first slowdown
    edited = doc[:digit] + str((int(doc[digit]) + 1) % 10) + doc[digit + 1 :]
    page.write_text(edited)
    assert stale_blocks(doc) == []
    assert stale_blocks(page.read_text()) == ["bench_render_turns"]


@pytest.mark.parametrize("page", SCANNED)
def test_no_measured_figure_outside_a_block_without_a_reason(page):
    found = figures_outside_blocks((REPO / page).read_text())
    loose = {s: sorted(f - _allowed(page, s)) for s, f in found.items() if f - _allowed(page, s)}
    assert not loose, (
        f"{page}: figures outside a generated block (put them in a block their benchmark "
        f"writes, or say in ALLOWED why they need none): {loose}"
    )


def test_every_allowed_figure_is_still_on_its_page():
    """An allowance outlives its figure only by mistake: a stale one would excuse the next."""
    stale = []
    for a in ALLOWED:
        found = figures_outside_blocks((REPO / a.page).read_text())
        here = set().union(*(f for s, f in found.items() if s.startswith(a.section)))
        stale += [f"{a.page} / {a.section}: {f}" for f in a.figures if f not in here]
    assert not stale, "ALLOWED names figures the page no longer states: " + "; ".join(stale)


def test_the_scan_finds_measured_figures_and_not_settings():
    line = "2.46 s/sample, 1.58× one, 40 × 1, 64×64 px, 1141 mm², 2.1 s.e., 117 / 10 167 samples/s"
    assert {m[0] for m in FIGURE.finditer(line)} == {
        "2.46 s/sample", "1.58×", "1141 mm²", "117 / 10 167 samples/s"}  # fmt: skip
