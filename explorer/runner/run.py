"""Run a study on dask: deterministic chunks, streamed to parquet, resumable.

The work of a study is the flat sequence of (design point, model, pose) rows, pose fastest,
then model, then design; chunk ``k`` is rows ``[k C, (k + 1) C)`` for the study's
``chunk_size`` C. A chunk may span several (design, model) segments. Each chunk is one task;
its file is written via a dot-prefixed temporary and ``os.replace``, so a chunk is either
wholly on disk or not at all, and a rerun skips the chunks whose files exist.
"""

from __future__ import annotations

import json
import os
import resource
import shutil
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError
from ..provenance import versions
from ..solvers import STATUS_NAMES, solve_tensions
from ..storage.study_tables import (
    chunk_path,
    finished_chunks,
    study_chunk_table,
    write_chunk,
    write_json,
)
from ..study.spec import GRID_KEYS, Study
from .progress import Progress

MANIFEST = "manifest.json"
RESULTS = "results"
TRAJECTORY_CHUNKS = "trajectories"          # per (trajectory, design) parts
TRAJECTORY_TABLE = "trajectories.parquet"
TRAJECTORY_MCAP = "trajectories.mcap"
# Test hooks (fault injection), read on the worker: a comma-separated list of chunk indices
# that raise, and "chunk:marker-file" for a chunk that kills its worker process once.
FAULT_RAISE = "EXPLORER_FAULT_RAISE"
FAULT_KILL = "EXPLORER_FAULT_KILL"


