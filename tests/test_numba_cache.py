"""numba's cache of explorer's kernels follows their source (explorer/_numba_cache.py).

numba checks only the file of each cached function, not those of the functions compiled into
it; the first test shows that on a two-file package (the reason for a folder per source), the
others that explorer's folder changes with its kernels' source, holds every kernel, leaves a
user's own cache setting alone, and falls back safely.
"""

import importlib
import json
import os
import pkgutil
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from numba.core.dispatcher import Dispatcher

import explorer
from explorer import _numba_cache

PACKAGE = Path(explorer.__file__).resolve().parent


def _run(code, cwd, **env):
    # no .pyc: Python's own cache would miss an edit within the same second
    base = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    base.update(PYTHONDONTWRITEBYTECODE="1", **env)
    out = subprocess.run([sys.executable, "-c", code], cwd=cwd, env=base, check=True,
                         capture_output=True, text=True)
    return out.stdout.strip(), out.stderr


@pytest.mark.slow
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
    cache = str(tmp_path / "cache")
    assert _run(code, tmp_path, NUMBA_CACHE_DIR=cache)[0] == "1.0"
    (pkg / "b.py").write_text((pkg / "b.py").read_text().replace("1.0", "2.0"))
    assert _run(code, tmp_path, NUMBA_CACHE_DIR=cache)[0] == "1.0"       # stale
    fresh = str(tmp_path / "other")
    assert _run(code, tmp_path, NUMBA_CACHE_DIR=fresh)[0] == "2.0"       # a new folder


def test_cache_folder_follows_the_kernels_source(tmp_path):
    """A copy of the package hashes as the package; a file's time does not count, one
    changed character of a kernel module does, and so does a new kernel module; a module
    outside the kernel folders (the command line) does not."""
    copy = tmp_path / "explorer"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    before = _numba_cache.source_hash(copy)
    assert before == _numba_cache.source_hash()
    target = copy / "solvers" / "feasibility.py"
    target.touch()
    assert _numba_cache.source_hash(copy) == before
    cli = copy / "cli.py"
    cli.write_text(cli.read_text() + "\n")
    assert _numba_cache.source_hash(copy) == before
    target.write_text(target.read_text() + "\n")
    changed = _numba_cache.source_hash(copy)
    assert changed != before
    (copy / "physics" / "extra.py").write_text("")
    assert _numba_cache.source_hash(copy) not in (before, changed)
    (copy / "physics" / ".#lock.py").symlink_to(copy / "nowhere")   # an editor's lock link
    assert _numba_cache.source_hash(copy) != before


def test_every_kernel_is_cached_in_the_folder_of_its_source():
    """Every cached numba function of every module of explorer lies in a kernel folder
    (KERNEL_FOLDERS, the hashed ones), imports nothing else of the package that is compiled,
    and has its cache in the folder of this source."""
    for info in pkgutil.walk_packages([str(PACKAGE)], "explorer."):
        if info.name != "explorer.__main__":
            importlib.import_module(info.name)
    folder = str(_numba_cache.cache_dir())
    kernels = 0
    for name, module in list(sys.modules.items()):
        if not name.startswith("explorer."):
            continue
        for value in vars(module).values():
            if not isinstance(value, Dispatcher) or value.py_func.__module__ != name:
                continue
            cache = getattr(value, "_cache", None)
            path = getattr(cache, "_cache_path", None)
            if path is None:
                continue
            kernels += 1
            assert name.split(".")[1] in _numba_cache.KERNEL_FOLDERS, name
            assert Path(path).is_relative_to(folder), (name, value.py_func.__name__, path)
    assert kernels > 100


def test_import_leaves_numba_its_own_folder(tmp_path):
    """In a fresh process: after ``import explorer`` numba's cache folder is what it was
    (the user's $NUMBA_CACHE_DIR here), while explorer's kernels sit in <it>/<hash>."""
    code = ("import json, numba.core.config as c; import explorer; "
            "from explorer.solvers.feasibility import _max_1d; "
            "print(json.dumps([c.CACHE_DIR, _max_1d._cache._cache_path]))")
    out, _ = _run(code, tmp_path, NUMBA_CACHE_DIR=str(tmp_path / "user"))
    numba_dir, kernel = json.loads(out)
    assert numba_dir == str(tmp_path / "user")
    assert Path(kernel).is_relative_to(tmp_path / "user" / _numba_cache.source_hash())


def test_unusable_cache_home_falls_back_to_a_private_folder(tmp_path):
    """XDG_CACHE_HOME under a regular file: the import warns and caches in a private
    temporary folder (mode 0700), never in a shared, predictable one."""
    blocker = tmp_path / "file"
    blocker.write_text("")
    code = ("import json, os, explorer; "
            "from explorer.solvers.feasibility import _max_1d; "
            "p = _max_1d._cache._cache_path; "
            "print(json.dumps([p, oct(os.stat(os.path.dirname(p)).st_mode & 0o777)]))")
    out, err = _run(code, tmp_path, XDG_CACHE_HOME=str(blocker / "cache"),
                    TMPDIR=str(tmp_path))
    path, mode = json.loads(out)
    assert "numba cache folder" in err
    assert Path(path).is_relative_to(tmp_path) and "cdpr-explorer-numba-" in path
    assert mode == "0o700"
