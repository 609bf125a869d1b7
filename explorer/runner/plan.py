"""What a study's work is, and what of it is left: chunks, segments, the resume scan.

The work of a study is the flat sequence of (design point, model, pose) rows, pose fastest,
then model, then design; chunk ``k`` is rows ``[k C, (k + 1) C)`` for the study's
``chunk_size`` C. A chunk may span several (design, model) segments. Each trajectory x design
point is one more task, every model at once. Each task writes one file (names in
:mod:`explorer.storage.layout`); a rerun skips the tasks whose files exist.
"""

from __future__ import annotations

from typing import NamedTuple

from ..storage.study_tables import finished_chunks
from ..study.spec import Study

__all__ = ["Task", "chunk_order", "chunk_segments", "plan_chunks", "scan_finished",
           "tasks_left", "trajectory_chunk_id", "trajectory_parts"]


class Task(NamedTuple):
    """One task: a workspace chunk, or one trajectory for one design point."""

    chunk: int | str                # workspace chunk index, or trajectory part id
    trajectory: int | None = None   # index in study.trajectories (a trajectory part)
    design: int | None = None       # design id (a trajectory part)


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


def trajectory_chunk_id(index: int, design: int) -> str:
    """Deterministic id (and file stem) of one trajectory x design task."""
    return f"t{index:03d}-d{design:06d}"


def chunk_order(chunk: int | str) -> tuple:
    """Sort key of chunk ids: workspace chunks (int) by index, then trajectory parts (str)."""
    return (isinstance(chunk, str), chunk)


def trajectory_parts(study: Study) -> list:
    """(trajectory index, design id) of every trajectory task, in task order."""
    return [(i, d) for i in range(len(study.trajectories)) for d in range(study.n_designs)]


def scan_finished(study: Study, results_dir, trajectory_dir) -> tuple[dict, dict]:
    """Summaries of the finished workspace chunks and trajectory parts of this study's plan.

    Files of chunks outside the plan are ignored; a chunk file of another format version is
    refused (:func:`explorer.storage.study_tables.finished_chunks` raises InputError).
    """
    n_chunks = plan_chunks(study)
    summaries = {k: s for k, s in finished_chunks(results_dir).items()
                 if isinstance(k, int) and k < n_chunks}
    wanted = {trajectory_chunk_id(i, d) for i, d in trajectory_parts(study)}
    trajectory_summaries = {k: s for k, s in finished_chunks(trajectory_dir).items()
                            if k in wanted}
    return summaries, trajectory_summaries


def tasks_left(study: Study, summaries: dict, trajectory_summaries: dict) -> list:
    """List the :class:`Task` s not yet done: workspace chunks first, then trajectory parts."""
    todo = [Task(k) for k in range(plan_chunks(study)) if k not in summaries]
    for i, d in trajectory_parts(study):
        cid = trajectory_chunk_id(i, d)
        if cid not in trajectory_summaries:
            todo.append(Task(cid, i, d))
    return todo
