"""What a run will cost before it starts: time and disk, from a short solve here.

``explorer check`` prints the ``estimated time:`` and ``estimated disk:`` lines of
:func:`cost_lines`, and a warning when the run would take more than a day on this machine or
need more than the free disk space.
"""

from __future__ import annotations

import io
import os
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..solvers import solve_tensions
from ..storage.layout import CASES
from ..storage.study_tables import study_chunk_table
from ..study.spec import Study
from .paths import solve_required

__all__ = ["Estimate", "cost_lines", "estimate_cost"]

#: A study that would run longer than this is warned about [s].
LONG_RUN = 86400.0
#: Fixed costs of ``explorer run`` measured on this 2-core machine [s]: the process and its
#: imports, the embedded cluster's start and the workers' warm-up (1.0-1.3 s), the report's
#: figures and page (2.5 s for the paper's study).
PROCESS_START = 1.0
CLUSTER_START = 1.5
REPORT_FIXED = 2.5
#: The report reads the summaries and one design's rows to map it (about 1 us per row) [s].
REPORT_PER_ROW = 1e-6
#: Parallel efficiency of the solve phase on the embedded cluster (70 % measured, README).
EFFICIENCY = 0.7
#: designs.parquet and designs.csv per design x model, about [B].
DESIGN_ROW_BYTES = 2000.0
#: A chunk's summary file (``store: summary``) per design and model it covers, about [B].
SUMMARY_BYTES = 2000.0
#: DIR/sizing_trajectories.parquet per trajectory sample, as a fraction of the sample's row
#: of DIR/trajectories.parquet (0.39 on the paper's study: fewer columns per cable).
SIZING_SERIES_FRACTION = 0.5
#: Scheduling and writing overhead per task [s].
PER_TASK = 3e-3
#: Fixed cost of sizing one design x model on one core, besides its re-solves [s]: the
#: trajectories' dynamics, the winch series and the tables (51-62 ms a row measured on the
#: camera robot's sampled studies, the re-solves included).
SIZING_ROW = 0.05


@dataclass(frozen=True)
class Estimate:
    """What a run will cost on this machine (see :func:`estimate_cost`)."""

    seconds: float            # wall time of the solves on ``workers`` workers [s]
    sizing_seconds: float     # the sizing pass's re-solves, at most [s]
    fixed_seconds: float      # process, cluster start and the report [s]
    bytes: float              # the results (or summaries), trajectories and designs [B]
    free_bytes: float         # free space where the output goes [B]
    workers: int
    per_pose: float           # one core's time per pose-solve [s]


