"""What runs on a worker: one task solves its rows and writes its own file.

A task returns only its summary (rows, figures per design and model, seconds), which is also
stored in its file's metadata, so that the driver holds summaries, never rows.
"""

from __future__ import annotations

import time
from pathlib import Path

from ..solvers import precompile, solve_tensions
from ..storage.study_tables import chunk_path, study_chunk_table, write_chunk
from ..study.spec import Study
from . import faults
from .paths import solve_path, solve_required
from .plan import chunk_segments, trajectory_chunk_id
from .summaries import merge, reduce_rows

__all__ = ["retain_freed_memory", "solve_chunk", "solve_trajectory", "warm_up"]

# glibc's mallopt parameters (malloc.h)
_M_TRIM_THRESHOLD = -1
_M_MMAP_THRESHOLD = -3
#: blocks up to this size come from the heap (glibc's own ceiling for its sliding
#: threshold, DEFAULT_MMAP_THRESHOLD_MAX on 64-bit systems); larger ones are mapped and
#: handed back when freed
_MMAP_THRESHOLD = 32 * 1024 * 1024
#: free memory at the top of a heap is handed back beyond this: what a worker keeps stays
#: far under dask's pause fraction of its memory limit (80 %), which it leaves only when
#: its memory falls
_TRIM_THRESHOLD = 256 * 1024 * 1024


def solve_chunk(study: Study, chunk: int, results_dir: str) -> dict:
    """Solve one chunk and write its file; returns the chunk's summary (runs on a worker).

    The summary holds, per design and model, the figures of :func:`.summaries.reduce_rows`
    (``designs``, keyed ``"<design_id>/<model>"``). With ``store: summary`` the file keeps
    the summary and no rows.
    """
    faults.inject(chunk)
    start = time.perf_counter()
    units = study.grid_units
    tables = []
    designs: dict[str, dict] = {}
    rows = 0
    for design, model, p0, p1 in chunk_segments(study, chunk):
        robot = study.design_robot(design)
        poses = study.workspace.poses(robot, p0, p1)
        result, case = solve_required(robot, poses, study.workspace.acceleration, model=model,
                                      objective=study.objective, method=study.method)
        if study.store == "poses":
            tables.append(study_chunk_table(result, design, study.design_values(design), units,
                                            case, precision=study.precision))
        key = f"{design}/{model}"
        designs[key] = merge(designs.get(key), reduce_rows(
            result, study.workspace.cell_weights(robot, p0, p1)))
        rows += p1 - p0
    summary = {"chunk": chunk, "rows": rows, "designs": designs,
               "seconds": time.perf_counter() - start}
    write_chunk(tables, chunk_path(results_dir, chunk), summary)
    return summary


def solve_trajectory(study: Study, index: int, design: int, out_dir: str) -> dict:
    """Solve one trajectory for one design, every model, and write its part (on a worker)."""
    from ..storage.trajectories import trajectory_table

    cid = trajectory_chunk_id(index, design)
    faults.inject(cid)
    start = time.perf_counter()
    traj = study.trajectories[index]
    robot = study.design_robot(design)
    results = {}
    for model in study.models:
        t, motion, results[model] = solve_path(robot, traj, model=model,
                                               objective=study.objective, method=study.method)
    table = trajectory_table(traj.name, design, study.design_values(design), study.grid_units,
                             t, results, motion, traj.dynamics)
    designs = {}
    for model, res in results.items():
        designs[f"{design}/{model}"] = reduce_rows(res, workspace=False)
    summary = {"chunk": cid, "rows": table.num_rows, "designs": designs,
               "trajectory": traj.name, "seconds": time.perf_counter() - start}
    write_chunk([table], chunk_path(out_dir, cid), summary)
    return summary


def retain_freed_memory() -> bool:
    """Keep freed memory in this process for the next chunk (glibc); False elsewhere.

    Every chunk allocates the same arrays again (the kernel's outputs, the tables: about
    40 MB for 10^5 camera-robot poses). glibc hands blocks over 128 kB to the system when
    they are freed, and dask's nannies start workers with ``MALLOC_TRIM_THRESHOLD_=65536``,
    so the next chunk takes every page anew from the kernel: 11,600 page faults per chunk
    of 10^5 poses in summary mode, 22,500 with the rows stored, and about 8 % of a task's
    CPU time in the system. With blocks up to 32 MB taken from the heap and up to 256 MB
    of free heap kept, a worker reuses its last chunk's memory and faults about 800 times a
    chunk. On any cluster (``warm_up`` runs on every worker); the setting lasts as long as
    the worker process.
    """
    import ctypes
    import ctypes.util

    name = ctypes.util.find_library("c")
    try:
        libc = ctypes.CDLL(name)
        mallopt = libc.mallopt
    except (OSError, AttributeError, TypeError):
        return False                                # not glibc (or no C library found)
    mallopt.argtypes = [ctypes.c_int, ctypes.c_int]
    mallopt.restype = ctypes.c_int
    return bool(mallopt(_M_MMAP_THRESHOLD, _MMAP_THRESHOLD)
                and mallopt(_M_TRIM_THRESHOLD, _TRIM_THRESHOLD))


def warm_up(study: Study | None = None, workers=(), dask_worker=None) -> bool:
    """Import the solvers and load their compiled kernels on a worker.

    With a ``study``, the kernel family its solves take (its first design's robot, with its
    environment, its first model and its objective), so that a worker compiles, on first
    use, only what the study needs (a robot with an environment takes another family than
    one without: 16-30 s each here, with an empty cache); else a small robot's. Also keeps
    pyarrow to one thread there (a worker is one core's worth of work) and freed memory in
    the process (:func:`retain_freed_memory`).

    ``workers``: the addresses of the workers that warm up together; ``dask_worker``: this
    one (``Client.run`` passes it). The second of them, in sorted order, first compiles the
    family's last callees, which the others then find in the disk cache
    (:mod:`explorer.solvers.precompile`): with two workers, a fresh environment's first
    compile takes about two thirds of the time.
    """
    import tempfile

    import numpy as np
    import pyarrow as pa

    from ..physics.robot import Robot

    pa.set_cpu_count(1)
    pa.set_io_thread_count(1)
    retain_freed_memory()
    precompile.no_helper()               # the workers split their first compile themselves
    if dask_worker is not None and dask_worker.address in sorted(workers)[1:2]:
        precompile.arm()
    if study is None:
        robot = Robot(exit_points=[[0, 0, 10], [10, 0, 10], [10, 10, 10], [0, 10, 10]],
                      platform_mass=1.0, cable_density=0.1, min_tension=0.0, max_tension=1e4)
        result = solve_tensions(robot, np.array([[5.0, 5.0, 5.0], [1.0, 2.0, 3.0]]))
    else:
        robot = study.design_robot(0)
        poses = study.workspace.poses(robot, 0, min(2, study.workspace.size))
        result = solve_tensions(robot, poses,
                                model=study.models[0], objective=study.objective,
                                method=study.method)
    with tempfile.TemporaryDirectory() as tmp:              # first use of the writer
        write_chunk([study_chunk_table(result, 0, {}, {})], Path(tmp) / "warm.parquet", {})
    return True
