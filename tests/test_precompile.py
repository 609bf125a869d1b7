"""The split first compile (explorer.solvers.precompile) and its recorded hints."""

import importlib
import json
import os
import subprocess
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

import numba
import numpy as np
import pytest

from explorer.solvers import precompile, solve_tensions
from explorer.study import load_robot

from .conftest import CONFIG_CAMERA_ROBOT, ROOT


def _hints():
    return json.loads(precompile.HINTS.read_text())


def test_every_hint_names_a_compiled_function_and_reads_back():
    """Each recorded callee is a numba dispatcher of the explorer, and each argument type
    reads back to a numba type that describes itself as recorded (tests/data/
    make_precompile_hints.py wrote them with describe_type)."""
    hints = _hints()
    assert len(hints) >= 6
    for key, callees in hints.items():
        assert callees, key
        for module, name, types, seconds in callees:
            assert module.startswith("explorer.") and seconds >= 0
            callee = getattr(importlib.import_module(module), name)
            assert isinstance(callee, numba.core.registry.CPUDispatcher), (module, name)
            for t in types:
                assert precompile.describe_type(precompile.parse_type(t)) == t


def test_the_hints_cover_the_paper_robot_families(monkeypatch):
    """The family keys the kernel computes at run time for the paper's camera robot, with
    and without its ground (the quick start's study and the benchmarks), are keys of the
    hints file: the recorder's key (the types numba compiled the pose loop for) and the
    run time's (the types of the arguments it is called with) agree."""
    keys = []
    monkeypatch.setattr(precompile, "before_first_call",
                        lambda dispatcher, args: keys.append(
                            precompile.family_key(dispatcher, args)))
    robot = load_robot(CONFIG_CAMERA_ROBOT)
    for r in (robot, replace(robot, environment=None)):
        solve_tensions(r, np.array([[50.0, 45.0, 10.0]]))
    assert len(keys) == 2 and keys[0] != keys[1]
    hints = _hints()
    assert all(k in hints for k in keys)