def estimate_cost(study: Study, out_dir=None, workers: int | None = None,
                  sample: int = 2000) -> Estimate:
    """Estimate a run's time and disk from a short solve of the study's own robot.

    ``sample`` poses of the first design's workspace (evenly spread), every model, are
    solved once to load the compiled kernel and once timed; the time per pose-solve, times
    every pose-solve of the study (workspace and trajectories) over ``workers`` (default:
    the cores, at the solve phase's measured parallel efficiency), plus the measured fixed
    costs of a run (process and cluster start, the report), gives the time; the sample's
    result table written to parquet in memory gives the bytes per row. Sizing re-solves every
    design's workspace and trajectories once per candidate rope at most (``select_cable``)
    or once: its time is given apart, as an upper bound.
    """
    from ..storage.parquet import write_parquet

    workers = workers or os.cpu_count() or 1
    robot = study.design_robot(0)
    size = study.workspace.size
    idx = np.unique(np.linspace(0, size - 1, min(sample, size)).astype(np.int64))
    poses = np.vstack([study.workspace.poses(robot, int(i), int(i) + 1) for i in idx]) \
        if size > 200_000 else study.workspace.poses(robot)[idx]
    per_pose = 0.0
    nbytes = 0.0
    for model in study.models:
        kw = dict(model=model, objective=study.objective, method=study.method)
        solve_tensions(robot, poses[:10], **kw)                     # load the kernel
        start = time.perf_counter()
        result, case = solve_required(robot, poses, study.workspace.acceleration, **kw)
        per_pose += (time.perf_counter() - start) / len(poses) / len(study.models)
        table = study_chunk_table(result, 0, study.design_values(0), study.grid_units, case,
                                  precision=study.precision)
        buffer = io.BytesIO()
        write_parquet(table, buffer)
        nbytes += buffer.tell() / len(poses) / len(study.models)
    samples = sum(t.samples for t in study.trajectories) * study.n_designs * len(study.models)
    traj_bytes = samples * _sample_bytes(study, robot) if samples else 0.0
    # a required pose is solved once per case of the acceleration box, a sample once
    cases = 1 if study.workspace.acceleration is None else len(CASES)
    solves = study.n_rows + samples / cases
    tasks = -(-study.n_rows // study.chunk_size) + len(study.trajectories) * study.n_designs
    seconds = per_pose * solves / (workers * EFFICIENCY) + PER_TASK * tasks / workers
    sizing = 0.0
    if study.sizing is not None:
        passes = len(study.sizing.catalogue) if study.sizing.select_cable else 1
        objective = study.sizing.objective or study.objective
        factor = 30.0 if objective == "min-max" and study.objective != "min-max" else 1.0
        sizing = (per_pose * factor * solves * passes / (workers * EFFICIENCY)
                  + SIZING_ROW * study.n_designs * len(study.models) / workers)
    where = Path(out_dir) if out_dir is not None else Path("reports") / study.name
    probe = where
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    free = float(shutil.disk_usage(probe if probe.exists() else ".").free)
    mapped = study.workspace.size * len(study.models) + samples / max(1, study.n_designs)
    fixed = PROCESS_START + CLUSTER_START + REPORT_FIXED + REPORT_PER_ROW * mapped
    n_chunks = -(-study.n_rows // study.chunk_size)
    stored = (nbytes * study.n_rows if study.store == "poses" else
              SUMMARY_BYTES * n_chunks * (1 + len(study.models) * study.n_designs
                                          * study.chunk_size / max(1, study.n_rows)))
    return Estimate(seconds=seconds, sizing_seconds=sizing, fixed_seconds=fixed,
                    bytes=stored + traj_bytes
                    + DESIGN_ROW_BYTES * study.n_designs * len(study.models),
                    free_bytes=free, workers=workers, per_pose=per_pose)


def _sample_bytes(study: Study, robot) -> float:
    """Bytes on disk per trajectory sample (one design, one model), from a real write.

    The first trajectory of the first design, every model, solved and written as the run
    writes it: its part file, the joined DIR/trajectories.parquet (the same rows again) and
    DIR/trajectories.mcap (JSON messages), plus, with sizing, DIR/sizing_trajectories.parquet
    (:data:`SIZING_SERIES_FRACTION` of the parquet row).
    """
    import tempfile

    from ..storage.parquet import atomic_write_table
    from ..storage.trajectories import trajectory_table, write_mcap
    from .paths import solve_path

    traj = study.trajectories[0]
    results = {}
    for model in study.models:
        t, motion, results[model] = solve_path(robot, traj, model=model,
                                               objective=study.objective, method=study.method)
    table = trajectory_table(traj.name, 0, study.design_values(0), study.grid_units, t,
                             results, motion, traj.dynamics)
    with tempfile.TemporaryDirectory() as tmp:
        part, mcap = Path(tmp) / "part.parquet", Path(tmp) / "t.mcap"
        atomic_write_table(table, part)
        write_mcap(table, mcap, robot.n_cables, {})
        row = part.stat().st_size / table.num_rows
        per = 2 * row + mcap.stat().st_size / table.num_rows
    return per + (SIZING_SERIES_FRACTION * row if study.sizing is not None else 0.0)


def _human_seconds(s: float) -> str:
    if s < 10:
        return f"{s:.1f} s"
    if s < 120:
        return f"{s:.0f} s"
    if s < 7200:
        return f"{s / 60:.0f} min"
    if s < 2 * 86400:
        return f"{s / 3600:.1f} h"
    return f"{s / 86400:,.1f} days"


def _human_bytes(b: float) -> str:
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if b >= scale:
            return f"{b / scale:.1f} {unit}"
    return f"{b:.0f} B"


def cost_lines(estimate: Estimate) -> tuple[list[str], list[str]]:
    """Return the ``estimated time:`` and ``estimated disk:`` lines, and their warnings."""
    e = estimate
    total = e.seconds + e.sizing_seconds + e.fixed_seconds
    lines = [f"estimated time: {_human_seconds(total)} on {e.workers} workers (solves "
             f"{_human_seconds(e.seconds)} at {1e6 * e.per_pose:.1f} us per pose-solve on one "
             "core here"
             + (f", sizing up to {_human_seconds(e.sizing_seconds)}" if e.sizing_seconds
                else "")
             + f", start-up and report {_human_seconds(e.fixed_seconds)})",
             f"estimated disk: {_human_bytes(e.bytes)} ({_human_bytes(e.free_bytes)} free)"]
    warnings = []
    if total > LONG_RUN:
        warnings.append(f"this run would take about {_human_seconds(total)} on this machine, "
                        "more than a day: shrink the grid or the workspace, or use a cluster "
                        "(--scheduler)")
    if e.bytes > e.free_bytes:
        warnings.append(f"the results would need about {_human_bytes(e.bytes)}, more than the "
                        f"{_human_bytes(e.free_bytes)} free")
    return lines, warnings