def plan_chunks(study: Study) -> int:
    """Count the chunks of a study."""
    return -(-study.n_rows // study.chunk_size)


def chunk_segments(study: Study, chunk: int):
    """(design_id, model, first pose, end pose) segments of one chunk."""
    P = study.workspace.size
    M = len(study.models)
    start = chunk * study.chunk_size
    end = min(start + study.chunk_size, study.n_rows)
    r = start
    while r < end:
        design, rest = divmod(r, M * P)
        model, pose = divmod(rest, P)
        stop = min(end - r, P - pose)
        yield design, study.models[model], pose, pose + stop
        r += stop


def _inject_faults(chunk) -> None:
    raise_list = os.environ.get(FAULT_RAISE, "")
    if raise_list and str(chunk) in raise_list.split(","):
        raise RuntimeError(f"injected fault in chunk {chunk}")
    kill = os.environ.get(FAULT_KILL, "")
    if kill:
        k, marker = kill.split(":", 1)
        if k == str(chunk) and not os.path.exists(marker):
            Path(marker).write_text("killed")
            os._exit(1)


def solve_chunk(study: Study, chunk: int, results_dir: str) -> dict:
    """Solve one chunk and write its file; returns the chunk's summary (runs on a worker)."""
    _inject_faults(chunk)
    start = time.perf_counter()
    units = {k: GRID_KEYS[k][0] for k in study.grid_keys}
    tables = []
    counts: dict[str, dict[str, int]] = {}
    rows = 0
    for design, model, p0, p1 in chunk_segments(study, chunk):
        robot = study.design_robot(design)
        poses = study.workspace.poses(robot, p0, p1)
        result = solve_tensions(robot, poses, model=model, objective=study.objective,
                                method=study.method)
        tables.append(study_chunk_table(result, design, study.design_values(design), units))
        c = counts.setdefault(str(design), {})
        for name, n in result.counts().items():
            if n:
                c[name] = c.get(name, 0) + n
        rows += p1 - p0
    summary = {"chunk": chunk, "rows": rows, "counts": counts,
               "seconds": time.perf_counter() - start}
    write_chunk(tables, chunk_path(results_dir, chunk), summary)
    return summary


def trajectory_chunk_id(index: int, design: int) -> str:
    """Deterministic id (and file stem) of one trajectory x design task."""
    return f"t{index:03d}-d{design:06d}"


def solve_trajectory(study: Study, index: int, design: int, out_dir: str) -> dict:
    """Solve one trajectory for one design, every model, and write its part (on a worker)."""
    from ..storage.trajectories import trajectory_table

    cid = trajectory_chunk_id(index, design)
    _inject_faults(cid)
    start = time.perf_counter()
    traj = study.trajectories[index]
    robot = study.design_robot(design)
    t, poses = traj.sample_poses(robot)
    results = {model: solve_tensions(robot, poses, model=model, objective=study.objective,
                                     method=study.method) for model in study.models}
    units = {k: GRID_KEYS[k][0] for k in study.grid_keys}
    table = trajectory_table(traj.name, design, study.design_values(design), units, t, results)
    counts = {}
    for res in results.values():
        for name, n in res.counts().items():
            if n:
                counts[name] = counts.get(name, 0) + n
    summary = {"chunk": cid, "rows": table.num_rows, "counts": {str(design): counts},
               "trajectory": traj.name, "seconds": time.perf_counter() - start}
    write_chunk([table], Path(out_dir) / f"part-{cid}.parquet", summary)
    return summary


def assemble_trajectories(study: Study, out_dir: Path, hashes: dict) -> int:
    """Join the trajectory parts into DIR/trajectories.parquet and DIR/trajectories.mcap."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from ..storage.parquet import atomic_write_table
    from ..storage.trajectories import write_mcap

    parts = []
    for i in range(len(study.trajectories)):
        for d in range(study.n_designs):
            parts.append(pq.read_table(out_dir / TRAJECTORY_CHUNKS /
                                       f"part-{trajectory_chunk_id(i, d)}.parquet"))
    table = pa.concat_tables(parts)
    meta = {k: v for k, v in (parts[0].schema.metadata or {}).items()
            if k != b"explorer.chunk_summary"}
    table = table.replace_schema_metadata(meta)
    atomic_write_table(table, out_dir / TRAJECTORY_TABLE)
    provenance = {"study": study.name, "explorer": versions()["cdpr-explorer"],
                  "objective": study.objective, "method": study.method,
                  "grid": json.dumps([[k, list(v)] for k, v in study.grid])}
    for role, h in hashes.items():
        provenance[f"sha256.{role}"] = h["sha256"]
    attachments = [(study.path.name, "application/yaml", study.path.read_bytes())]
    return write_mcap(table, out_dir / TRAJECTORY_MCAP, study.robot.n_cables, provenance,
                      attachments)


STUDY_JSON = "study.json"


def study_description(study: Study) -> dict:
    """Describe the resolved study, as the report reads it (no paths needed to rebuild it)."""
    r = study.robot
    out = {"name": study.name, "study_file": str(study.path),
           "robot": {"name": r.name, "exits": r.exit_points.tolist(),
                     "mass": r.platform_mass, "density": float(r.cable_density.max()),
                     "min_tension": float(r.min_tension.max()),
                     "max_tension": float(r.max_tension.min()), "gravity": r.gravity,
                     "stiffness": (float(r.cable_stiffness.min()) if r.elastic else None),
                     "rigid": r.rigid,
                     "attachments": None if r.attachments is None else r.attachments.tolist(),
                     "centre_of_mass": r.centre_of_mass.tolist(),
                     "wrench": r.external_wrench.tolist(),
                     "per_cable": {"density": r.cable_density.tolist(),
                                   "min_tension": r.min_tension.tolist(),
                                   "max_tension": r.max_tension.tolist()}},
           "models": list(study.models), "objective": study.objective, "method": study.method,
           "grid": [[k, list(v)] for k, v in study.grid],
           "grid_units": {k: GRID_KEYS[k][0] for k in study.grid_keys},
           "trajectories": [t.name for t in study.trajectories],
           "sizing": None, "reference": None}
    if study.sizing is not None:
        sz = study.sizing
        out["sizing"] = {"safety_factor": sz.safety_factor, "catalogue": str(sz.catalogue_path),
                         "select_cable": sz.select_cable, "drum_radius": sz.drum_radius,
                         "drum_ratio": sz.drum_ratio, "gear_ratio": sz.gear_ratio,
                         "efficiency": sz.efficiency,
                         "objective": sz.objective or study.objective}
    if study.reference is not None:
        ref = study.reference
        out["reference"] = {"source": ref.source, "trajectory": ref.trajectory,
                            "claims": [list(c) for c in ref.claims]}
    return out


SIZING_TABLE = "sizing.parquet"
SIZING_CSV = "sizing.csv"


def write_sizing(study: Study, out_dir: Path, client=None) -> None:
    """Size the study (re-solving per candidate cable where asked) and write both tables."""
    from ..storage.parquet import atomic_write_table
    from .sizing import size_study

    table = size_study(study, client)
    atomic_write_table(table, out_dir / SIZING_TABLE)
    tmp = out_dir / f".{SIZING_CSV}.tmp-{os.getpid()}"
    table.to_pandas().to_csv(tmp, index=False)
    os.replace(tmp, out_dir / SIZING_CSV)


@dataclass
class RunSummary:
    """What a run did."""

    out_dir: Path
    chunks: int
    skipped: int
    done: int
    failed: dict = field(default_factory=dict)      # chunk -> error text
    seconds: float = 0.0
    rows_solved: int = 0
    interrupted: bool = False
    startup_seconds: float = 0.0
    solve_seconds: float = 0.0
    trajectory_channels: int = 0

    @property
    def complete(self) -> bool:
        """True when every chunk is on disk."""
        return not self.failed and not self.interrupted and \
            self.skipped + self.done == self.chunks


def _peak_rss_mib() -> float:
    """Return this process's peak resident memory [MiB].

    VmHWM, because on Linux ru_maxrss inherits the parent's size at fork.
    """
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _warm_up():
    """Import the solvers and load their compiled kernels on a worker.

    Also keeps pyarrow to one thread there: a worker is one core's worth of work.
    """
    import numpy as np
    import pyarrow as pa

    pa.set_cpu_count(1)
    pa.set_io_thread_count(1)

    import tempfile

    from ..physics.robot import Robot

    robot = Robot(exit_points=[[0, 0, 10], [10, 0, 10], [10, 10, 10], [0, 10, 10]],
                  platform_mass=1.0, cable_density=0.1, min_tension=0.0, max_tension=1e4)
    result = solve_tensions(robot, np.array([[5.0, 5.0, 5.0], [1.0, 2.0, 3.0]]))
    with tempfile.TemporaryDirectory() as tmp:              # first use of the writer
        write_chunk([study_chunk_table(result, 0, {}, {})], Path(tmp) / "warm.parquet", {})
    return True


def _counts_per_design(summaries) -> dict:
    """Sum the chunk summaries' status counts per design id."""
    per_design = {}
    for s in summaries.values():
        for design, c in s["counts"].items():
            d = per_design.setdefault(design, {name: 0 for name in STATUS_NAMES})
            for name, n in c.items():
                d[name] += n
    return per_design


def _manifest(study, hashes, n_chunks, summaries, failed, started, seconds, rows_solved,
              state, scheduler, run=None, trajectory_summaries=None):
    trajectory_summaries = trajectory_summaries or {}
    traj_counts = _counts_per_design(trajectory_summaries)
    per_design = _counts_per_design(summaries)
    total_rows = sum(s["rows"] for s in summaries.values())
    return {
        "format_version": "1",
        "state": state,
        "study": study.name,
        "hashes": hashes,
        "versions": versions(),
        "models": list(study.models),
        "objective": study.objective,
        "method": study.method,
        "grid": [[k, list(v)] for k, v in study.grid],      # in file order: design_id order
        "n_designs": study.n_designs,
        "poses_per_design": study.workspace.size,
        "rows_total": study.n_rows,
        "rows_done": total_rows,
        "chunk_size": study.chunk_size,
        "chunks_total": n_chunks,
        "chunks_done": sorted(summaries),
        "chunks_failed": {str(k): v for k, v in sorted(failed.items())},
        "status_counts_per_design": dict(sorted(per_design.items(), key=lambda kv: int(kv[0]))),
        "started": started,
        "wall_time_s": seconds,
        "pose_solves_this_run": rows_solved,
        "throughput_per_s": rows_solved / seconds if seconds > 0 else None,
        "startup_s": run.startup_seconds if run else None,
        "solve_s": run.solve_seconds if run else None,
        "solve_throughput_per_s": (rows_solved / run.solve_seconds
                                   if run and run.solve_seconds > 0 else None),
        "scheduler": scheduler,
        "trajectories": [t.name for t in study.trajectories],
        "trajectory_chunks_total": len(study.trajectories) * study.n_designs,
        "trajectory_chunks_done": sorted(trajectory_summaries),
        "trajectory_status_counts_per_design": dict(sorted(traj_counts.items(),
                                                           key=lambda kv: int(kv[0]))),
        "driver_peak_rss_mib": _peak_rss_mib(),
    }


def prepare_output(study: Study, out_dir: Path, fresh: bool) -> dict:
    """Check or reset the output folder; returns the current file hashes.

    A folder that holds a run of a study whose file, or any file it uses, has since changed
    is refused (InputError) unless ``fresh``, which removes the previous results first.
    """
    hashes = study.hashes()
    manifest = out_dir / MANIFEST
    if fresh:
        shutil.rmtree(out_dir / RESULTS, ignore_errors=True)
        manifest.unlink(missing_ok=True)
    elif manifest.exists():
        import json

        try:
            old = json.loads(manifest.read_text())
        except ValueError:
            raise InputError(f"{manifest}: unreadable manifest; rerun with --fresh") from None
        old_hashes = {k: v.get("sha256") for k, v in old.get("hashes", {}).items()}
        new_hashes = {k: v["sha256"] for k, v in hashes.items()}
        if old_hashes != new_hashes or old.get("chunk_size") != study.chunk_size:
            changed = sorted(k for k in set(old_hashes) | set(new_hashes)
                             if old_hashes.get(k) != new_hashes.get(k)) or ["chunk_size"]
            raise InputError(f"{out_dir}: holds results of a different version of this study "
                             f"({', '.join(changed)} changed); rerun with --fresh to start over")
    elif (out_dir / RESULTS).exists() and any((out_dir / RESULTS).iterdir()):
        raise InputError(f"{out_dir / RESULTS}: not empty and no manifest; use --fresh or "
                         "another --out")
    return hashes


def run_study(study: Study, out_dir=None, *, scheduler: str | None = None,
              workers: int | None = None, fresh: bool = False, stream=None,
              in_flight_per_worker: int = 4) -> RunSummary:
    """Run (or resume) a study; returns its :class:`RunSummary`.

    Parameters
    ----------
    study : Study
    out_dir : path, optional
        Default ``reports/<name>``.
    scheduler : str, optional
        Address of an existing dask scheduler (``tcp://HOST:PORT``); default: an embedded
        local cluster of ``workers`` processes (default: one per core), one thread each.
    fresh : bool
        Discard previous results in ``out_dir``.
    stream : file, optional
        Where progress goes (default: stderr).
    """
    from distributed import Client, LocalCluster, as_completed

    stream = stream or sys.stderr
    out_dir = Path(out_dir) if out_dir is not None else Path("reports") / study.name
    hashes = prepare_output(study, out_dir, fresh)
    results_dir = out_dir / RESULTS
    results_dir.mkdir(parents=True, exist_ok=True)
    traj_dir = out_dir / TRAJECTORY_CHUNKS
    if fresh:
        shutil.rmtree(traj_dir, ignore_errors=True)
        for name in (TRAJECTORY_TABLE, TRAJECTORY_MCAP):
            (out_dir / name).unlink(missing_ok=True)
    if study.trajectories:
        traj_dir.mkdir(parents=True, exist_ok=True)
    for folder in (results_dir, traj_dir):
        for tmp in folder.glob(".part-*"):
            tmp.unlink(missing_ok=True)              # temporaries of a killed run
    n_chunks = plan_chunks(study)
    summaries = {k: s for k, s in finished_chunks(results_dir).items()
                 if isinstance(k, int) and k < n_chunks}
    wanted = [(i, d) for i in range(len(study.trajectories)) for d in range(study.n_designs)]
    traj_summaries = {k: s for k, s in finished_chunks(traj_dir).items()
                      if k in {trajectory_chunk_id(i, d) for i, d in wanted}}
    todo = [("w", k) for k in range(n_chunks) if k not in summaries]
    todo += [("t", i, d) for i, d in wanted if trajectory_chunk_id(i, d) not in traj_summaries]
    total_tasks = n_chunks + len(wanted)
    run = RunSummary(out_dir=out_dir, chunks=total_tasks,
                     skipped=len(summaries) + len(traj_summaries), done=0)
    started = time.strftime("%Y-%m-%dT%H:%M:%S%z")
    if run.skipped:
        stream.write(f"resuming: {run.skipped} of {total_tasks} chunks already done, "
                     "skipped\n")
    where = scheduler or f"embedded local cluster ({workers or os.cpu_count()} workers)"
    write_json(study_description(study), out_dir / STUDY_JSON)
    write_json(_manifest(study, hashes, n_chunks, summaries, {}, started, 0.0, 0, "running",
                         where), out_dir / MANIFEST)
    t0 = time.perf_counter()
    traj_rows = sum(t.samples for t in study.trajectories) * study.n_designs * len(study.models)
    progress = Progress(study.n_rows + traj_rows, stream,
                        already=sum(s["rows"] for s in summaries.values())
                        + sum(s["rows"] for s in traj_summaries.values()))
    cluster = None
    client = None
    state = "running"
    try:
        if todo:
            if scheduler:
                client = Client(scheduler, timeout="30s")
            else:
                import dask

                n = workers or os.cpu_count() or 1
                # send each worker its next chunk ahead (no root-task queuing): on a machine
                # whose cores are all solving, the scheduler's round trip is otherwise idle
                # time for the worker
                # and poll the workers' memory once a second instead of ten times: on two
                # cores every bit of the driver's CPU is taken from a worker
                with dask.config.set({"distributed.scheduler.worker-saturation": "inf",
                                      "distributed.worker.memory.monitor-interval": "1s"}):
                    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                           dashboard_address=None, host="127.0.0.1",
                                           silence_logs=40)
                client = Client(cluster)
            if not scheduler:
                client.wait_for_workers(workers or os.cpu_count() or 1)
            client.run(_warm_up)                      # import and load compiled kernels
            n_workers = max(1, len(client.scheduler_info()["workers"]))
            limit = max(2, in_flight_per_worker * n_workers)
            run.startup_seconds = time.perf_counter() - t0
            t_solve = time.perf_counter()
            pending = iter(todo)
            ac = as_completed()
            chunk_of = {}

            def submit_next():
                task = next(pending, None)
                if task is None:
                    return
                if task[0] == "w":
                    k = task[1]
                    fut = client.submit(solve_chunk, study, k, str(results_dir), retries=2,
                                        key=f"explorer-chunk-{study.name}-{k}-{time.time_ns()}",
                                        pure=False)
                else:
                    k = trajectory_chunk_id(task[1], task[2])
                    fut = client.submit(solve_trajectory, study, task[1], task[2],
                                        str(traj_dir), retries=2,
                                        key=f"explorer-traj-{study.name}-{k}-{time.time_ns()}",
                                        pure=False)
                chunk_of[fut.key] = k
                ac.add(fut)

            for _ in range(limit):
                submit_next()
            for fut in ac:
                k = chunk_of.pop(fut.key)
                if fut.status == "finished":
                    s = fut.result()
                    (summaries if isinstance(k, int) else traj_summaries)[k] = s
                    run.done += 1
                    run.rows_solved += s["rows"]
                    progress.update(s["rows"])
                else:
                    exc = fut.exception()
                    run.failed[k] = f"{type(exc).__name__}: {exc}"
                    stream.write(f"\nchunk {k} failed after retries: {run.failed[k]}\n")
                fut.release()
                submit_next()
            run.solve_seconds = time.perf_counter() - t_solve
        if study.trajectories and len(traj_summaries) == len(wanted):
            run.trajectory_channels = assemble_trajectories(study, out_dir, hashes)
        if study.sizing is not None and not run.failed:
            write_sizing(study, out_dir, client)
        state = "complete" if not run.failed else "failed"
    except KeyboardInterrupt:
        run.interrupted = True
        state = "interrupted"
        raise
    finally:
        run.seconds = time.perf_counter() - t0
        progress.close()
        write_json(_manifest(study, hashes, n_chunks, summaries, run.failed, started,
                             run.seconds, run.rows_solved, state, where, run, traj_summaries),
                   out_dir / MANIFEST)
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    return run
