"""Split a kernel family's first compile between two processes.

In a fresh environment the first solve compiles one family of the pose loop
(:func:`explorer.solvers._kernel._solve_poses` specialised for the robot's kind): 16-18 s
here for the camera robot, 26-30 s with its ground, nearly all of it numba's type inference and
LLVM, in one thread. Numba compiles each function the pose loop calls when its type
inference reaches the call, and caches it on disk (``cache=True``); a process that reaches a
function another has cached loads it instead (its bitcode comes with it, so it is still
inlined). So two workers that each compile the whole family do the same work side by side,
while one that first compiles the *last* callees the family reaches, from the end, leaves
the other to find them cached: the family is ready on both in about two thirds of the time
(10.7-11.7 s against 17.5 s for the camera robot; 18-19 s against 26-30 s with its ground).

The callees and their argument types are known only once the family has been compiled, so
they are recorded beforehand, per family (keyed by the pose loop's own argument types), in
``_precompile_hints.json`` beside this module, by ``tests/data/make_precompile_hints.py``
(which says how; a test checks the hints against a fresh compile). A hint that no longer
matches the code costs its compile and nothing else: the family compiles as it would
without it. A worker arms this module (:func:`arm`) before its first solve; the kernel's
driver calls :func:`before_first_call` with the pose loop's arguments just before it calls
the pose loop, which then compiles the second half of that family's callees (by their
recorded compile time), last first.

A process on its own (``explorer solve``, ``explorer check``, a notebook) has no second
worker, so at its first compile of a family that is neither in memory nor in the disk cache
it starts a helper process (:func:`start_helper`) that compiles that second half while it
compiles the first: 10.6-11.3 s against 16.8-17.2 s for the camera robot without its
ground, 17.3-17.6 s against 25.8-28.9 s over it, here.
The helper is stopped once that compile is done (:func:`stop_helpers`). A cluster's
workers start none (:func:`no_helper`; they split their compile between themselves), nor
does any process that multiprocessing started, a process that sets
``EXPLORER_COMPILE_HELPER=0`` (the test suite does, so that its processes do not compete
with each other's helpers), one allowed a single core, or one whose numba cache is a private
temporary folder (explorer/_numba_cache.py).
"""

from __future__ import annotations

import importlib
import json
import os
import subprocess
import sys
from pathlib import Path

__all__ = ["HELPER_ENV", "HINTS", "arm", "before_first_call", "compile_tail", "describe_type",
           "family_key", "no_helper", "parse_type", "start_helper", "stop_helpers"]

#: the recorded callees per family: ``{family key: [[module, name, [argument types
#: (describe_type)], seconds], ...]}`` in the order the family's compile reached them
HINTS = Path(__file__).with_name("_precompile_hints.json")

#: set to ``0``, a lone process starts no helper at its first compile
HELPER_ENV = "EXPLORER_COMPILE_HELPER"

_armed = False
_helper = True
#: the helpers this process started (kept, so that they are not reported as left running)
helpers: list = []


def arm() -> None:
    """Compile the second half of the next family's callees before its pose loop compiles."""
    global _armed
    _armed = True


def no_helper() -> None:
    """Start no helper at this process's first compile (a cluster's worker: see :func:`arm`)."""
    global _helper
    _helper = False


def family_key(dispatcher, args) -> str:
    """Return a family's key: the numba types of the pose loop's arguments, as text."""
    return str(tuple(dispatcher.typeof_pyval(a) for a in args))


def before_first_call(dispatcher, args) -> int:
    """Split this process's first compile of a family; returns the callees compiled here.

    ``dispatcher`` is the pose loop, ``args`` what it is about to be called with. Armed
    (:func:`arm`), it compiles the second half of the family's recorded callees, last first,
    and disarms. Otherwise, the first time it is called in a lone process (module notes), it
    starts a helper process that does so, when the family has hints and is neither in
    memory nor in the disk cache. Nothing happens when this process has the family already;
    with the family in the disk cache, its callees load from there in milliseconds.
    """
    global _armed, _helper
    if not (_armed or _helper):
        return 0
    armed, helper = _armed, _helper
    _armed = _helper = False                   # one first compile each
    signature = tuple(dispatcher.typeof_pyval(a) for a in args)
    if signature in dispatcher.overloads:
        return 0
    key = str(signature)                         # family_key's text
    if armed:
        return compile_tail(key)
    if (helper and _cores() > 1 and _helper_wanted() and _shared_cache(dispatcher)
            and _tail(key, HINTS) and not _cached(dispatcher, signature)):
        try:
            start_helper(key, HINTS)
        except OSError:                          # no process to be had: compile alone
            pass
    return 0


def stop_helpers() -> None:
    """Stop this process's helpers: called once the family they help has compiled here.

    What a helper still compiles is of no use then, and it would take a core from what
    this process does next; numba writes each cache file to a temporary name and renames
    it, so stopping it leaves no half-written entry.
    """
    while helpers:
        process = helpers.pop()
        if process.poll() is None:
            process.terminate()
            try:
                process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()


