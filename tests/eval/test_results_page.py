"""The committed results page is exactly what its CSVs and run record rebuild: no number on it
is typed by hand (`make reproduce` writes `docs/results.md` and `docs/results/`)."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from garmentnet.eval.report import render_page

DOCS = Path(__file__).resolve().parents[2] / "docs"


def _differences(docs: Path) -> list[tuple[str, str]]:
    rebuilt, _ = render_page(docs)
    page = (docs / "results.md").read_text()
    return [(a, b) for a, b in zip(page.splitlines(), rebuilt.splitlines(), strict=False) if a != b]


def test_the_committed_page_is_what_its_results_rebuild():
    assert (DOCS / "results" / "run.json").is_file(), "docs/results/run.json: run make reproduce"
    assert _differences(DOCS) == []
    assert (DOCS / "results.md").read_text() == render_page(DOCS)[0]


def test_a_number_changed_by_hand_on_the_page_fails(tmp_path):
    docs = tmp_path / "docs"
    shutil.copytree(DOCS / "results", docs / "results")
    page = (DOCS / "results.md").read_text()
    # the first mm² figure of a results table, one unit more
    hit = re.search(r"\| (\d{3,5}) ± ", page)
    assert hit is not None
    edited = page[: hit.start(1)] + str(int(hit.group(1)) + 1) + page[hit.end(1) :]
    (docs / "results.md").write_text(edited)
    diff = _differences(docs)
    assert len(diff) == 1 and hit.group(1) in diff[0][1]


@pytest.mark.parametrize("csv", ["random.csv", "sequence.csv"])
def test_the_page_quotes_every_split_it_has(csv):
    assert (DOCS / "results" / csv).is_file()
    assert f"`results/{csv}`" in (DOCS / "results.md").read_text()
