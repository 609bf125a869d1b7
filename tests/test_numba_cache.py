"""numba's cache follows the package's source (explorer/_numba_cache.py).

numba checks only the file of each cached function, not those of the functions compiled into
it; the first test shows that on a two-file package (the reason for the folder per source),
the others that explorer's folder changes with any source and is the one numba writes to.
"""

import shutil
import subprocess
import sys
from pathlib import Path

import numba.core.config

import explorer
from explorer import _numba_cache

PACKAGE = Path(explorer.__file__).resolve().parent


def _run(code, cwd, env_dir):
    # no .pyc: Python's own cache would miss an edit within the same second
    env = {"PATH": "/usr/bin:/bin", "NUMBA_CACHE_DIR": str(env_dir),
           "PYTHONDONTWRITEBYTECODE": "1"}
    out = subprocess.run([sys.executable, "-c", code], cwd=cwd, env=env, check=True,
                         capture_output=True, text=True)
    return out.stdout.strip()


def test_numba_cache_misses_a_changed_callee(tmp_path):
    """The hazard itself: f in a.py calls g in b.py, both cached; after b.py changes, f
    still returns the old g's value (numba 0.68 here). If numba ever tracks callees this
    test fails, and explorer/_numba_cache.py may go."""
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "b.py").write_text("import numba\n@numba.njit(cache=True)\ndef g():\n"
                              "    return 1.0\n")
    (pkg / "a.py").write_text("import numba\nfrom .b import g\n@numba.njit(cache=True)\n"
                              "def f():\n    return g() + 0.0\n")
    code = "from pkg.a import f; print(f())"
    assert _run(code, tmp_path, tmp_path / "cache") == "1.0"
    (pkg / "b.py").write_text((pkg / "b.py").read_text().replace("1.0", "2.0"))
    assert _run(code, tmp_path, tmp_path / "cache") == "1.0"      # stale
    assert _run(code, tmp_path, tmp_path / "other") == "2.0"      # a new folder: fresh


def test_cache_folder_follows_the_source(tmp_path):
    """A copy of the package hashes as the package; a file's time does not count, one
    changed character does, and so does a new module."""
    copy = tmp_path / "explorer"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    before = _numba_cache.source_hash(copy)
    assert before == _numba_cache.source_hash()
    target = copy / "solvers" / "feasibility.py"
    target.touch()
    assert _numba_cache.source_hash(copy) == before
    target.write_text(target.read_text() + "\n")
    changed = _numba_cache.source_hash(copy)
    assert changed != before
    (copy / "extra.py").write_text("")
    assert _numba_cache.source_hash(copy) not in (before, changed)


def test_explorer_points_numba_at_its_folder():
    """After ``import explorer`` numba writes to the folder of this source, under
    NUMBA_CACHE_DIR when set, and a compiled kernel's cache path lies in it."""
    from explorer.solvers.feasibility import _max_1d

    folder = _numba_cache.cache_dir()
    assert folder.name == _numba_cache.source_hash()
    assert Path(numba.core.config.CACHE_DIR).name == folder.name   # folder, or the fallback
    _max_1d(30.0, 10.0, 5.0, None, 0.1, 1.0, 100.0, 1000.0)
    assert Path(_max_1d._cache._cache_path).is_relative_to(numba.core.config.CACHE_DIR)