def test_an_armed_process_compiles_the_last_half_last_first(tmp_path, monkeypatch):
    """Armed, before_first_call compiles the callees of the second half of the recorded
    compile time, from the end, skips hints that no longer resolve or no longer type, and
    disarms; unarmed,
    or for a family without hints, it does nothing. On small functions written here."""
    code = tmp_path / "tiny_kernels.py"
    code.write_text("import numba\n"
                    "@numba.njit\ndef a(x):\n    return x + 1.0\n"
                    "@numba.njit\ndef b(x):\n    return x * 2.0\n"
                    "@numba.njit\ndef c(x):\n    return x - 3.0\n"
                    "@numba.njit\ndef loop(x):\n    return a(x) + b(x) + c(x)\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    import tiny_kernels as k

    args = (1.0,)
    key = precompile.family_key(k.loop, args)
    hints = tmp_path / "hints.json"
    hints.write_text(json.dumps({key: [["tiny_kernels", "a", ["float64"], 2.0],
                                       ["tiny_kernels", "b", ["float64"], 0.5],
                                       ["tiny_kernels", "gone", ["float64"], 0.2],
                                       ["tiny_kernels", "c", ["float64", "float64"], 0.1],
                                       ["tiny_kernels", "c", ["float64"], 0.9]]}))
    monkeypatch.setattr(precompile, "HINTS", hints)
    assert precompile.before_first_call(k.loop, args) == 0          # not armed
    precompile.arm()
    # 3.7 s in all: from the end c, c with two arguments and "gone" (both stale) and b fit
    # in half of it (1.7 s); a does not
    assert precompile.before_first_call(k.loop, args) == 2
    assert [len(f.signatures) for f in (k.a, k.b, k.c)] == [0, 1, 1]
    assert precompile.before_first_call(k.loop, args) == 0          # disarmed
    precompile.arm()
    assert precompile.before_first_call(k.loop, (1,)) == 0          # another family
    assert k.loop(1.0) == (2.0 + 2.0 - 2.0)


_TINY = ("import numba\n"
         "@numba.njit(cache=True)\ndef a(x):\n    return x + 1.0\n"
         "@numba.njit(cache=True)\ndef b(x):\n    return x * 2.0\n"
         "@numba.njit(cache=True)\ndef c(x):\n    return x - 3.0\n"
         "@numba.njit(cache=True)\ndef loop(x):\n    return a(x) + b(x) + c(x)\n")


def _tiny_family(tmp_path, monkeypatch, name):
    """Cached small kernels in module ``name`` and hints for their family (a 2 s, b and c)."""
    (tmp_path / f"{name}.py").write_text(_TINY)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(
        [str(tmp_path)] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
    # the processes started here cache these functions where this one does (conftest.py
    # points numba at explorer's folder; they import explorer, which leaves numba's own),
    # and that folder counts as explorer's shared one
    monkeypatch.setenv("NUMBA_CACHE_DIR", numba.config.CACHE_DIR)
    from explorer import _numba_cache

    monkeypatch.setattr(_numba_cache, "cache_dir", lambda: Path(numba.config.CACHE_DIR))
    k = importlib.import_module(name)
    key = precompile.family_key(k.loop, (1.0,))
    hints = tmp_path / "hints.json"
    hints.write_text(json.dumps({key: [[name, "a", ["float64"], 2.0],
                                       [name, "b", ["float64"], 0.5],
                                       [name, "c", ["float64"], 0.9]]}))
    monkeypatch.setattr(precompile, "HINTS", hints)
    return k


def test_a_lone_process_has_a_helper_compile_the_last_half(tmp_path, monkeypatch):
    """A lone process's first compile of a family with hints, in neither memory nor the disk
    cache, starts one helper process, which compiles the last half of the recorded callees
    (c and b: 1.4 of 3.4 s) into the disk cache, where this process then finds them; a
    itself compiles. The helper is quiet and exits 0. On small functions written here."""
    k = _tiny_family(tmp_path, monkeypatch, "tiny_helped")
    monkeypatch.delenv(precompile.HELPER_ENV, raising=False)
    monkeypatch.setattr(precompile, "_helper", True)
    monkeypatch.setattr(precompile, "helpers", [])
    signature = (numba.float64,)
    assert not precompile._cached(k.loop, signature)
    assert precompile.before_first_call(k.loop, (1.0,)) == 0
    [helper] = precompile.helpers
    assert helper.wait(timeout=120) == 0
    assert k.loop(1.0) == 2.0 + 2.0 - 2.0
    assert sum(k.b.stats.cache_hits.values()) == sum(k.c.stats.cache_hits.values()) == 1
    assert sum(k.a.stats.cache_misses.values()) == 1
    assert precompile._cached(k.loop, signature)          # loop saved itself once compiled
    # a second one, stopped at once (as the kernel does once its family has compiled): it is
    # terminated and reaped
    helper = precompile.start_helper(precompile.family_key(k.loop, (1.0,)), precompile.HINTS)
    precompile.stop_helpers()
    assert helper.returncode is not None and precompile.helpers == []


def test_no_helper_for_a_worker_a_second_family_or_the_switch(tmp_path, monkeypatch):
    """No helper is started by a cluster's worker (no_helper, which warm_up calls, and the
    embedded cluster's preload: tests/test_study.py), after a process's first compile, with
    EXPLORER_COMPILE_HELPER=0 or off, in a process that multiprocessing started, with one
    core, where the cache is not explorer's shared folder, or for a family in the disk
    cache (a process compiled it before) or without hints."""
    from types import SimpleNamespace

    from explorer.runner import tasks

    k = _tiny_family(tmp_path, monkeypatch, "tiny_unhelped")
    monkeypatch.delenv(precompile.HELPER_ENV, raising=False)
    monkeypatch.setattr(precompile, "helpers", [])
    monkeypatch.setattr(precompile, "_helper", True)
    monkeypatch.setattr(tasks, "solve_tensions", lambda *a, **kw: None)
    monkeypatch.setattr(tasks, "write_chunk", lambda *a, **kw: None)
    monkeypatch.setattr(tasks, "study_chunk_table", lambda *a, **kw: None)
    tasks.warm_up(None, ["tcp://a"], SimpleNamespace(address="tcp://a"))   # a worker
    precompile.before_first_call(k.loop, (1.0,))
    monkeypatch.setattr(precompile, "_helper", True)
    precompile.before_first_call(k.loop, (1.0,))          # the first family: ...
    precompile.before_first_call(k.loop, (1.0,))          # ... then no more
    assert len(precompile.helpers) == 1
    precompile.helpers[0].wait(timeout=120)
    monkeypatch.setattr(precompile, "_helper", True)
    monkeypatch.setenv(precompile.HELPER_ENV, "0")
    precompile.before_first_call(k.loop, (1.0,))
    monkeypatch.delenv(precompile.HELPER_ENV)
    subprocess.run([sys.executable, "-c", "import tiny_unhelped as k; k.loop(1.0)"],
                   check=True)                                # loop in the disk cache
    for args in ((1.0,), (1,)):                           # cached; no hints
        monkeypatch.setattr(precompile, "_helper", True)
        precompile.before_first_call(k.loop, args)
    assert len(precompile.helpers) == 1
    assert precompile._helper_wanted()
    for value in ("0", "off", "False"):
        monkeypatch.setenv(precompile.HELPER_ENV, value)
        assert not precompile._helper_wanted()
    monkeypatch.delenv(precompile.HELPER_ENV)
    import multiprocessing

    monkeypatch.setattr(multiprocessing, "parent_process", lambda: object())
    assert not precompile._helper_wanted()
    monkeypatch.setattr(precompile.os, "sched_getaffinity", lambda pid: {0})
    assert precompile._cores() == 1
    from explorer import _numba_cache

    monkeypatch.setattr(_numba_cache, "cache_dir", lambda: tmp_path / "elsewhere")
    assert not precompile._shared_cache(k.loop)


@pytest.mark.slow
def test_the_hints_of_the_paper_study_family_are_current():
    """A fresh compile of the paper robot's family (its ground included, min-variance: the
    quick start's study), recorded as tests/data/make_precompile_hints.py records it, gives
    the stored hints: the same callees, in the same order, with the same argument types
    (compile times aside). Fails when a kernel change leaves the hints stale; regenerate
    them with that script."""
    with tempfile.TemporaryDirectory() as cache:
        done = subprocess.run(
            [sys.executable, str(ROOT / "tests" / "data" / "make_precompile_hints.py"),
             "--case", "liu_qiu_2015_camera_robot.yaml", "True", "min-variance"],
            check=True, capture_output=True, text=True, cwd=ROOT,
            env={**os.environ, "NUMBA_CACHE_DIR": cache})
    key, callees = json.loads(done.stdout.splitlines()[-1])
    stored = _hints()[key]
    assert [c[:3] for c in callees] == [c[:3] for c in stored]


def test_warm_up_arms_the_second_worker_alone(monkeypatch):
    """Of the workers that warm up together, the second in sorted address order arms the
    split (and compiles the last callees first); the others, a lone worker and a call
    without addresses (an existing cluster's late joiner) do not."""
    from types import SimpleNamespace

    from explorer.runner import tasks

    armed = []
    monkeypatch.setattr(tasks.precompile, "arm", lambda: armed.append(True))
    addresses = ["tcp://127.0.0.1:4003", "tcp://127.0.0.1:4001", "tcp://127.0.0.1:4002"]
    calls = {a: tasks.warm_up(None, addresses, SimpleNamespace(address=a)) for a in addresses}
    assert all(calls.values())
    assert len(armed) == 1
    armed.clear()
    tasks.warm_up(None, addresses, SimpleNamespace(address="tcp://127.0.0.1:4002"))
    assert armed == [True]                          # the second of 4001, 4002, 4003
    armed.clear()
    tasks.warm_up(None, addresses[:1], SimpleNamespace(address=addresses[0]))
    tasks.warm_up(None)
    assert armed == []
