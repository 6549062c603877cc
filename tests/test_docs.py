"""The documentation builds with MkDocs in strict mode (a broken link or anchor fails), the
README's and ARCHITECTURE.md's links point at files of the repository, and the README stays
a few screens long (issue 23: at most 200 lines)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

from harness.report.doctables import TABLES, blocks, read_figures, render_page

ROOT = Path(__file__).resolve().parents[1]
_LINK = re.compile(r"\]\(([^)\s]+)\)")


def test_docs_build_strict(tmp_path: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path)],
        cwd=ROOT, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode == 0, done.stdout + done.stderr
    assert (tmp_path / "index.html").is_file()


def test_top_level_links_point_at_files() -> None:
    for name in ("README.md", "ARCHITECTURE.md"):
        text = (ROOT / name).read_text(encoding="utf-8")
        for target in _LINK.findall(text):
            if target.startswith(("http://", "https://", "#")):
                continue
            path = target.split("#", 1)[0]
            assert (ROOT / path).exists(), f"{name} links to {target}, which does not exist"


def test_readme_is_short() -> None:
    lines = (ROOT / "README.md").read_text(encoding="utf-8").count("\n")
    assert lines <= 200, f"README.md has {lines} lines; the rest belongs in docs/"


#: The golden files the documentation's tables are drawn from, and the results each is
#: written from (``python -m harness.report.doctables INPUT --figures GOLDEN``; the groups'
#: by ``python tests/harness/test_paper_suite.py PAPER_SUMMARY ROBUSTNESS_SUMMARY``).
GOLDEN_FILES = {
    "paper_golden.json": "runs/paper/summary.json (the single runs)",
    "groups_golden.json": "runs/paper/summary.json runs/robustness/summary.json",
    "sensitivity_golden.json": "harness regress --suite sensitivity: runs/sensitivity/summary.json",
    "adaptation_golden.json": "harness adaptation: runs/hq/adaptation.json",
    "benchmark_golden.json": "harness benchmark --quick: runs/benchmark/results.json",
    "benchmark_full_golden.json": "harness benchmark: runs/benchmark-full/results.json",
}


def test_generated_tables_are_what_the_golden_summary_renders() -> None:
    """Every generated table of docs/ is what the golden files render; the golden files are
    kept equal to fresh flights by slow tests (tests/harness/test_paper_suite.py,
    tests/harness/test_doc_goldens.py), so a figure the docs cite that the runs no longer
    produce fails."""
    data = ROOT / "tests/harness/data"
    golden = read_figures([str(data / name) for name in GOLDEN_FILES])
    pages = sorted((ROOT / "docs").glob("*.md"))
    found = set()
    for page in pages:
        text = page.read_text(encoding="utf-8")
        found |= set(blocks(text))
        assert blocks(render_page(text, golden)) == blocks(text), (
            f"{page.name}: regenerate with python -m harness.report.doctables "
            "runs/paper/summary.json runs/robustness/summary.json runs/sensitivity/summary.json "
            "runs/hq/adaptation.json runs/benchmark/results.json "
            "runs/benchmark-full/results.json " + str(page.relative_to(ROOT)))
    assert found == set(TABLES)  # every table is in a page, and only these
