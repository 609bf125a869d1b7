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


def _is_private(name):
    return name.startswith("_") and not name.startswith("__")


def _private_reaches(file, source=None):
    """The other modules' ``_private`` names that ``file`` imports or reads as attributes.

    ``source`` (default: the file's text) is read as if it stood at ``file``.

    ``from X import _name`` where ``_name`` is not itself a module, and ``mod._name`` where
    ``mod`` is an explorer module that ``file`` imported (``from . import mod``, ``import
    explorer.mod as mod``).
    """
    found = []
    modules = set()         # names bound to explorer modules in this file
    tree = ast.parse(file.read_text(encoding="utf-8") if source is None else source)
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "explorer":
                    modules.add(alias.asname or alias.name.split(".")[0])
        if not isinstance(node, ast.ImportFrom):
            continue
        if node.level == 0:
            if not (node.module or "").startswith("explorer"):
                continue
            base = ROOT
        else:
            base = file.parent
            for _ in range(node.level - 1):
                base = base.parent
        if node.module:
            base = base.joinpath(*node.module.split("."))
        for alias in node.names:
            name = alias.name
            is_module = (base / f"{name}.py").exists() or (base / name).is_dir()
            if is_module:
                modules.add(alias.asname or name)
            elif _is_private(name):
                found.append(f"{file.relative_to(ROOT)}: {name}")
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and _is_private(node.attr) and \
                isinstance(node.value, ast.Name) and node.value.id in modules:
            found.append(f"{file.relative_to(ROOT)}: {node.value.id}.{node.attr}")
    return found


def test_no_private_name_imported_from_another_module():
    """Issue 10: no module imports another module's ``_private`` name or reads one as an
    attribute of an imported module (importing private modules is fine)."""
    found = [hit for file in sorted((ROOT / "explorer").rglob("*.py"))
             for hit in _private_reaches(file)]
    assert found == []


def test_the_private_name_check_finds_each_kind_of_reach():
    """The check above finds a planted ``from .x import _y``, ``from explorer.x import _y``
    and ``x._y`` after ``from . import x``, and passes ``from explorer.solvers import
    _kernel`` (a module) and a module's own ``_name``."""
    where = ROOT / "explorer" / "probe.py"       # resolved against the real tree
    cases = {"from .solvers.tolerances import _missing\n": 1,
             "from explorer.solvers.tolerances import _missing\n": 1,
             "from .solvers import tension\nx = tension._weights\n": 1,
             "import explorer.solvers.tension as t\nx = t._weights\n": 1,
             "from explorer.solvers import _kernel\n": 0,
             "from .solvers import _kernel\n": 0,
             "_own = 1\nx = _own\n": 0}
    for source, hits in cases.items():
        found = _private_reaches(where, source)
        assert len(found) == hits, (source, found)
