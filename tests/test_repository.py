"""The repository's own references point into the repository (issue 10).

Expected: no text file of the product (code, tests, documents, robot files, studies) cites the
team's notebook outside the repository (its file name, or the sibling folder that holds it),
and every
``docs/physics.md §N`` names a section that docs/physics.md has (its ``## §N`` headings).
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCANNED = ("explorer", "tests", "docs", "configs", "studies", "README.md", "pyproject.toml")
SUFFIXES = {".py", ".md", ".yaml", ".yml", ".toml", ".csv", ".txt"}


def _texts():
    for name in SCANNED:
        path = ROOT / name
        files = [path] if path.is_file() else sorted(path.rglob("*"))
        for file in files:
            if file.is_file() and file.suffix in SUFFIXES and "__pycache__" not in file.parts:
                yield file, file.read_text(encoding="utf-8")


def test_no_reference_leaves_the_repository():
    """No product file names the notebook outside the repository (this file excepted)."""
    # spelt in two pieces, so that this file does not cite what it looks for
    outside = re.compile("PHYSICS" + r"\.md|\.\./" + "shared")
    found = [
        f"{file.relative_to(ROOT)}:{text[: m.start()].count(chr(10)) + 1}"
        for file, text in _texts()
        if file != Path(__file__).resolve()
        for m in outside.finditer(text)
    ]
    assert found == []


def test_physics_sections_cited_exist():
    """Every ``docs/physics.md §N`` cited names one of the document's ``## §N`` headings."""
    headings = (ROOT / "docs" / "physics.md").read_text(encoding="utf-8")
    sections = set(re.findall(r"^## §(\d+)", headings, flags=re.M))
    assert len(sections) >= 10
    cited = re.compile(r"docs/physics\.md §(\d+)")
    missing = [
        f"{file.relative_to(ROOT)}: §{m.group(1)}"
        for file, text in _texts()
        for m in cited.finditer(text)
        if m.group(1) not in sections
    ]
    assert missing == []