def _cores() -> int:
    """Return the cores this process may run on (its affinity, where the system has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def _helper_wanted() -> bool:
    """Return False where the environment turns helpers off, or in a child process.

    ``EXPLORER_COMPILE_HELPER`` set to 0, false, no or off; a process that multiprocessing
    started (a dask worker, a pool's worker) runs beside others that keep the cores busy.
    """
    import multiprocessing

    if os.environ.get(HELPER_ENV, "").strip().lower() in ("0", "false", "no", "off"):
        return False
    return multiprocessing.parent_process() is None


def _shared_cache(dispatcher) -> bool:
    """Return True when ``dispatcher`` caches in explorer's shared folder.

    Not in a private temporary folder (explorer/_numba_cache.py, where the shared one cannot
    be made): a helper would compile into a folder of its own, of no use here.
    """
    from .. import _numba_cache

    folder = _numba_cache.cache_dir()
    try:
        path = Path(dispatcher.stats.cache_path).resolve()
    except Exception:
        return False
    if folder is None:
        return False
    folder = folder.resolve()
    return path == folder or folder in path.parents


def _tail(key: str, hints_path: Path) -> list:
    """Return the hints of the second half of ``key``'s recorded compile time, last first."""
    try:
        hints = [h for h in json.loads(Path(hints_path).read_text()).get(key, [])
                 if isinstance(h, list) and len(h) == 4 and isinstance(h[3], (int, float))]
    except (OSError, ValueError, AttributeError):
        return []                                 # no hints file, or not one of ours
    total = sum(h[3] for h in hints)
    tail, seconds = [], 0.0
    for h in reversed(hints):                    # from the end, up to half the time
        if seconds + h[3] > total / 2:
            break
        seconds += h[3]
        tail.append(h)
    return tail


def compile_tail(key: str, hints_path=None) -> int:
    """Compile (or load) the second half of family ``key``'s recorded callees, last first.

    ``hints_path`` defaults to :data:`HINTS`. Hints that no longer resolve or no longer type
    are skipped. Returns the number of callees compiled or loaded.
    """
    done = 0
    for module, name, types, _ in _tail(key, HINTS if hints_path is None else hints_path):
        try:
            callee = getattr(importlib.import_module(module), str(name))
            callee_signature = tuple(parse_type(t) for t in types)
        except (ImportError, AttributeError, ValueError, TypeError):
            continue                             # a stale hint: the family compiles anyway
        try:
            callee.compile(callee_signature)
        except Exception:                        # types the code no longer takes: stale too
            continue
        done += 1
    return done


def _cached(dispatcher, signature) -> bool:
    """Return True when numba's disk cache holds ``dispatcher`` compiled for ``signature``.

    Reads the cache's index only, as numba itself does before it loads an entry (numba's
    ``Cache._index_key`` and ``IndexDataCacheFile._load_index``); where those are not there
    (another numba), True: no helper is started.
    """
    try:
        cache = dispatcher._cache
        key = cache._index_key(signature, dispatcher.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except Exception:
        return True


def start_helper(key: str, hints_path=None) -> subprocess.Popen:
    """Start a process that runs :func:`compile_tail` for ``key`` and exits; return it.

    It writes to the same disk cache (it imports explorer as this process did), prints
    nothing, starts no helper of its own and takes SIGINT with this process's group.
    """
    # this process's explorer first on the path, not one in the working folder
    code = ("import sys; sys.path.insert(0, sys.argv[1]); "
            "from explorer.solvers.precompile import compile_tail; "
            "compile_tail(sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else None)")
    root = str(Path(__file__).resolve().parents[2])
    argv = [sys.executable, "-c", code, root, key] + (
        [] if hints_path is None else [str(hints_path)])
    process = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL, env={**os.environ, HELPER_ENV: "0"})
    helpers.append(process)
    return process


def describe_type(numba_type):
    """Return a numba type as JSON data that :func:`parse_type` reads back.

    A named tuple (the kernel's work arrays) is ``{"namedtuple": "module.Class", "uni":
    bool, "fields": [...]}``; any other type its ``repr``. Raises ValueError for a type that
    does not read back.
    """
    from numba.core import types

    if isinstance(numba_type, (types.NamedTuple, types.NamedUniTuple)):
        cls = numba_type.instance_class
        return {"namedtuple": f"{cls.__module__}.{cls.__qualname__}",
                "uni": isinstance(numba_type, types.NamedUniTuple),
                "fields": [describe_type(t) for t in numba_type.types]}
    text = repr(numba_type)
    if parse_type(text) != numba_type:
        raise ValueError(f"not a numba type this module reads back: {text!r}")
    return text


def parse_type(data):
    """Return the numba type that :func:`describe_type` gave as ``data``.

    Arrays, scalars, none and bool from their ``repr``; named tuples from their class and
    fields. Raises ValueError for anything else.
    """
    from numba.core import types

    if isinstance(data, dict):
        try:
            module, _, name = data["namedtuple"].rpartition(".")
            cls = getattr(importlib.import_module(module), name)
            fields = [parse_type(f) for f in data["fields"]]
        except (KeyError, ImportError, AttributeError) as exc:
            raise ValueError(f"not a named tuple type this module reads: {data!r}") from exc
        if data.get("uni"):
            return types.NamedUniTuple(fields[0], len(fields), cls)
        return types.NamedTuple(fields, cls)
    text = data
    names = {name: getattr(types, name) for name in ("float64", "int64", "none", "boolean",
                                                      "Array", "UniTuple", "int32", "int8")}
    names["bool"] = types.boolean
    try:
        # the hints file's own text, with no builtins and only these names in reach
        value = eval(text, {"__builtins__": {}, "False": False, "True": True}, names)
    except Exception as exc:            # the text is not one of the types named above
        raise ValueError(f"not a numba type this module parses: {text!r}") from exc
    if not isinstance(value, types.Type) or repr(value) != text:
        raise ValueError(f"not a numba type this module parses: {text!r}")
    return value
