"""Every generated block of the docs: its page, the JSON it is built from, and the function that
builds its text from that JSON alone.

The docs quote a measured figure only inside a block that the measuring run writes
(:mod:`garmentnet.doc_blocks`). Because each block's text is a pure function of the JSON its run
writes, the text can be rebuilt and compared (``tests/test_doc_numbers.py``): a figure edited by
hand, or a JSON rerun without its page, then fails a test instead of going unnoticed. The
writers are bench scripts (``bench/`` is not a package: they are loaded by path, so this needs
the repository checkout, not only the installed package) and evaluation modules.
"""

from __future__ import annotations

import importlib
import importlib.util
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

from garmentnet.doc_blocks import read_doc_blocks

__all__ = ["BLOCKS", "REPO", "Block", "rebuild", "stale_blocks", "text_builder"]

REPO = Path(__file__).resolve().parents[2]


class Block(NamedTuple):
    """Where a block lies and how to rebuild it; paths are relative to the repository root."""

    page: str
    source: str  # the JSON its writer records the figures in
    builder: str  # "bench/SCRIPT.py:FUNCTION" or "MODULE:FUNCTION"; FUNCTION(json) -> text
    writer: str  # what the page's begin marker names
    key: str = ""  # the member of the JSON that FUNCTION takes, where not the whole of it


def _bench_block(page: str, script: str, function: str = "doc_block") -> Block:
    """A block that ``bench/SCRIPT.py`` writes with ``FUNCTION`` from the JSON it records,
    ``bench/results/<SCRIPT without bench_>.json``."""
    source = f"bench/results/{script.removeprefix('bench_')}.json"
    return Block(page, source, f"bench/{script}.py:{function}", f"bench/{script}.py")


GENERATOR, PERFORMANCE = "docs/generator.md", "docs/performance.md"
TRAIN, TRAIN_JSON = "bench/bench_train.py", "bench/results/train.json"
BLOCKS: dict[str, Block] = {
    "bench_demo": _bench_block("README.md", "bench_demo"),
    "bench_app": _bench_block("docs/app.md", "bench_app"),
    "bench_generate": _bench_block(GENERATOR, "bench_generate"),
    "bench_generate_repro": _bench_block(GENERATOR, "bench_generate_repro"),
    "bench_push_out": _bench_block(GENERATOR, "bench_push_out"),
    "bench_render_turns": _bench_block(GENERATOR, "bench_render_turns"),
    "bench_cloth_physics": _bench_block(GENERATOR, "bench_cloth_physics"),
    "bench_cloth_physics_sweep": _bench_block(GENERATOR, "bench_cloth_physics", "sweep_block"),
    # bench_train.py is at the size limit: its two blocks' texts live in train_blocks.py
    "bench_train": Block(PERFORMANCE, TRAIN_JSON, "bench/train_blocks.py:doc_block", TRAIN),
    "bench_train_targets": Block(
        PERFORMANCE, TRAIN_JSON, "bench/train_blocks.py:targets_block", TRAIN
    ),
    "bench_models": _bench_block(PERFORMANCE, "bench_models"),
    "bench_predict": _bench_block(PERFORMANCE, "bench_predict"),
    "bench_simulate": _bench_block(PERFORMANCE, "bench_simulate"),
    "bench_data_recipe": _bench_block(PERFORMANCE, "bench_data_recipe"),
    "bench_repro_lr": _bench_block(PERFORMANCE, "bench_repro_lr"),
    "bench_eval_timing": _bench_block(PERFORMANCE, "bench_eval_timing"),
    "bench_segment": _bench_block(PERFORMANCE, "bench_segment"),
    "ccp_segmentation": Block(
        "docs/real_photos.md",
        "docs/real_photos/summary.json",
        "garmentnet.eval.real_photos:segmentation_text",
        "python -m garmentnet.eval.real_photos",
        key="segmentation",
    ),
    "garment_kind": Block(
        "docs/real_photos.md",
        "docs/real_photos/garment_kind.json",
        "garmentnet.eval.garment_kind:summary_text",
        "python -m garmentnet.eval.garment_kind",
    ),
    "backdrops": Block(
        "docs/real_photos.md",
        "docs/real_photos/backdrops.json",
        # what the module writes: summary_text(json["summary"]), a baseline's figures beside
        # where the JSON holds one
        "garmentnet.eval.backdrops:block_text",
        "python -m garmentnet.eval.backdrops",
    ),
    "sleeve_pose": Block(
        "docs/real_photos.md",
        "docs/real_photos/sleeve_pose.json",
        "garmentnet.eval.sleeve_pose:summary_text",
        "python -m garmentnet.eval.sleeve_pose",
        key="summary",
    ),
}


def _load_script(path: Path):
    """A bench script as a module, with the import path it sets up when run (its folder and
    ``src/``); loaded once."""
    name = f"_doc_registry.{path.stem}"
    if name not in sys.modules:
        for folder in (str(path.parent), str(path.parents[1] / "src")):
            if folder not in sys.path:
                sys.path.insert(0, folder)
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return sys.modules[name]


def text_builder(block: Block, repo: Path = REPO) -> Callable[[dict], str]:
    """The function the block's writer builds its text with."""
    where, function = block.builder.split(":")
    if where.endswith(".py"):
        module = _load_script(repo / where)
    else:
        module = importlib.import_module(where)
    return getattr(module, function)


def rebuild(name: str, repo: Path = REPO) -> str:
    """The text of block ``name`` built anew from its JSON."""
    block = BLOCKS[name]
    figures = json.loads((repo / block.source).read_text())
    return text_builder(block, repo)(figures[block.key] if block.key else figures)


def stale_blocks(doc: str, repo: Path = REPO) -> list[str]:
    """The registered blocks of the page text ``doc`` whose text differs from what their JSON
    rebuilds (a figure typed over, or a JSON rerun without its page)."""
    return [
        name
        for name, found in read_doc_blocks(doc).items()
        if name in BLOCKS and found.text != rebuild(name, repo)
    ]
