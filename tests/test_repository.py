"""The repository's own references point into the repository, and its modules stay small (issue 10).

Expected: no text file of the product (code, tests, documents, robot files, studies) cites the
team's notebook outside the repository (its file name, or the sibling folder that holds it),
and every
``docs/physics.md §N`` names a section that docs/physics.md has (its ``## §N`` headings).
Issue 10 also asks that no module of ``explorer/`` be over 900 lines and that no module reach
into another's private names.
"""

from __future__ import annotations

import ast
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


def test_no_module_over_900_lines():
    """Issue 10's bound: no module of explorer/ has more than 900 lines."""
    long = {str(f.relative_to(ROOT)): n for f in sorted((ROOT / "explorer").rglob("*.py"))
            if (n := len(f.read_text(encoding="utf-8").splitlines())) > 900}
    assert long == {}


def test_no_private_name_imported_from_another_module():
    """Issue 10: no module imports another module's ``_private`` name (modules are fine)."""
    found = []
    for file in sorted((ROOT / "explorer").rglob("*.py")):
        for node in ast.walk(ast.parse(file.read_text(encoding="utf-8"))):
            if not isinstance(node, ast.ImportFrom):
                continue
            base = file.parent
            for _ in range(max(node.level - 1, 0)):
                base = base.parent
            if node.module:
                base = base.joinpath(*node.module.split("."))
            for alias in node.names:
                name = alias.name
                is_module = (base / f"{name}.py").exists() or (base / name).is_dir()
                if name.startswith("_") and not name.startswith("__") and not is_module:
                    found.append(f"{file.relative_to(ROOT)}: {name}")
    assert found == []
